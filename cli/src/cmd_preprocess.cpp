// `reasonnavi preprocess INPUT -o site.db [...]`: loads a floor plan (DXF, raster image or ROS
// map_server YAML), runs the one-time preprocessing (rooms, room graph, Poisson-disk nodes,
// MLLM renders) and writes the map into a site bundle, all or nothing. An existing bundle gets
// the map added (or replaced by --map-name), so one bundle can hold several floors.
// GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3 (GCC PR 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/core/hash.hpp"
#include "reasonnavi/core/progress.hpp"
#include "reasonnavi/preprocess/image_io.hpp"
#include "reasonnavi/preprocess/map_cleaning.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"
#include "reasonnavi/preprocess/pipeline.hpp"

namespace reasonnavi::cli {
namespace {

struct PreprocessOptions {
  std::string input;
  std::string output;
  preprocess::LoadOptions load;
  std::optional<double> resolution_m;
  std::vector<double> origin;
  std::optional<int> free_threshold;
  std::optional<int> occupied_threshold;
  std::optional<std::string> wall_layers;
  std::optional<std::string> units;
  std::string method;
  bool no_clean = false;
  std::string cleaning_png;
  std::vector<std::string> params;
  preprocess::PreprocessConfig config;
  bool quiet = false;
};

// The image a ROS map YAML names (`image: map.pgm`), relative to the YAML's directory.
std::optional<std::filesystem::path> RosImagePath(const std::filesystem::path& yaml) {
  std::ifstream in(yaml);
  std::string line;
  const std::regex key(R"(^\s*image\s*:\s*["']?([^"'#]*?)["']?\s*(#.*)?$)");
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_match(line, m, key) && !m[1].str().empty()) {
      std::filesystem::path image = m[1].str();
      return image.is_absolute() ? image : yaml.parent_path() / image;
    }
  }
  return std::nullopt;
}

// SHA-256 of the input file; for a ROS map, of the YAML followed by its image.
Result<std::string> SourceSha256(const std::filesystem::path& input) {
  std::string ext = input.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::vector<std::filesystem::path> files{input};
  if (ext == ".yaml" || ext == ".yml") {
    if (auto image = RosImagePath(input)) files.push_back(*image);
  }
  Sha256 hash;
  for (const auto& file : files) {
    std::ifstream in(file, std::ios::binary);
    if (!in) {
      return MakeError(ErrorCode::kNotFound, "cannot read ", file.string(), " for its sha256");
    }
    std::vector<char> buf(1 << 16);
    while (in.read(buf.data(), static_cast<std::streamsize>(buf.size())) || in.gcount() > 0) {
      hash.Update(std::string_view(buf.data(), static_cast<std::size_t>(in.gcount())));
    }
  }
  const auto digest = hash.Finish();
  return ToHex(digest);
}

// Fails early (before minutes of work) when the bundle cannot be written.
Status CheckOutputWritable(const std::filesystem::path& output) {
  std::filesystem::path dir = output.parent_path();
  if (dir.empty()) dir = ".";
  if (!std::filesystem::is_directory(dir)) {
    return MakeError(ErrorCode::kPermissionDenied, "output ", output.string(), ": directory ",
                     dir.string(), " does not exist");
  }
  if (std::filesystem::is_directory(output)) {
    return MakeError(ErrorCode::kPermissionDenied, "output ", output.string(), " is a directory");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    return MakeError(ErrorCode::kPermissionDenied, "output ", output.string(), ": directory ",
                     dir.string(), " is not writable");
  }
  if (std::filesystem::exists(output) && ::access(output.c_str(), W_OK) != 0) {
    return MakeError(ErrorCode::kPermissionDenied, "output ", output.string(), " is not writable");
  }
  return OkStatus();
}

// The numeric parameters --param may set, by their ParametersJson name.
std::map<std::string, double*> TunableParameters(preprocess::PreprocessConfig& c) {
  return {
      {"cleaning.min_passage_width_m", &c.cleaning.min_passage_width_m},
      {"cleaning.reattach_distance_m", &c.cleaning.reattach_distance_m},
      {"cleaning.min_region_area_m2", &c.cleaning.min_region_area_m2},
      {"cleaning.max_unknown_fraction", &c.cleaning.max_unknown_fraction},
      {"cleaning.sparse_closing_m", &c.cleaning.sparse_closing_m},
      {"cleaning.max_clutter_area_m2", &c.cleaning.max_clutter_area_m2},
      {"cleaning.max_clutter_elongation", &c.cleaning.max_clutter_elongation},
      {"cleaning.max_wall_gap_m", &c.cleaning.max_wall_gap_m},
      {"cleaning.min_wall_run_m", &c.cleaning.min_wall_run_m},
      {"cleaning.min_direction_share", &c.cleaning.min_direction_share},
      {"cleaning.envelope_gap_m", &c.cleaning.envelope_gap_m},
      {"segmentation.min_room_area_m2", &c.segmentation.min_room_area_m2},
      {"segmentation.min_component_area_m2", &c.segmentation.min_component_area_m2},
      {"segmentation.wall_closing_radius_m", &c.segmentation.wall_closing_radius_m},
      {"segmentation.paper_blur_sigma_m", &c.segmentation.paper_blur_sigma_m},
      {"segmentation.paper_wall_dilation_m", &c.segmentation.paper_wall_dilation_m},
      {"segmentation.max_door_width_m", &c.segmentation.max_door_width_m},
      {"segmentation.min_core_clearance_m", &c.segmentation.min_core_clearance_m},
      {"segmentation.min_persistence_m", &c.segmentation.min_persistence_m},
      {"segmentation.min_peak_ratio", &c.segmentation.min_peak_ratio},
      {"segmentation.min_core_area_m2", &c.segmentation.min_core_area_m2},
      {"segmentation.max_furniture_area_m2", &c.segmentation.max_furniture_area_m2},
      {"segmentation.max_furniture_elongation", &c.segmentation.max_furniture_elongation},
      {"segmentation.min_opening_ratio", &c.segmentation.min_opening_ratio},
  };
}

// Applies `--param KEY=VALUE` settings; Validate checks the values afterwards.
Status ApplyParams(const std::vector<std::string>& params, preprocess::PreprocessConfig& config) {
  auto tunable = TunableParameters(config);
  for (const std::string& param : params) {
    const auto eq = param.find('=');
    const std::string key = param.substr(0, eq);
    const auto it = tunable.find(key);
    if (eq == std::string::npos || it == tunable.end()) {
      std::string known;
      for (const auto& [name, field] : tunable) known += (known.empty() ? "" : ", ") + name;
      return MakeError(ErrorCode::kInvalidArgument, "--param ", param,
                       ": expected KEY=VALUE with KEY one of ", known);
    }
    const std::string value = param.substr(eq + 1);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size()) {
      return MakeError(ErrorCode::kInvalidArgument, "--param ", key, ": '", value,
                       "' is not a number");
    }
    *it->second = v;
  }
  return OkStatus();
}

// Preprocess in its two calls, writing the cleaning's debug render between them when asked.
Result<SiteMap> RunStages(FloorPlan plan, const PreprocessOptions& o, Progress* progress) {
  RN_ASSIGN_OR_RETURN(preprocess::MapCleaning cleaning,
                      preprocess::CleanStage(plan.grid, o.config, progress));
  if (!o.cleaning_png.empty()) {
    RN_ASSIGN_OR_RETURN(Image debug, preprocess::RenderCleaning(plan.grid, cleaning));
    if (auto s = preprocess::WritePng(o.cleaning_png, debug); !s) {
      return WithContext(s.error(), "--cleaning-png");
    }
  }
  return preprocess::PreprocessCleaned(std::move(plan), cleaning, o.config, progress);
}

int RunPreprocess(PreprocessOptions& o) {
  o.config.cleaning.enabled = !o.no_clean;
  if (auto s = ApplyParams(o.params, o.config); !s) return ReportError(s.error());
  if (o.resolution_m) {
    o.load.image.resolution_m = *o.resolution_m;
    o.load.dxf.resolution_m = *o.resolution_m;
  }
  if (!o.origin.empty()) o.load.image.origin = Point2{.x = o.origin[0], .y = o.origin[1]};
  o.load.image.free_threshold = o.free_threshold;
  o.load.image.occupied_threshold = o.occupied_threshold;
  if (o.wall_layers) o.load.dxf.wall_layers_regex = *o.wall_layers;
  o.load.dxf.units = o.units;
  if (o.method == "paper") {
    o.config.segmentation.method = preprocess::SegmentationMethod::kPaper;
  } else if (o.method == "adaptive") {
    o.config.segmentation.method = preprocess::SegmentationMethod::kAdaptive;
  }
  if (auto s = preprocess::Validate(o.config); !s) return ReportError(s.error());
  if (!std::filesystem::exists(o.input)) {
    return ReportError(MakeError(ErrorCode::kNotFound, "input ", o.input, " does not exist"));
  }
  if (auto s = CheckOutputWritable(o.output); !s) return ReportError(s.error());

  if (!o.quiet) std::fprintf(stderr, "reasonnavi preprocess: loading %s\n", o.input.c_str());
  auto plan = preprocess::LoadFloorPlan(o.input, o.load);
  if (!plan) return ReportError(plan.error());
  if (!o.quiet && !plan->notes.empty()) {
    std::fprintf(stderr, "reasonnavi preprocess: %s\n", plan->notes.c_str());
  }
  auto sha = SourceSha256(o.input);
  if (!sha) return ReportError(sha.error());

  auto progress = std::make_unique<Progress>("preprocess", preprocess::kPreprocessStages, !o.quiet);
  auto site = RunStages(std::move(*plan), o, progress.get());
  progress->Finish();
  if (!site) return ReportError(site.error());
  if (!o.quiet && o.config.cleaning.enabled) {
    std::fprintf(stderr, "reasonnavi preprocess: %s\n", site->plan.notes.c_str());
  }
  site->provenance.source_sha256 = *sha;
  site->provenance.source_path = std::filesystem::absolute(o.input).lexically_normal().string();

  std::vector<SiteMap> maps;  // The site moved in, not copied: tens of MB on a large map.
  maps.push_back(std::move(*site));
  if (auto s = cache::WriteNewBundle(o.output, maps); !s) return ReportError(s.error());
  const SiteMap& written = maps.front();
  std::printf("%s: map \"%s\": %zu rooms, %zu nodes, %zu renders\n", o.output.c_str(),
              written.name.c_str(), written.rooms.size(), written.nodes.size(),
              written.renders.size());
  return kExitOk;
}

}  // namespace

Command AddPreprocessCommand(CLI::App& app) {
  auto o = std::make_shared<PreprocessOptions>();
  CLI::App* sub = app.add_subcommand(
      "preprocess",
      "Floor plan (DXF, PNG/JPG/PGM/BMP image, or ROS map.yaml) -> site bundle with rooms, "
      "room graph, navigation nodes and MLLM renders");
  sub->add_option("input", o->input, "Floor plan file")->required();
  sub->add_option("-o,--output", o->output, "Site bundle to create or add the map to")->required();
  sub->add_option("--map-name", o->config.map_name, "Name of this floor in the bundle")
      ->capture_default_str();
  sub->add_option("--resolution", o->resolution_m, "Cell size of image and DXF grids [m/px]")
      ->check(CLI::PositiveNumber);
  sub->add_option("--origin", o->origin, "World x,y of the image's lower-left corner [m]")
      ->delimiter(',')
      ->expected(2);
  sub->add_option("--free-threshold", o->free_threshold,
                  "Grey level at or above which a pixel is free (default: Otsu)")
      ->check(CLI::Range(0, 255));
  sub->add_option("--occupied-threshold", o->occupied_threshold,
                  "Grey level at or below which a pixel is a wall (default: Otsu)")
      ->check(CLI::Range(0, 255));
  sub->add_flag("--negate", o->load.image.negate, "Image: dark means free");
  sub->add_option("--wall-layers", o->wall_layers, "DXF: regex selecting wall layers");
  sub->add_option("--units", o->units, "DXF: drawing units, overriding $INSUNITS")
      ->check(CLI::IsMember({"m", "cm", "mm", "in", "ft"}));
  sub->add_option("--method", o->method, "Room segmentation: adaptive (default) or paper")
      ->check(CLI::IsMember({"adaptive", "paper"}));
  sub->add_option("--min-room-area", o->config.segmentation.min_room_area_m2,
                  "Smaller rooms are merged into a neighbour [m^2]")
      ->capture_default_str();
  sub->add_option("--radius", o->config.nodes.radius_m, "Node spacing (Poisson-disk) [m]")
      ->capture_default_str();
  sub->add_option("--wall-padding", o->config.nodes.wall_padding_m,
                  "Nodes keep this clearance from walls [m]")
      ->capture_default_str();
  sub->add_option("--seed", o->config.nodes.random_seed, "Node sampling seed")
      ->capture_default_str();
  sub->add_flag("--no-clean", o->no_clean,
                "Segment the map as it is: no removal of rays, specks and clutter, no wall "
                "completion (drawn plans need none)");
  sub->add_option("--param", o->params,
                  "Set a cleaning or segmentation parameter, e.g. "
                  "--param segmentation.min_peak_ratio=1.5 (names as in inspect's parameters)");
  sub->add_option("--cleaning-png", o->cleaning_png,
                  "Write what map cleaning removed (orange: free space, blue: clutter) and "
                  "added (red: walls) over the map, as a PNG");
  sub->add_flag("-q,--quiet", o->quiet, "No progress output");
  return Command{.app = sub, .run = [o] { return RunPreprocess(*o); }};
}

}  // namespace reasonnavi::cli
