// libFuzzer target: the ROS map_server YAML (LoadRosMap), with a valid 10 x 10 PGM beside it so
// that YAML naming `map.pgm` goes on to the thresholds and the grid.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"

namespace {

void WriteImage() {
  std::string pgm = "P5\n10 10\n255\n";
  for (int r = 0; r < 10; ++r) {
    for (int c = 0; c < 10; ++c) {
      const bool wall = r == 0 || c == 0 || r == 9 || c == 9;
      pgm.push_back(static_cast<char>(wall ? 0 : 254));
    }
  }
  reasonnavi::fuzz::WriteScratch("map.pgm", reinterpret_cast<const std::uint8_t*>(pgm.data()),
                                 pgm.size());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool kImageWritten = (WriteImage(), true);
  (void)kImageWritten;
  const auto yaml = reasonnavi::fuzz::WriteScratch("map.yaml", data, size);
  (void)reasonnavi::preprocess::LoadRosMap(yaml, std::int64_t{1} << 20);
  return 0;
}
