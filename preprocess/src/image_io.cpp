// image_io.cpp: header probing, OpenCV decode/encode and file access for image_io.hpp.
#include "reasonnavi/preprocess/image_io.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <new>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "image_io_convert.hpp"

namespace reasonnavi::preprocess {
namespace {

using Bytes = std::span<const std::uint8_t>;

std::uint32_t ReadBe32(Bytes b, std::size_t at) {
  return (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) |
         (std::uint32_t{b[at + 2]} << 8) | std::uint32_t{b[at + 3]};
}
std::uint32_t ReadBe16(Bytes b, std::size_t at) {
  return (std::uint32_t{b[at]} << 8) | std::uint32_t{b[at + 1]};
}
std::uint32_t ReadLe32(Bytes b, std::size_t at) {
  return std::uint32_t{b[at]} | (std::uint32_t{b[at + 1]} << 8) | (std::uint32_t{b[at + 2]} << 16) |
         (std::uint32_t{b[at + 3]} << 24);
}
std::uint32_t ReadLe16(Bytes b, std::size_t at) {
  return std::uint32_t{b[at]} | (std::uint32_t{b[at + 1]} << 8);
}

Error Invalid(std::string_view what) {
  return MakeError(ErrorCode::kInvalidArgument, std::string(what));
}

// Finds `needle` in the last `window` bytes of `b`, starting no earlier than `from`.
bool FindInTail(Bytes b, std::string_view needle, std::size_t window, std::size_t from = 0) {
  const std::size_t start = std::max(from, b.size() > window ? b.size() - window : 0);
  if (start >= b.size()) return false;
  auto it = std::search(b.begin() + static_cast<std::ptrdiff_t>(start), b.end(), needle.begin(),
                        needle.end(),
                        [](std::uint8_t x, char y) { return x == static_cast<std::uint8_t>(y); });
  return it != b.end();
}

Result<ImageHeader> ProbePng(Bytes b) {
  // Signature (8) + IHDR length (4) + "IHDR" (4) + width (4) + height (4).
  if (b.size() < 24) return Invalid("truncated PNG: the IHDR header is incomplete");
  if (std::memcmp(b.data() + 12, "IHDR", 4) != 0) {
    return Invalid("malformed PNG: the first chunk is not IHDR");
  }
  ImageHeader h{.format = "png", .width = ReadBe32(b, 16), .height = ReadBe32(b, 20)};
  if (!FindInTail(b, "IEND", 4096, 24)) {
    return Invalid("truncated PNG: no IEND chunk at the end of the data");
  }
  return h;
}

bool IsJpegSof(std::uint8_t m) {
  return m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
}

Result<ImageHeader> ProbeJpeg(Bytes b) {
  std::size_t i = 2;
  std::optional<ImageHeader> header;
  while (i + 4 <= b.size()) {
    if (b[i] != 0xFF) return Invalid("malformed JPEG: expected a marker");
    while (i < b.size() && b[i] == 0xFF) ++i;  // Fill bytes.
    if (i >= b.size()) break;
    const std::uint8_t marker = b[i++];
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;
    if (i + 2 > b.size()) break;
    const std::uint32_t length = ReadBe16(b, i);
    if (length < 2) return Invalid("malformed JPEG: segment length < 2");
    if (IsJpegSof(marker)) {
      if (i + 7 > b.size()) break;
      header =
          ImageHeader{.format = "jpeg", .width = ReadBe16(b, i + 5), .height = ReadBe16(b, i + 3)};
    }
    if (marker == 0xDA) {  // Start of scan: entropy-coded data follows until EOI.
      if (!header) return Invalid("malformed JPEG: scan data before any frame header");
      if (!FindInTail(b, "\xFF\xD9", 4096, i)) {
        return Invalid("truncated JPEG: no end-of-image marker after the scan data");
      }
      return *header;
    }
    i += length;
  }
  return Invalid("truncated JPEG: the data ends inside the headers");
}

// PNM (P1..P6): "P5 <ws> width <ws> height <ws> maxval <single ws> data"; '#' starts a comment.
Result<ImageHeader> ProbePnm(Bytes b) {
  const char kind = static_cast<char>(b[1]);
  std::size_t i = 2;
  auto next_number = [&](std::int64_t& out) -> bool {
    while (i < b.size()) {
      if (b[i] == '#') {
        while (i < b.size() && b[i] != '\n' && b[i] != '\r') ++i;
      } else if (std::isspace(b[i])) {
        ++i;
      } else {
        break;
      }
    }
    if (i >= b.size() || !std::isdigit(b[i])) return false;
    out = 0;
    while (i < b.size() && std::isdigit(b[i])) {
      out = out * 10 + (b[i] - '0');
      if (out > (std::int64_t{1} << 40)) return false;
      ++i;
    }
    return true;
  };
  ImageHeader h{.format = "pnm"};
  std::int64_t maxval = 1;
  if (!next_number(h.width) || !next_number(h.height)) {
    return Invalid("malformed or truncated PNM header: width and height expected");
  }
  const bool has_maxval = kind != '1' && kind != '4';
  if (has_maxval && !next_number(maxval)) {
    return Invalid("malformed or truncated PNM header: maxval expected");
  }
  if (has_maxval && (maxval < 1 || maxval > 65535)) {
    return Invalid("malformed PNM header: maxval " + std::to_string(maxval) +
                   " is outside 1..65535");
  }
  if (kind == '4' || kind == '5' || kind == '6') {
    ++i;  // The single whitespace byte before binary data.
    const std::int64_t sample = maxval > 255 ? 2 : 1;
    std::int64_t need = 0;
    if (kind == '4') need = (h.width + 7) / 8 * h.height;
    if (kind == '5') need = h.width * h.height * sample;
    if (kind == '6') need = h.width * h.height * sample * 3;
    const auto have = static_cast<std::int64_t>(b.size()) - static_cast<std::int64_t>(i);
    if (h.width > 0 && h.height > 0 && h.width <= (std::int64_t{1} << 20) &&
        h.height <= (std::int64_t{1} << 20) && have < need) {
      return Invalid("truncated PNM: " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                     " needs " + std::to_string(need) + " bytes of pixel data, the file has " +
                     std::to_string(std::max<std::int64_t>(have, 0)));
    }
  }
  return h;
}

Result<ImageHeader> ProbeBmp(Bytes b) {
  if (b.size() < 26) return Invalid("truncated BMP: header incomplete");
  const std::uint32_t offset = ReadLe32(b, 10);
  const std::uint32_t dib = ReadLe32(b, 14);
  ImageHeader h{.format = "bmp"};
  std::uint32_t bpp = 0;
  std::uint32_t compression = 0;
  if (dib == 12) {
    h.width = ReadLe16(b, 18);
    h.height = ReadLe16(b, 20);
    bpp = ReadLe16(b, 24);
  } else {
    if (b.size() < 34) return Invalid("truncated BMP: header incomplete");
    h.width = static_cast<std::int32_t>(ReadLe32(b, 18));
    h.height = static_cast<std::int32_t>(ReadLe32(b, 22));
    if (h.height < 0) h.height = -h.height;  // Top-down bitmap.
    bpp = ReadLe16(b, 28);
    compression = ReadLe32(b, 30);
  }
  if (compression == 0 && bpp > 0 && h.width > 0 && h.width <= (std::int64_t{1} << 20) &&
      h.height <= (std::int64_t{1} << 20)) {
    const std::int64_t stride = (h.width * bpp + 31) / 32 * 4;
    const std::int64_t need = std::int64_t{offset} + stride * h.height;
    if (static_cast<std::int64_t>(b.size()) < need) {
      return Invalid("truncated BMP: needs " + std::to_string(need) + " bytes, the file has " +
                     std::to_string(b.size()));
    }
  }
  return h;
}

}  // namespace

Result<ImageHeader> ProbeImageHeader(std::span<const std::uint8_t> b) {
  if (b.empty()) return Invalid("empty image data (0 bytes)");
  Result<ImageHeader> header = ImageHeader{.format = "other"};
  static constexpr std::uint8_t kPngSig[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (b.size() >= 8 && std::memcmp(b.data(), kPngSig, 8) == 0) {
    header = ProbePng(b);
  } else if (b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) {
    header = ProbeJpeg(b);
  } else if (b.size() >= 2 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6') {
    header = ProbePnm(b);
  } else if (b.size() >= 2 && b[0] == 'B' && b[1] == 'M') {
    header = ProbeBmp(b);
  } else if (b.size() < 8) {
    return Invalid("image data too short (" + std::to_string(b.size()) + " bytes)");
  }
  if (!header) return header;
  if (header->format != "other" && (header->width <= 0 || header->height <= 0)) {
    return Invalid("the " + header->format + " header gives a size of " +
                   std::to_string(header->width) + "x" + std::to_string(header->height));
  }
  return header;
}

namespace internal {

Result<cv::Mat> DecodeImageMat(std::span<const std::uint8_t> bytes, std::int64_t max_pixels) {
  RN_ASSIGN_OR_RETURN(const ImageHeader header, ProbeImageHeader(bytes));
  if (header.format != "other" && header.width * header.height > max_pixels) {
    return MakeError(ErrorCode::kResourceExhausted, "image is ", header.width, "x", header.height,
                     " = ", header.width * header.height, " pixels, more than max_pixels ",
                     max_pixels, " (refused before decoding)");
  }
  cv::Mat decoded;
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1,
                      const_cast<std::uint8_t*>(bytes.data()));
    decoded = cv::imdecode(raw, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInvalidArgument, "cannot decode ", header.format,
                     " image: ", e.what());
  } catch (const std::bad_alloc&) {
    return MakeError(ErrorCode::kResourceExhausted, "out of memory decoding the image");
  }
  if (decoded.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "cannot decode the ", header.format,
                     " image data (", bytes.size(), " bytes): corrupt or unsupported");
  }
  if (static_cast<std::int64_t>(decoded.rows) * decoded.cols > max_pixels) {
    return MakeError(ErrorCode::kResourceExhausted, "image is ", decoded.cols, "x", decoded.rows,
                     " pixels, more than max_pixels ", max_pixels);
  }
  try {
    if (decoded.depth() == CV_16U) {
      cv::Mat eight;
      decoded.convertTo(eight, CV_8U, 1.0 / 257.0);
      decoded = eight;
    } else if (decoded.depth() != CV_8U) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "unsupported sample depth (only 8- and 16-bit images are read)");
    }
    switch (decoded.channels()) {
      case 1:
      case 3:
      case 4:
        return decoded;
      case 2: {  // Grey + alpha.
        cv::Mat out(decoded.rows, decoded.cols, CV_8UC4);
        for (int r = 0; r < decoded.rows; ++r) {
          for (int c = 0; c < decoded.cols; ++c) {
            const auto ga = decoded.at<cv::Vec2b>(r, c);
            out.at<cv::Vec4b>(r, c) = cv::Vec4b(ga[0], ga[0], ga[0], ga[1]);
          }
        }
        return out;
      }
      default:
        return MakeError(ErrorCode::kInvalidArgument, "unsupported channel count ",
                         decoded.channels());
    }
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "converting the decoded image: ", e.what());
  } catch (const std::bad_alloc&) {
    return MakeError(ErrorCode::kResourceExhausted, "out of memory decoding the image");
  }
}

}  // namespace internal

Result<Image> DecodeImage(std::span<const std::uint8_t> bytes, std::int64_t max_pixels) {
  RN_ASSIGN_OR_RETURN(cv::Mat decoded, internal::DecodeImageMat(bytes, max_pixels));
  try {
    cv::Mat out;
    switch (decoded.channels()) {
      case 3:
        cv::cvtColor(decoded, out, cv::COLOR_BGR2RGB);
        break;
      case 4:
        cv::cvtColor(decoded, out, cv::COLOR_BGRA2RGBA);
        break;
      default:
        out = decoded;
        break;
    }
    if (!out.isContinuous()) out = out.clone();
    Image image{.width = out.cols, .height = out.rows, .channels = out.channels()};
    image.pixels.assign(out.data, out.data + image.size_bytes());
    return image;
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "converting the decoded image: ", e.what());
  } catch (const std::bad_alloc&) {
    return MakeError(ErrorCode::kResourceExhausted, "out of memory decoding the image");
  }
}

namespace internal {

Result<EncodedImage> EncodePngMat(const cv::Mat& image) {
  const int type = image.type();
  if (image.empty() ||
      (type != CV_8UC1 && type != CV_8UC3 && type != CV_8UC4 && type != CV_16UC1)) {
    return MakeError(ErrorCode::kInvalidArgument, "cannot encode a ", image.cols, "x", image.rows,
                     " image of OpenCV type ", type, " as PNG");
  }
  try {
    // Only the strategy is given: OpenCV then keeps its fast settings (Sub filter, level 1).
    static const std::vector<int> kParams = {cv::IMWRITE_PNG_STRATEGY,
                                             cv::IMWRITE_PNG_STRATEGY_DEFAULT};
    EncodedImage png;
    if (!cv::imencode(".png", image, png, kParams)) {
      return MakeError(ErrorCode::kInternal, "OpenCV could not encode a PNG");
    }
    return png;
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "encoding PNG: ", e.what());
  } catch (const std::bad_alloc&) {
    return MakeError(ErrorCode::kResourceExhausted, "out of memory encoding a PNG");
  }
}

}  // namespace internal

Result<EncodedImage> EncodePng(const Image& image) {
  if (image.width <= 0 || image.height <= 0) {
    return MakeError(ErrorCode::kInvalidArgument, "cannot encode an empty image (", image.width,
                     "x", image.height, ")");
  }
  if (image.channels != 1 && image.channels != 3 && image.channels != 4) {
    return MakeError(ErrorCode::kInvalidArgument, "Image.channels must be 1, 3 or 4, got ",
                     image.channels);
  }
  if (image.pixels.size() != image.size_bytes()) {
    return MakeError(ErrorCode::kInvalidArgument, "Image.pixels has ", image.pixels.size(),
                     " bytes, expected ", image.size_bytes(), " for ", image.width, "x",
                     image.height, "x", image.channels);
  }
  try {
    const cv::Mat view(image.height, image.width, CV_8UC(image.channels),
                       const_cast<std::uint8_t*>(image.pixels.data()));
    cv::Mat bgr;
    if (image.channels == 3) {
      cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
    } else if (image.channels == 4) {
      cv::cvtColor(view, bgr, cv::COLOR_RGBA2BGRA);
    } else {
      bgr = view;
    }
    return internal::EncodePngMat(bgr);
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "encoding PNG: ", e.what());
  } catch (const std::bad_alloc&) {
    return MakeError(ErrorCode::kResourceExhausted, "out of memory encoding a PNG");
  }
}

Result<EncodedImage> EncodePng16(const Raster<std::uint16_t>& raster) {
  if (raster.rows <= 0 || raster.cols <= 0) {
    return MakeError(ErrorCode::kInvalidArgument, "cannot encode an empty raster (", raster.rows,
                     "x", raster.cols, ")");
  }
  if (raster.data.size() != static_cast<std::size_t>(raster.rows) * raster.cols) {
    return MakeError(ErrorCode::kInvalidArgument, "raster has ", raster.data.size(),
                     " values, expected ", raster.rows, "x", raster.cols);
  }
  const cv::Mat view(raster.rows, raster.cols, CV_16UC1,
                     const_cast<std::uint16_t*>(raster.data.data()));
  return internal::EncodePngMat(view);
}

Result<std::vector<std::uint8_t>> ReadFileBytes(const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    return MakeError(ErrorCode::kNotFound, "file not found: ", path.string());
  }
  if (!std::filesystem::is_regular_file(status)) {
    return MakeError(ErrorCode::kInvalidArgument, "not a regular file: ", path.string());
  }
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) {
    return MakeError(ErrorCode::kPermissionDenied, "cannot stat ", path.string(), ": ",
                     ec.message());
  }
  if (size == 0) return MakeError(ErrorCode::kInvalidArgument, "file is empty: ", path.string());
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return MakeError(ErrorCode::kPermissionDenied, "cannot open ", path.string(), ": ",
                     std::strerror(errno));
  }
  std::vector<std::uint8_t> bytes;
  try {
    bytes.resize(size);
  } catch (const std::bad_alloc&) {
    return MakeError(ErrorCode::kResourceExhausted, "out of memory reading ", path.string(), " (",
                     size, " bytes)");
  }
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) {
    return MakeError(ErrorCode::kPermissionDenied, "short read from ", path.string(), ": got ",
                     in.gcount(), " of ", size, " bytes");
  }
  return bytes;
}

Result<Image> ReadImageFile(const std::filesystem::path& path, std::int64_t max_pixels) {
  RN_ASSIGN_OR_RETURN(const std::vector<std::uint8_t> bytes, ReadFileBytes(path));
  Result<Image> image = DecodeImage(bytes, max_pixels);
  if (!image) return WithContext(std::move(image).error(), "image " + path.string());
  return image;
}

Result<Raster<std::uint16_t>> ReadPng16(const std::filesystem::path& path,
                                        std::int64_t max_pixels) {
  RN_ASSIGN_OR_RETURN(const std::vector<std::uint8_t> bytes, ReadFileBytes(path));
  Result<ImageHeader> header = ProbeImageHeader(bytes);
  if (!header) return WithContext(std::move(header).error(), "image " + path.string());
  if (header->format != "png") {
    return MakeError(ErrorCode::kInvalidArgument, "image ", path.string(), " is ", header->format,
                     ", not a 16-bit PNG");
  }
  if (header->width * header->height > max_pixels) {
    return MakeError(ErrorCode::kResourceExhausted, "image ", path.string(), " is ", header->width,
                     "x", header->height, ", more than max_pixels ", max_pixels);
  }
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1,
                      const_cast<std::uint8_t*>(bytes.data()));
    const cv::Mat m = cv::imdecode(raw, cv::IMREAD_UNCHANGED);
    if (m.empty() || m.type() != CV_16UC1) {
      return MakeError(ErrorCode::kInvalidArgument, "image ", path.string(), " is ",
                       m.empty() ? std::string("undecodable")
                                 : std::to_string(m.channels()) + "-channel " +
                                       (m.depth() == CV_8U ? "8-bit" : "non-16-bit"),
                       ", not a 16-bit grey PNG");
    }
    Raster<std::uint16_t> out(m.rows, m.cols);
    for (int r = 0; r < m.rows; ++r) {
      const auto* row = m.ptr<std::uint16_t>(r);
      std::copy(row, row + m.cols, out.data.begin() + static_cast<std::ptrdiff_t>(r) * m.cols);
    }
    return out;
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInvalidArgument, "cannot decode ", path.string(), ": ", e.what());
  } catch (const std::bad_alloc&) {
    return MakeError(ErrorCode::kResourceExhausted, "out of memory decoding ", path.string());
  }
}

Status WriteFileBytes(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    return MakeError(ErrorCode::kPermissionDenied, "cannot write ", path.string(), ": ",
                     std::strerror(errno));
  }
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    return MakeError(ErrorCode::kPermissionDenied, "writing ", path.string(),
                     " failed: ", std::strerror(errno));
  }
  return OkStatus();
}

Status WritePng(const std::filesystem::path& path, const Image& image) {
  Result<EncodedImage> png = EncodePng(image);
  if (!png) return WithContext(std::move(png).error(), "writing " + path.string());
  return WriteFileBytes(path, *png);
}

Status WritePng16(const std::filesystem::path& path, const Raster<std::uint16_t>& raster) {
  Result<EncodedImage> png = EncodePng16(raster);
  if (!png) return WithContext(std::move(png).error(), "writing " + path.string());
  return WriteFileBytes(path, *png);
}

}  // namespace reasonnavi::preprocess
