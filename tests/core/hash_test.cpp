#include "reasonnavi/core/hash.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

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
