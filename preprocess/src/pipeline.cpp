// One-time preprocessing of a floor: segmentation -> room graph -> nodes -> renders.
// See pipeline.hpp.
// GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3 (GCC PR 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "reasonnavi/preprocess/pipeline.hpp"

#include <chrono>
#include <ctime>
#include <string>
#include <utility>

#include "json_text.hpp"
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
  Object& Num(const char* key, double v) { return Raw(key, json::Number(v)); }
  Object& Int(const char* key, long long v) { return Raw(key, std::to_string(v)); }
  Object& Str(const char* key, const std::string& v) { return Raw(key, json::Quote(v)); }
  Object& Raw(const char* key, const std::string& v) {
    text_ += (text_.empty() ? "" : ",") + json::Quote(key) + ":" + v;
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

}  // namespace

Status Validate(const PreprocessConfig& config) {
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

std::string ParametersJson(const PreprocessConfig& config) {
  const RoomSegmentationConfig& s = config.segmentation;
  const RoomGraphConfig& g = config.graph;
  const NodeSamplingConfig& n = config.nodes;
  const RenderConfig& r = config.render;
  return Object()
      .Str("map_name", config.map_name)
      .Raw("segmentation", Object()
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
                               .Done())
      .Raw("graph", Object()
                        .Num("simplify_tolerance_m", g.simplify_tolerance_m)
                        .Num("adjacency_max_gap_m", g.adjacency_max_gap_m)
                        .Num("min_shared_boundary_m", g.min_shared_boundary_m)
                        .Done())
      .Raw("nodes", Object()
                        .Num("radius_m", n.radius_m)
                        .Int("attempts", n.attempts)
                        .Num("wall_padding_m", n.wall_padding_m)
                        .Raw("random_seed", std::to_string(n.random_seed))
                        .Done())
      .Raw("render", Object()
                         .Int("overview_long_side_px", r.overview_long_side_px)
                         .Int("crop_long_side_px", r.crop_long_side_px)
                         .Int("max_long_side_px", r.max_long_side_px)
                         .Int("min_glyph_px", r.min_glyph_px)
                         .Num("crop_margin_m", r.crop_margin_m)
                         .Done())
      .Done();
}

Result<SiteMap> Preprocess(FloorPlan plan, const PreprocessConfig& config, Progress* progress) {
  RN_RETURN_IF_ERROR(Validate(config));
  if (auto s = Validate(plan.grid); !s.has_value()) {
    return WithContext(s.error(), "preprocess: floor plan grid");
  }
  if (progress != nullptr) progress->SetDetail("rooms");
  auto segmentation = SegmentRooms(plan.grid, config.segmentation);
  if (!segmentation.has_value()) return WithContext(segmentation.error(), "segmentation");
  Advance(progress, "room graph");

  auto graph = BuildRoomGraph(plan.grid, *segmentation, plan.labels, config.graph);
  if (!graph.has_value()) return WithContext(graph.error(), "room graph");
  Advance(progress, "nodes");

  auto nodes = SampleNodes(plan.grid, segmentation->labels, config.nodes);
  if (!nodes.has_value()) return WithContext(nodes.error(), "nodes");
  Advance(progress, "renders");

  SiteMap site;
  site.name = config.map_name;
  site.provenance = Provenance{.source_path = plan.source_path,
                               .source_sha256 = "",
                               .reasonnavi_version = std::string(Version()),
                               .created_utc = NowUtcIso8601()};
  site.plan = std::move(plan);
  site.room_labels = std::move(segmentation->labels);
  site.rooms = std::move(graph->rooms);
  site.adjacency = std::move(graph->adjacency);
  site.nodes = std::move(*nodes);
  site.parameters_json = ParametersJson(config);

  auto renders = RenderForMllm(site, config.render);
  if (!renders.has_value()) return WithContext(renders.error(), "renders");
  site.renders = std::move(*renders);
  Advance(progress, nullptr);
  return site;
}

}  // namespace reasonnavi::preprocess
