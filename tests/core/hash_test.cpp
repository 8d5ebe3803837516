#include "reasonnavi/core/hash.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include "test_data.hpp"

namespace reasonnavi {
namespace {

// FIPS 180-4 / NIST CSRC example vectors.
TEST(Sha256, MatchesNistVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, IncrementalUpdatesMatchOneShot) {
  const std::string text(1000, 'x');
  Sha256 hasher;
  for (std::size_t i = 0; i < text.size(); i += 37)
    hasher.Update(std::string_view(text).substr(i, 37));
  EXPECT_EQ(ToHex(hasher.Finish()), Sha256Hex(text));
}

// Bytes that differ from block to block, hashed in one call (many blocks at once) and in
// chunks of 1 to 97 bytes (blocks completed through the buffer); digests from Python's hashlib.
TEST(Sha256, MultiBlockInputMatchesReferenceDigest) {
  std::vector<std::uint8_t> bytes(100003);
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    bytes[i] = static_cast<std::uint8_t>(i * 31 + 7 + (i >> 8));
  }
  const std::string expected = "d79df4ab21ad1b379a1137f9096619fcaceeb07a9351371dc91e4a2e233d87e7";
  EXPECT_EQ(Sha256Hex(std::span<const std::uint8_t>(bytes)), expected);
  Sha256 chunked;
  std::size_t chunk = 1;
  for (std::size_t i = 0; i < bytes.size(); i += chunk, chunk = chunk % 97 + 1) {
    chunked.Update(std::span(bytes).subspan(i, std::min(chunk, bytes.size() - i)));
  }
  EXPECT_EQ(ToHex(chunked.Finish()), expected);
  EXPECT_EQ(Sha256Hex(std::span<const std::uint8_t>(bytes).first(119)),
            "3d610547d68216dedf7435a4fb6260353911f6b3fd3f18805ddb8be285d726fe");
}

TEST(Sha256, FileHashMatchesContentAndReportsMissingFile) {
  const auto dir = testing::ScratchDir("hash");
  const auto path = dir / "f.txt";
  std::ofstream(path) << "abc";
  EXPECT_EQ(*Sha256File(path), Sha256Hex("abc"));
  const auto missing = Sha256File(dir / "nope.txt");
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message.find("nope.txt"), std::string::npos);
}

}  // namespace
}  // namespace reasonnavi
