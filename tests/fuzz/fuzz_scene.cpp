// libFuzzer target: scene.json (sim::LoadScene). The map loader hands back a fixed 8 m x 6 m
// room whatever the scene names, so objects, rooms and episodes are validated against it.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fuzz_support.hpp"
#include "reasonnavi/sim/scene.hpp"

namespace {

reasonnavi::OccupancyGrid Room() {
  using reasonnavi::CellState;
  const reasonnavi::GridFrame frame{
      .rows = 120, .cols = 160, .resolution_m = 0.05, .origin = {0.0, 0.0}};
  reasonnavi::OccupancyGrid grid{frame, std::vector<CellState>(frame.size(), CellState::kFree)};
  for (int r = 0; r < frame.rows; ++r) {
    for (int c = 0; c < frame.cols; ++c) {
      if (r < 4 || c < 4 || r >= frame.rows - 4 || c >= frame.cols - 4) {
        grid.cells[frame.Index({r, c})] = CellState::kOccupied;
      }
    }
  }
  return grid;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const reasonnavi::OccupancyGrid kRoom = Room();
  const auto path = reasonnavi::fuzz::WriteScratch("scene.json", data, size);
  const reasonnavi::sim::MapLoader loader =
      [](const reasonnavi::sim::MapRef&) -> reasonnavi::Result<reasonnavi::OccupancyGrid> {
    return kRoom;
  };
  (void)reasonnavi::sim::LoadScene(path, loader);
  return 0;
}
