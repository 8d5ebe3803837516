// `reasonnavi export site.db [--map NAME] --rooms-png rooms.png --geojson site.geojson
// --nodes-csv nodes.csv --renders out/ --nav2 nav2/`: writes one map of a bundle for other tools
// (formats in reasonnavi/preprocess/export.hpp and, for --nav2, nav2_export.hpp). At least one
// output is required; a bundle with several maps needs --map.
// GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3 (GCC PR 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "cli_common.hpp"
#include "commands.hpp"
#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/deploy/nav2_export.hpp"
#include "reasonnavi/preprocess/export.hpp"

namespace reasonnavi::cli {
namespace {

struct ExportOptions {
  std::string bundle;
  std::string map;
  std::string rooms_png;
  std::string geojson;
  std::string nodes_csv;
  std::string renders;
  std::string nav2;
};

Status WriteNav2(cache::Bundle& bundle, MapId map, const std::string& dir) {
  RN_ASSIGN_OR_RETURN(const deploy::Nav2ExportSummary done, deploy::ExportNav2(bundle, map, dir));
  for (const auto& file : done.files) std::printf("wrote %s\n", file.string().c_str());
  std::printf("nav2: route graph %d nodes, %d directed edges; %d of %d goals as poses\n",
              done.route_nodes, done.route_edges, done.goal_poses, done.goals);
  for (const std::string& note : done.notes) {
    std::fprintf(stderr, "reasonnavi export: %s\n", note.c_str());
  }
  return OkStatus();
}

int RunExport(const ExportOptions& o) {
  if (o.rooms_png.empty() && o.geojson.empty() && o.nodes_csv.empty() && o.renders.empty() &&
      o.nav2.empty()) {
    return ReportError(MakeError(ErrorCode::kInvalidArgument,
                                 "export: nothing to write; give at least one of --rooms-png, "
                                 "--geojson, --nodes-csv, --renders, --nav2"));
  }
  auto bundle = cache::Bundle::Open(o.bundle, cache::OpenMode::kReadOnly);
  if (!bundle) return ReportError(bundle.error());
  MapId id;
  if (!o.map.empty()) {
    auto found = bundle->FindMap(o.map);
    if (!found) return ReportError(found.error());
    id = *found;
  } else {
    auto maps = bundle->ListMaps();
    if (!maps) return ReportError(maps.error());
    if (maps->empty()) {
      return ReportError(MakeError(ErrorCode::kNotFound, "bundle ", o.bundle, " holds no map"));
    }
    if (maps->size() > 1) {
      std::string names;
      for (const auto& m : *maps) names += (names.empty() ? "" : ", ") + m.name;
      return ReportError(MakeError(ErrorCode::kInvalidArgument, "bundle ", o.bundle, " holds ",
                                   maps->size(), " maps (", names, "): choose one with --map"));
    }
    id = maps->front().id;
  }
  auto site = bundle->GetMap(id);
  if (!site) return ReportError(site.error());
  if (!o.rooms_png.empty()) {
    if (auto s = preprocess::WriteRoomsPng(*site, o.rooms_png); !s) return ReportError(s.error());
    std::printf("wrote %s\n", o.rooms_png.c_str());
  }
  if (!o.geojson.empty()) {
    if (auto s = preprocess::WriteGeoJson(*site, o.geojson); !s) return ReportError(s.error());
    std::printf("wrote %s\n", o.geojson.c_str());
  }
  if (!o.nodes_csv.empty()) {
    if (auto s = preprocess::WriteNodesCsv(*site, o.nodes_csv); !s) return ReportError(s.error());
    std::printf("wrote %s\n", o.nodes_csv.c_str());
  }
  if (!o.renders.empty()) {
    if (auto s = preprocess::WriteRenders(*site, o.renders); !s) return ReportError(s.error());
    std::printf("wrote %zu renders to %s\n", site->renders.size(), o.renders.c_str());
  }
  if (!o.nav2.empty()) {
    if (auto s = WriteNav2(*bundle, id, o.nav2); !s) return ReportError(s.error());
  }
  return kExitOk;
}

}  // namespace

Command AddExportCommand(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* sub = app.add_subcommand(
      "export", "Write a map's rooms PNG (16-bit), GeoJSON, nodes CSV, render PNGs and Nav2 files");
  sub->add_option("bundle", o->bundle, "Site bundle (.db)")->required();
  sub->add_option("--map", o->map, "Map (floor) name; needed when the bundle has several");
  sub->add_option("--rooms-png", o->rooms_png,
                  "16-bit PNG, grid-sized, pixel = room number (0 = no room)");
  sub->add_option("--geojson", o->geojson, "GeoJSON of room polygons and nodes [m]");
  sub->add_option("--nodes-csv", o->nodes_csv, "CSV of nodes: id,number,room,x_m,y_m");
  sub->add_option("--renders", o->renders, "Directory for overview.png, room_NN(_nodes).png");
  sub->add_option("--nav2", o->nav2,
                  "Directory for map.yaml + map.pgm (map_server), route_graph.geojson "
                  "(nav2_route) and goal_poses.yaml (cached decisions as PoseStamped)");
  return Command{.app = sub, .run = [o] { return RunExport(*o); }};
}

}  // namespace reasonnavi::cli
