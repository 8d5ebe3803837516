#include "reasonnavi/preprocess/image_io.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "test_data.hpp"

namespace reasonnavi::preprocess {
namespace {

Image MakeRgb(int w, int h) {
  Image img{.width = w, .height = h, .channels = 3};
  img.pixels.resize(img.size_bytes());
  for (std::size_t i = 0; i < img.pixels.size(); ++i) {
    img.pixels[i] = static_cast<std::uint8_t>((i * 37u) % 251u);
  }
  return img;
}

// A syntactically complete PNG (signature, IHDR, IEND) that claims w x h pixels.
std::vector<std::uint8_t> FakePngHeader(std::uint32_t w, std::uint32_t h) {
  std::vector<std::uint8_t> b = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A,
                                 0,    0,   0,   13,  'I',  'H',  'D',  'R'};
  for (std::uint32_t v : {w, h}) {
    for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<std::uint8_t>(v >> s));
  }
  const std::uint8_t tail[] = {8, 0, 0, 0, 0,   0,   0,   0,   0,    0,    0,    0,   0,
                               0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
  b.insert(b.end(), std::begin(tail), std::end(tail));  // depth.., crc, IEND
  return b;
}

TEST(ImageIo, RgbPngRoundTripsExactly) {
  const Image img = MakeRgb(17, 9);
  auto png = EncodePng(img);
  ASSERT_TRUE(png.has_value()) << png.error().message;
  auto back = DecodeImage(*png);
  ASSERT_TRUE(back.has_value()) << back.error().message;
  EXPECT_EQ(*back, img);
}

TEST(ImageIo, GreyAndRgbaKeepTheirChannelCount) {
  for (int channels : {1, 4}) {
    Image img{.width = 5, .height = 4, .channels = channels};
    img.pixels.assign(img.size_bytes(), 200);
    img.pixels[0] = 3;
    auto png = EncodePng(img);
    ASSERT_TRUE(png.has_value());
    auto back = DecodeImage(*png);
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(*back, img) << channels;
  }
}

TEST(ImageIo, Png16HoldsFullRangeValues) {
  Raster<std::uint16_t> labels(3, 4, 0);
  labels.at(1, 2) = 65535;
  labels.at(2, 3) = 257;
  auto png = EncodePng16(labels);
  ASSERT_TRUE(png.has_value());
  auto header = ProbeImageHeader(*png);
  ASSERT_TRUE(header.has_value());
  EXPECT_EQ(header->width, 4);
  EXPECT_EQ(header->height, 3);
  EXPECT_EQ((*png)[24], 16);      // IHDR bit depth.
  auto back = DecodeImage(*png);  // 16-bit samples are scaled to 8 bits.
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->channels, 1);
  EXPECT_EQ(back->pixels[1 * 4 + 2], 255);
  EXPECT_EQ(back->pixels[2 * 4 + 3], 1);
}

TEST(ImageIo, EncodeRejectsInconsistentImage) {
  Image img{.width = 4, .height = 4, .channels = 3};
  img.pixels.resize(10);
  auto png = EncodePng(img);
  ASSERT_FALSE(png.has_value());
  EXPECT_EQ(png.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(png.error().message.find("Image.pixels"), std::string::npos);
  img.channels = 2;
  EXPECT_NE(EncodePng(img).error().message.find("channels"), std::string::npos);
}

TEST(ImageIo, DecodeRejectsEmptyData) {
  auto r = DecodeImage({});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("empty"), std::string::npos);
}

TEST(ImageIo, DecodeRejectsTruncatedPng) {
  auto png = EncodePng(MakeRgb(64, 64));
  ASSERT_TRUE(png.has_value());
  std::vector<std::uint8_t> half(png->begin(), png->begin() + static_cast<long>(png->size() / 2));
  auto r = DecodeImage(half);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("truncated PNG"), std::string::npos) << r.error().message;
}

TEST(ImageIo, DecodeRejectsTruncatedPgm) {
  std::string pgm = "P5\n# comment\n10 10\n255\n";
  pgm += std::string(50, '\x80');
  std::vector<std::uint8_t> bytes(pgm.begin(), pgm.end());
  auto r = DecodeImage(bytes);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("truncated PNM"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("10x10"), std::string::npos);
}

TEST(ImageIo, HugeImageIsRefusedFromItsHeader) {
  const auto bytes = FakePngHeader(100000, 100000);
  auto r = DecodeImage(bytes, kDefaultMaxPixels);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::kResourceExhausted);
  EXPECT_NE(r.error().message.find("100000x100000"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("max_pixels"), std::string::npos);
}

TEST(ImageIo, MaxPixelsAppliesToSmallImagesToo) {
  auto png = EncodePng(MakeRgb(20, 20));
  ASSERT_TRUE(png.has_value());
  EXPECT_TRUE(DecodeImage(*png, 400).has_value());
  EXPECT_EQ(DecodeImage(*png, 399).error().code, ErrorCode::kResourceExhausted);
}

TEST(ImageIo, GarbageBytesAreInvalid) {
  std::vector<std::uint8_t> junk(100, 0x42);
  auto r = DecodeImage(junk);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
}

TEST(ImageIo, ReadImageFileNamesMissingFile) {
  auto r = ReadImageFile("/nonexistent/dir/plan.png");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::kNotFound);
  EXPECT_NE(r.error().message.find("/nonexistent/dir/plan.png"), std::string::npos);
}

TEST(ImageIo, ReadImageFileNamesEmptyFile) {
  const auto dir = testing::ScratchDir("empty");
  const auto path = dir / "empty.png";
  ASSERT_TRUE(WriteFileBytes(path, {}).has_value());
  auto r = ReadImageFile(path);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("empty"), std::string::npos);
  EXPECT_NE(r.error().message.find(path.string()), std::string::npos);
}

TEST(ImageIo, WritePngThenReadBack) {
  const auto dir = testing::ScratchDir("rw");
  const Image img = MakeRgb(8, 3);
  ASSERT_TRUE(WritePng(dir / "a.png", img).has_value());
  auto back = ReadImageFile(dir / "a.png");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(*back, img);
}

TEST(ImageIo, WriteToUnwritablePathIsPermissionDenied) {
  auto s = WritePng("/nonexistent/dir/out.png", MakeRgb(2, 2));
  ASSERT_FALSE(s.has_value());
  EXPECT_EQ(s.error().code, ErrorCode::kPermissionDenied);
  EXPECT_NE(s.error().message.find("/nonexistent/dir/out.png"), std::string::npos);
}

}  // namespace
}  // namespace reasonnavi::preprocess
