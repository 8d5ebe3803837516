// `reasonnavi inspect site.db [--json] [--map NAME]`: what a site bundle holds: its maps
// (floors), each map's rooms (number, name, type, area), node count, preprocessing parameters
// and provenance. Opens the bundle read-only.
// GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3 (GCC PR 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "reasonnavi/cache/bundle.hpp"

namespace reasonnavi::cli {
namespace {

struct InspectOptions {
  std::string bundle;
  std::string map;
  bool json = false;
};

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string MapJson(const SiteMap& map, const cache::MapSummary& summary) {
  std::string rooms;
  for (const Room& r : map.rooms) {
    int nodes = 0;
    for (const NavNode& n : map.nodes) nodes += n.room == r.id ? 1 : 0;
    rooms += (rooms.empty() ? "" : ",") + std::string("{\"number\":") + std::to_string(r.number) +
             ",\"name\":" + JsonQuote(r.name) + ",\"type\":" + JsonQuote(r.type) +
             ",\"area_m2\":" + Fixed(r.area_m2, 3) + ",\"nodes\":" + std::to_string(nodes) + "}";
  }
  const GridFrame& f = map.plan.grid.frame;
  const std::string params = map.parameters_json.empty() ? "null" : map.parameters_json;
  return "{\"name\":" + JsonQuote(map.name) + ",\"id\":" + std::to_string(summary.id.value) +
         ",\"grid\":{\"rows\":" + std::to_string(f.rows) + ",\"cols\":" + std::to_string(f.cols) +
         ",\"resolution_m\":" + Fixed(f.resolution_m, 6) + ",\"origin\":[" + Fixed(f.origin.x, 6) +
         "," + Fixed(f.origin.y, 6) + "]}" + ",\"room_count\":" + std::to_string(map.rooms.size()) +
         ",\"node_count\":" + std::to_string(map.nodes.size()) +
         ",\"adjacency_count\":" + std::to_string(map.adjacency.size()) +
         ",\"render_count\":" + std::to_string(map.renders.size()) + ",\"rooms\":[" + rooms +
         "],\"parameters\":" + params +
         ",\"provenance\":{\"source_path\":" + JsonQuote(map.provenance.source_path) +
         ",\"source_sha256\":" + JsonQuote(map.provenance.source_sha256) +
         ",\"reasonnavi_version\":" + JsonQuote(map.provenance.reasonnavi_version) +
         ",\"created_utc\":" + JsonQuote(map.provenance.created_utc) + "}}";
}

void PrintText(const SiteMap& map) {
  const GridFrame& f = map.plan.grid.frame;
  std::printf("map \"%s\": grid %dx%d at %.3f m/cell, origin (%.3f, %.3f)\n", map.name.c_str(),
              f.rows, f.cols, f.resolution_m, f.origin.x, f.origin.y);
  std::printf("  %zu rooms, %zu nodes, %zu adjacencies, %zu renders\n", map.rooms.size(),
              map.nodes.size(), map.adjacency.size(), map.renders.size());
  std::printf("  %6s  %-24s %-12s %10s %6s\n", "room", "name", "type", "area m2", "nodes");
  for (const Room& r : map.rooms) {
    int nodes = 0;
    for (const NavNode& n : map.nodes) nodes += n.room == r.id ? 1 : 0;
    std::printf("  %6d  %-24s %-12s %10.2f %6d\n", r.number, r.name.empty() ? "-" : r.name.c_str(),
                r.type.empty() ? "-" : r.type.c_str(), r.area_m2, nodes);
  }
  std::printf("  parameters: %s\n", map.parameters_json.c_str());
  std::printf("  source: %s (sha256 %s)\n", map.provenance.source_path.c_str(),
              map.provenance.source_sha256.c_str());
  std::printf("  made by reasonnavi %s at %s\n", map.provenance.reasonnavi_version.c_str(),
              map.provenance.created_utc.c_str());
}

int RunInspect(const InspectOptions& o) {
  auto bundle = cache::Bundle::Open(o.bundle, cache::OpenMode::kReadOnly);
  if (!bundle) return ReportError(bundle.error());
  auto maps = bundle->ListMaps();
  if (!maps) return ReportError(maps.error());
  auto version = bundle->SchemaVersion();
  if (!version) return ReportError(version.error());
  std::string json_maps;
  bool found = o.map.empty();
  if (!o.json) {
    std::printf("%s: site bundle, schema version %d, %zu map(s)\n", o.bundle.c_str(), *version,
                maps->size());
  }
  for (const cache::MapSummary& summary : *maps) {
    if (!o.map.empty() && summary.name != o.map) continue;
    found = true;
    auto map = bundle->GetMap(summary.id);
    if (!map) return ReportError(map.error());
    if (o.json) {
      json_maps += (json_maps.empty() ? "" : ",") + MapJson(*map, summary);
    } else {
      PrintText(*map);
    }
  }
  if (!found) {
    return ReportError(
        MakeError(ErrorCode::kNotFound, "bundle ", o.bundle, " has no map \"", o.map, "\""));
  }
  if (o.json) {
    std::printf("{\"bundle\":%s,\"schema_version\":%d,\"maps\":[%s]}\n",
                JsonQuote(o.bundle).c_str(), *version, json_maps.c_str());
  }
  return kExitOk;
}

}  // namespace

Command AddInspectCommand(CLI::App& app) {
  auto o = std::make_shared<InspectOptions>();
  CLI::App* sub = app.add_subcommand(
      "inspect", "Show a site bundle's maps, rooms (name, area), nodes, parameters, provenance");
  sub->add_option("bundle", o->bundle, "Site bundle (.db)")->required();
  sub->add_option("--map", o->map, "Only this map (floor)");
  sub->add_flag("--json", o->json, "Machine-readable JSON on stdout");
  return Command{.app = sub, .run = [o] { return RunInspect(*o); }};
}

}  // namespace reasonnavi::cli
