// `reasonnavi scene generate --seed 7 --rooms 6 [--labels none|names|all] -o scenes/house_007/`:
// a procedural house (scene.json + map.png + plan.png + plan.dxf); --labels sets the plans' text.
// `reasonnavi scene from-map map.yaml --seed 3 -o scenes/willow/`: furniture for a real map
// (ROS YAML, raster image with --resolution/--origin, or DXF); scene.json refers to the map.
#pragma GCC diagnostic ignored "-Wrestrict"  // GCC PR 105329 false positive in std::string.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "reasonnavi/deploy/scene_map.hpp"
#include "reasonnavi/sim/scene_generation.hpp"

namespace reasonnavi::cli {

namespace {

struct SceneOptions {
  std::uint64_t seed = 1;
  int rooms = 6;
  std::string out;
  std::string name;
  std::string map;
  std::optional<double> resolution;
  std::vector<double> origin;
  double door_clearance = sim::FurnishConfig{}.door_clearance_m;
  std::string labels = "names";
};

constexpr const char* kLabelsHelp =
    "Text on plan.png and plan.dxf: none, names (room names) or all (room names and each "
    "furniture piece's category); scene.json keeps the ground truth either way";

int RunGenerate(const SceneOptions& o) {
  auto labels = sim::ParsePlanLabels(o.labels);
  if (!labels) return ReportError(WithContext(labels.error(), "--labels"));
  sim::HouseConfig config;
  config.labels = *labels;
  config.random_seed = o.seed;
  config.rooms = o.rooms;
  config.name =
      o.name.empty() ? std::filesystem::path(o.out).lexically_normal().filename().string() : o.name;
  if (config.name.empty())
    config.name = std::filesystem::path(o.out).lexically_normal().parent_path().filename().string();
  auto house = sim::GenerateHouse(config);
  if (!house) return ReportError(house.error());
  if (auto s = sim::WriteGeneratedScene(*house, o.out); !s) return ReportError(s.error());
  std::printf(
      "wrote %s: %zu rooms, %zu objects (scene.json, map.png, plan.png, plan.dxf; plan labels: "
      "%s)\n",
      o.out.c_str(), house->scene.rooms.size(), house->scene.objects.size(), o.labels.c_str());
  return kExitOk;
}

int RunFromMap(const SceneOptions& o) {
  namespace fs = std::filesystem;
  const fs::path map_path = o.map;
  if (!fs::exists(map_path))
    return ReportError(MakeError(ErrorCode::kNotFound, o.map, ": no such map file"));
  std::string ext = map_path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  sim::MapRef ref;
  ref.path = map_path;
  if (ext == ".yaml" || ext == ".yml") {
    ref.kind = sim::MapRefKind::kYaml;
  } else if (ext == ".dxf") {
    ref.kind = sim::MapRefKind::kDxf;
    if (o.resolution) {
      ref.resolution_m = *o.resolution;
      ref.has_resolution = true;
    }
  } else {
    ref.kind = sim::MapRefKind::kImage;
    ref.resolution_m = o.resolution.value_or(0.05);
    ref.has_resolution = true;
    if (o.origin.size() == 2) ref.origin = {o.origin[0], o.origin[1]};
  }
  std::error_code ec;
  fs::create_directories(o.out, ec);
  ref.relative_path =
      fs::relative(fs::absolute(map_path), fs::absolute(o.out), ec).generic_string();
  if (ec || ref.relative_path.empty()) ref.relative_path = fs::absolute(map_path).generic_string();
  // Unknown cells are kept: plan.png draws them grey (scenes load them as walls).
  auto grid = deploy::LoadSceneMap(ref, deploy::UnknownCells::kKeep);
  if (!grid) return ReportError(WithContext(grid.error(), "loading " + o.map));
  if (ref.kind == sim::MapRefKind::kImage) ref.origin = grid->frame.origin;
  auto labels = sim::ParsePlanLabels(o.labels);
  if (!labels) return ReportError(WithContext(labels.error(), "--labels"));
  sim::FurnishConfig config;
  config.labels = *labels;
  config.random_seed = o.seed;
  config.door_clearance_m = o.door_clearance;
  config.name = o.name.empty() ? fs::path(o.out).lexically_normal().filename().string() : o.name;
  if (config.name.empty())
    config.name = fs::path(o.out).lexically_normal().parent_path().filename().string();
  if (config.name.empty()) config.name = map_path.stem().string();
  auto scene = sim::FurnishMap(*grid, ref, config);
  if (!scene) return ReportError(WithContext(scene.error(), o.map));
  if (auto s = sim::WriteGeneratedScene(*scene, o.out); !s) return ReportError(s.error());
  std::printf("wrote %s: %zu rooms, %zu objects on %s (scene.json, plan.png, plan.dxf)\n",
              o.out.c_str(), scene->scene.rooms.size(), scene->scene.objects.size(), o.map.c_str());
  return kExitOk;
}

}  // namespace

Command AddSceneCommand(CLI::App& app) {
  auto opts = std::make_shared<SceneOptions>();
  CLI::App* scene = app.add_subcommand(
      "scene", "Make evaluation scenes (procedural houses, furnished real maps)");
  scene->require_subcommand(1);
  CLI::App* gen = scene->add_subcommand("generate", "Generate a procedural house");
  gen->add_option("--seed", opts->seed, "Random seed")->default_val(1);
  gen->add_option("--rooms", opts->rooms, "Number of rooms, hallway included (2..12)")
      ->default_val(6);
  gen->add_option("-o,--out", opts->out, "Output scene folder")->required();
  gen->add_option("--name", opts->name, "Scene name (default: the folder name)");
  gen->add_option("--labels", opts->labels, kLabelsHelp)->default_val("names");
  CLI::App* from = scene->add_subcommand("from-map", "Furnish a real map (ROS yaml, image, DXF)");
  from->add_option("map", opts->map, "Map file: map.yaml, an image or a DXF")->required();
  from->add_option("--seed", opts->seed, "Random seed")->default_val(1);
  from->add_option("-o,--out", opts->out, "Output scene folder")->required();
  from->add_option("--name", opts->name, "Scene name (default: the folder name)");
  from->add_option("--resolution", opts->resolution, "Image maps: metres per pixel (default 0.05)");
  from->add_option("--origin", opts->origin, "Image maps: world x y of the lower-left corner")
      ->expected(2);
  from->add_option("--labels", opts->labels, kLabelsHelp)->default_val("names");
  from->add_option("--door-clearance", opts->door_clearance,
                   "Room finder: free-space clearance [m] that separates rooms");
  return {scene, [opts, gen, from] {
            if (gen->parsed()) return RunGenerate(*opts);
            if (from->parsed()) return RunFromMap(*opts);
            return kExitBadInput;
          }};
}

}  // namespace reasonnavi::cli
