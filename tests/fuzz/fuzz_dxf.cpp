// libFuzzer target: ASCII DXF drawings (LoadDxfMap: dxflib's parser, units, wall layers, the
// rasterised grid and the room labels), with a small grid and render budget per input.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = reasonnavi::fuzz::WriteScratch("plan.dxf", data, size);
  reasonnavi::preprocess::DxfLoadConfig config;
  config.max_cells = std::int64_t{1} << 18;
  config.render_long_side_px = 256;
  (void)reasonnavi::preprocess::LoadDxfMap(path, config);
  return 0;
}
