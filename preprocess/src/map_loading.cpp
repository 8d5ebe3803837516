// map_loading.cpp: LoadFloorPlan's dispatch by file extension.
#include "reasonnavi/preprocess/map_loading.hpp"

#include <algorithm>
#include <cctype>
#include <string>

namespace reasonnavi::preprocess {

Result<FloorPlan> LoadFloorPlan(const std::filesystem::path& path, const LoadOptions& options) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return MakeError(ErrorCode::kNotFound, "floor plan not found: ", path.string());
  }
  if (ext == ".yaml" || ext == ".yml") return LoadRosMap(path, options.image.max_pixels);
  if (ext == ".dxf") return LoadDxfMap(path, options.dxf);
  return LoadImageMap(path, options.image);
}

}  // namespace reasonnavi::preprocess
