// One-time preprocessing of a floor: segmentation -> room graph -> nodes -> renders.
// See pipeline.hpp.
// GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3 (GCC PR 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "reasonnavi/preprocess/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <future>
#include <string>
#include <system_error>
#include <utility>

#include "loader_common.hpp"
#include "reasonnavi/core/text.hpp"
#include "reasonnavi/core/version.hpp"

namespace reasonnavi::preprocess {
namespace {

std::string NowUtcIso8601() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string MethodName(SegmentationMethod method) {
  return method == SegmentationMethod::kPaper ? "paper" : "adaptive";
}

// "key":value pairs joined into an object.
class Object {
 public:
  Object& Num(const char* key, double v) { return Raw(key, JsonNumber(v)); }
  Object& Int(const char* key, long long v) { return Raw(key, std::to_string(v)); }
  Object& Str(const char* key, const std::string& v) { return Raw(key, JsonQuote(v)); }
  Object& Raw(const char* key, const std::string& v) {
    text_ += (text_.empty() ? "" : ",") + JsonQuote(key) + ":" + v;
    return *this;
  }
  std::string Done() const { return "{" + text_ + "}"; }

 private:
  std::string text_;
};

void Advance(Progress* progress, const char* next_stage) {
  if (progress == nullptr) return;
  progress->Advance();
  if (next_stage != nullptr) progress->SetDetail(next_stage);
}

// Labels of the cleaned grid's segmentation, restricted to cells free in the input grid: cells
// free only after cleaning (clutter) get none, and input-free cells under an added wall line or
// left out as thin free space inside the building take the room of the labelled cell they
// are reached from first (8-connected flood through such cells, ring by ring; a ring's cells in
// the order of the cells they were reached from, each reached cell's 3x3 scan in row-major
// order). The first ring is found by one pass over the fillable cells: each takes the label of
// its lowest-index labelled neighbour, and sorting by (that neighbour, cell) gives the order a
// flood from every labelled cell would push them in.
LabelImage LabelsOnInputFree(LabelImage labels, const OccupancyGrid& input,
                             const MapCleaning& cleaning) {
  LabelImage out = std::move(labels);
  const int rows = input.frame.rows;
  const int cols = input.frame.cols;
  for (std::size_t i = 0; i < out.data.size(); ++i) {
    if (input.cells[i] != CellState::kFree) out.data[i] = 0;
  }
  auto fillable = [&](std::int32_t j) {
    const auto k = static_cast<std::size_t>(j);
    const auto change = static_cast<CleaningChange>(cleaning.changes.data[k]);
    return (change == CleaningChange::kWallAdded || change == CleaningChange::kThinFree) &&
           input.cells[k] == CellState::kFree && out.data[k] == 0;
  };
  // Visits the 8-neighbourhood of cell i (itself included) in row-major order.
  auto around = [rows, cols](std::int32_t i, auto&& visit) {
    const int r = i / cols;
    const int c = i % cols;
    for (int rr = std::max(0, r - 1); rr <= std::min(rows - 1, r + 1); ++rr) {
      for (int cc = std::max(0, c - 1); cc <= std::min(cols - 1, c + 1); ++cc) {
        if (visit(rr * cols + cc)) return;
      }
    }
  };
  std::vector<std::pair<std::int32_t, std::int32_t>> first_ring;  // (reached from, cell).
  for (std::int32_t j = 0; j < static_cast<std::int32_t>(out.data.size()); ++j) {
    if (!fillable(j)) continue;
    around(j, [&](std::int32_t i) {
      if (out.data[static_cast<std::size_t>(i)] == 0) return false;
      first_ring.emplace_back(i, j);
      return true;
    });
  }
  std::sort(first_ring.begin(), first_ring.end());
  std::vector<std::int32_t> frontier;
  frontier.reserve(first_ring.size());
  for (const auto& [from, j] : first_ring) {
    out.data[static_cast<std::size_t>(j)] = out.data[static_cast<std::size_t>(from)];
    frontier.push_back(j);
  }
  std::vector<std::int32_t> next;
  while (!frontier.empty()) {
    next.clear();
    for (const std::int32_t i : frontier) {
      around(i, [&](std::int32_t j) {
        if (!fillable(j)) return false;
        out.data[static_cast<std::size_t>(j)] = out.data[static_cast<std::size_t>(i)];
        next.push_back(j);
        return false;
      });
    }
    std::swap(frontier, next);
  }
  return out;
}

// The input grid without the free space cleaning removed: nodes stand there (no nodes in ray
// fans).
OccupancyGrid WalkableGrid(const OccupancyGrid& input, const MapCleaning& cleaning) {
  OccupancyGrid walkable = input;
  for (std::size_t i = 0; i < walkable.cells.size(); ++i) {
    if (cleaning.changes.data[i] == static_cast<std::uint8_t>(CleaningChange::kFreeRemoved)) {
      walkable.cells[i] = CellState::kUnknown;
    }
  }
  return walkable;
}

// Node positions do not depend on the rooms (SampleNodes, AssignNodeRooms), so they are
// sampled without labels while the rooms are segmented, on another thread unless
// `threads` == 1 or none can be started.
class NodeSampling {
 public:
  NodeSampling(const OccupancyGrid& input, const MapCleaning& cleaning,
               const NodeSamplingConfig& config, int threads)
      : input_(input), cleaning_(cleaning), config_(config) {
    if (threads == 1) return;
    try {
      future_ = std::async(std::launch::async, [this] { return Run(); });
    } catch (const std::system_error&) {
      // No thread: sampled in Get on the caller's thread.
    }
  }

  // The walkable grid and the nodes sampled on it without rooms.
  Result<std::pair<OccupancyGrid, std::vector<NavNode>>> Get() {
    return future_.valid() ? future_.get() : Run();
  }

 private:
  Result<std::pair<OccupancyGrid, std::vector<NavNode>>> Run() const {
    OccupancyGrid walkable = WalkableGrid(input_, cleaning_);
    RN_ASSIGN_OR_RETURN(std::vector<NavNode> nodes, SampleNodes(walkable, {}, config_));
    return std::pair{std::move(walkable), std::move(nodes)};
  }

  const OccupancyGrid& input_;
  const MapCleaning& cleaning_;
  const NodeSamplingConfig& config_;
  std::future<Result<std::pair<OccupancyGrid, std::vector<NavNode>>>> future_;
};

// The sampled nodes given the rooms of `segmentation`. Rooms that get no node are absorbed
// (AbsorbRooms) and the nodes are assigned to the new rooms (AssignNodeRooms); positions do not
// depend on labels, so every room left has a node.
Result<std::vector<NavNode>> NodesInEveryRoom(RoomSegmentation& segmentation,
                                              NodeSampling& sampling, const GridFrame& frame,
                                              const PreprocessConfig& config) {
  RN_ASSIGN_OR_RETURN(auto sampled, sampling.Get());
  const OccupancyGrid& walkable = sampled.first;
  RN_ASSIGN_OR_RETURN(std::vector<NavNode> nodes,
                      AssignNodeRooms(sampled.second, walkable, segmentation.labels, config.nodes));
  std::vector<bool> without_node(static_cast<std::size_t>(segmentation.room_count), true);
  for (const NavNode& node : nodes) {
    if (node.room.valid() && node.room.value < segmentation.room_count) {
      without_node[static_cast<std::size_t>(node.room.value)] = false;
    }
  }
  if (std::find(without_node.begin(), without_node.end(), true) == without_node.end()) {
    return nodes;
  }
  RN_ASSIGN_OR_RETURN(segmentation,
                      AbsorbRooms(segmentation, without_node, frame, config.segmentation));
  return AssignNodeRooms(nodes, walkable, segmentation.labels, config.nodes);
}

}  // namespace

Status Validate(const PreprocessConfig& config) {
  if (auto s = Validate(config.cleaning); !s.has_value()) {
    return WithContext(s.error(), "config cleaning");
  }
  if (auto s = Validate(config.segmentation); !s.has_value()) {
    return WithContext(s.error(), "config segmentation");
  }
  if (auto s = Validate(config.graph); !s.has_value()) {
    return WithContext(s.error(), "config graph");
  }
  if (auto s = Validate(config.nodes); !s.has_value()) {
    return WithContext(s.error(), "config nodes");
  }
  if (auto s = Validate(config.render); !s.has_value()) {
    return WithContext(s.error(), "config render");
  }
  if (config.map_name.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "config map_name must not be empty");
  }
  return OkStatus();
}

namespace {

std::string CleaningJson(const MapCleaningConfig& c) {
  return Object()
      .Raw("enabled", c.enabled ? "true" : "false")
      .Num("min_passage_width_m", c.min_passage_width_m)
      .Num("reattach_distance_m", c.reattach_distance_m)
      .Num("min_region_area_m2", c.min_region_area_m2)
      .Num("max_unknown_fraction", c.max_unknown_fraction)
      .Num("sparse_closing_m", c.sparse_closing_m)
      .Num("max_clutter_area_m2", c.max_clutter_area_m2)
      .Num("max_clutter_elongation", c.max_clutter_elongation)
      .Num("max_wall_gap_m", c.max_wall_gap_m)
      .Num("min_wall_run_m", c.min_wall_run_m)
      .Num("min_direction_share", c.min_direction_share)
      .Int("max_directions", c.max_directions)
      .Num("envelope_gap_m", c.envelope_gap_m)
      .Done();
}

std::string SegmentationJson(const RoomSegmentationConfig& s) {
  return Object()
      .Str("method", MethodName(s.method))
      .Num("min_room_area_m2", s.min_room_area_m2)
      .Num("min_component_area_m2", s.min_component_area_m2)
      .Num("wall_closing_radius_m", s.wall_closing_radius_m)
      .Num("paper_blur_sigma_m", s.paper_blur_sigma_m)
      .Num("paper_wall_dilation_m", s.paper_wall_dilation_m)
      .Num("max_door_width_m", s.max_door_width_m)
      .Num("min_core_clearance_m", s.min_core_clearance_m)
      .Num("min_persistence_m", s.min_persistence_m)
      .Num("min_peak_ratio", s.min_peak_ratio)
      .Num("min_core_area_m2", s.min_core_area_m2)
      .Num("max_furniture_area_m2", s.max_furniture_area_m2)
      .Num("max_furniture_elongation", s.max_furniture_elongation)
      .Num("min_opening_ratio", s.min_opening_ratio)
      .Done();
}

std::string GraphJson(const RoomGraphConfig& g) {
  return Object()
      .Num("simplify_tolerance_m", g.simplify_tolerance_m)
      .Num("adjacency_max_gap_m", g.adjacency_max_gap_m)
      .Num("min_shared_boundary_m", g.min_shared_boundary_m)
      .Done();
}

std::string NodesJson(const NodeSamplingConfig& n) {
  return Object()
      .Num("radius_m", n.radius_m)
      .Int("attempts", n.attempts)
      .Num("wall_padding_m", n.wall_padding_m)
      .Raw("random_seed", std::to_string(n.random_seed))
      .Done();
}

std::string RenderJson(const RenderConfig& r) {
  return Object()
      .Int("overview_long_side_px", r.overview_long_side_px)
      .Int("crop_long_side_px", r.crop_long_side_px)
      .Int("max_long_side_px", r.max_long_side_px)
      .Int("min_glyph_px", r.min_glyph_px)
      .Num("crop_margin_m", r.crop_margin_m)
      .Done();
}

}  // namespace

std::string ParametersJson(const PreprocessConfig& config) {
  return Object()
      .Str("map_name", config.map_name)
      .Raw("cleaning", CleaningJson(config.cleaning))
      .Raw("segmentation", SegmentationJson(config.segmentation))
      .Raw("graph", GraphJson(config.graph))
      .Raw("nodes", NodesJson(config.nodes))
      .Raw("render", RenderJson(config.render))
      .Done();
}

Result<MapCleaning> CleanStage(const OccupancyGrid& grid, const PreprocessConfig& config,
                               Progress* progress) {
  if (progress != nullptr) progress->SetDetail("cleaning");
  auto cleaning = CleanMap(grid, config.cleaning);
  if (!cleaning.has_value()) return WithContext(cleaning.error(), "cleaning");
  Advance(progress, "rooms");
  return cleaning;
}

Result<SiteMap> Preprocess(FloorPlan plan, const PreprocessConfig& config, Progress* progress) {
  RN_RETURN_IF_ERROR(Validate(config));
  if (auto s = Validate(plan.grid); !s.has_value()) {
    return WithContext(s.error(), "preprocess: floor plan grid");
  }
  RN_RETURN_IF_ERROR(internal::CheckPlausibleFrame(plan.grid.frame, "preprocess: floor plan grid"));
  RN_ASSIGN_OR_RETURN(MapCleaning cleaning, CleanStage(plan.grid, config, progress));
  return PreprocessCleaned(std::move(plan), cleaning, config, progress);
}

Result<SiteMap> PreprocessCleaned(FloorPlan plan, const MapCleaning& cleaning,
                                  const PreprocessConfig& config, Progress* progress) {
  RN_RETURN_IF_ERROR(Validate(config));
  if (auto s = Validate(plan.grid); !s.has_value()) {
    return WithContext(s.error(), "preprocess: floor plan grid");
  }
  RN_RETURN_IF_ERROR(internal::CheckPlausibleFrame(plan.grid.frame, "preprocess: floor plan grid"));
  if (cleaning.grid.frame != plan.grid.frame ||
      cleaning.changes.data.size() != plan.grid.cells.size()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "preprocess: the map cleaning was made for another grid");
  }
  if (progress != nullptr) progress->SetDetail("rooms");
  NodeSampling sampling(plan.grid, cleaning, config.nodes, config.graph.threads);
  auto segmentation = SegmentRooms(cleaning.grid, config.segmentation);
  if (!segmentation.has_value()) return WithContext(segmentation.error(), "segmentation");
  segmentation->labels = LabelsOnInputFree(std::move(segmentation->labels), plan.grid, cleaning);
  Advance(progress, "nodes");

  auto nodes = NodesInEveryRoom(*segmentation, sampling, plan.grid.frame, config);
  if (!nodes.has_value()) return WithContext(nodes.error(), "nodes");
  Advance(progress, "room graph");

  auto graph = BuildRoomGraph(plan.grid, *segmentation, plan.labels, config.graph);
  if (!graph.has_value()) return WithContext(graph.error(), "room graph");
  Advance(progress, "renders");

  SiteMap site;
  site.name = config.map_name;
  site.provenance = Provenance{.source_path = plan.source_path,
                               .source_sha256 = "",
                               .reasonnavi_version = std::string(Version()),
                               .created_utc = NowUtcIso8601()};
  if (config.cleaning.enabled) {
    const std::string line = cleaning.summary.Describe(plan.grid.frame.resolution_m);
    plan.notes += plan.notes.empty() ? line : "; " + line;
  }
  site.plan = std::move(plan);
  site.room_labels = std::move(segmentation->labels);
  site.rooms = std::move(graph->rooms);
  site.adjacency = std::move(graph->adjacency);
  site.nodes = std::move(*nodes);
  site.parameters_json = ParametersJson(config);

  RenderProgress render_progress;
  if (progress != nullptr) {
    render_progress = [progress](std::size_t done, std::size_t total) {
      progress->SetDetail("renders " + std::to_string(done) + "/" + std::to_string(total));
    };
  }
  auto renders = RenderForMllm(site, config.render, render_progress);
  if (!renders.has_value()) return WithContext(renders.error(), "renders");
  site.renders = std::move(*renders);
  Advance(progress, nullptr);
  return site;
}

}  // namespace reasonnavi::preprocess
