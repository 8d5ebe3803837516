// Whole-preprocess benchmark (issue 2): load + segmentation + room graph + nodes + renders on
// the largest maps of ../shared/data (ROS pal_office_7th_floor, IPA office_g, the largest DXF),
// with time per stage and peak memory. Each map runs in a forked child so that its peak RSS
// (wait4 ru_maxrss) is its own; the parent writes JSON.
//
// Usage: reasonnavi_bench_preprocess [--out preprocess.json] [--data DIR] [map ...]
//   maps default to the three above; images get 0.05 m/px (the IPA resolution).
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "reasonnavi/preprocess/map_loading.hpp"
#include "reasonnavi/preprocess/pipeline.hpp"

using namespace reasonnavi;

namespace {

double Wall() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Runs in the child: prints one JSON object (without peak memory) to `fd`.
int RunOne(const std::string& path, int fd) {
  std::string json;
  const double t0 = Wall();
  auto plan = preprocess::LoadFloorPlan(path);
  const double t1 = Wall();
  if (!plan) {
    json = "{\"error\":\"" + ToString(plan.error()) + "\"}";
    (void)!write(fd, json.data(), json.size());
    return 1;
  }
  const preprocess::PreprocessConfig config;
  const OccupancyGrid grid = plan->grid;
  auto seg = preprocess::SegmentRooms(grid, config.segmentation);
  const double t2 = Wall();
  if (!seg) {
    json = "{\"error\":\"" + ToString(seg.error()) + "\"}";
    (void)!write(fd, json.data(), json.size());
    return 1;
  }
  auto graph = preprocess::BuildRoomGraph(grid, *seg, plan->labels, config.graph);
  const double t3 = Wall();
  auto nodes = preprocess::SampleNodes(grid, seg->labels, config.nodes);
  const double t4 = Wall();
  if (!graph || !nodes) {
    json = "{\"error\":\"graph or nodes failed\"}";
    (void)!write(fd, json.data(), json.size());
    return 1;
  }
  SiteMap site;
  site.plan = std::move(*plan);
  site.room_labels = seg->labels;
  site.rooms = graph->rooms;
  site.adjacency = graph->adjacency;
  site.nodes = *nodes;
  auto renders = preprocess::RenderForMllm(site, config.render);
  const double t5 = Wall();
  if (!renders) {
    json = "{\"error\":\"" + ToString(renders.error()) + "\"}";
    (void)!write(fd, json.data(), json.size());
    return 1;
  }
  std::size_t png_bytes = 0;
  for (const Render& r : *renders) png_bytes += r.png.size();
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "\"rows\":%d,\"cols\":%d,\"resolution_m\":%.4f,\"rooms\":%zu,\"nodes\":%zu,"
                "\"renders\":%zu,\"render_png_bytes\":%zu,\"load_s\":%.3f,\"segmentation_s\":%.3f,"
                "\"room_graph_s\":%.3f,\"nodes_s\":%.3f,\"renders_s\":%.3f,"
                "\"preprocess_s\":%.3f,\"total_s\":%.3f",
                grid.frame.rows, grid.frame.cols, grid.frame.resolution_m, site.rooms.size(),
                site.nodes.size(), renders->size(), png_bytes, t1 - t0, t2 - t1, t3 - t2,
                t4 - t3, t5 - t4, t5 - t1, t5 - t0);
  json = buf;
  (void)!write(fd, json.data(), json.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "preprocess_whole.json";
  std::string data = "../shared/data";
  std::vector<std::string> maps;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--data" && i + 1 < argc) {
      data = argv[++i];
    } else {
      maps.push_back(a);
    }
  }
  if (maps.empty()) {
    maps = {data + "/ros_maps/pal_office_7th_floor/map.yaml",
            data + "/room_segmentation/maps/office_g.png",
            data + "/cad/office_ground_floor_m.dxf"};
  }
  std::string json = "{\"note\":\"wall-clock seconds on a shared machine; peak RSS of a forked "
                     "child per map\",\"maps\":[";
  bool first = true;
  for (const std::string& path : maps) {
    int pipefd[2];
    if (pipe(pipefd) != 0) return 1;
    const pid_t pid = fork();
    if (pid == 0) {
      close(pipefd[0]);
      const int rc = RunOne(path, pipefd[1]);
      close(pipefd[1]);
      _exit(rc);
    }
    close(pipefd[1]);
    std::string child;
    char buf[4096];
    ssize_t n;
    while ((n = read(pipefd[0], buf, sizeof buf)) > 0) child.append(buf, static_cast<std::size_t>(n));
    close(pipefd[0]);
    int status = 0;
    rusage usage{};
    wait4(pid, &status, 0, &usage);
    const double peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
    const double cpu_s = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                         static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
    if (!child.empty() && child.front() == '{') child = child.substr(1, child.size() - 2);
    char extra[256];
    std::snprintf(extra, sizeof extra, ",\"peak_rss_mb\":%.1f,\"cpu_s\":%.3f,\"exit\":%d",
                  peak_mb, cpu_s, WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    const std::string entry = "{\"map\":\"" + path + "\"," + child + extra + "}";
    std::printf("%s\n", entry.c_str());
    std::fflush(stdout);
    json += (first ? "" : ",") + entry;
    first = false;
  }
  json += "]}\n";
  std::ofstream(out) << json;
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
