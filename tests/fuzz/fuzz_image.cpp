// libFuzzer target: image header probing and decoding from memory (PNG, PGM/PNM, JPEG, BMP),
// the first step of every raster map load.
#include <cstddef>
#include <cstdint>
#include <span>

#include "reasonnavi/preprocess/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  (void)reasonnavi::preprocess::ProbeImageHeader(bytes);
  // A small pixel budget: the decoder's refusal path is exercised, and no iteration allocates
  // more than a few MB.
  (void)reasonnavi::preprocess::DecodeImage(bytes, std::int64_t{1} << 20);
  return 0;
}
