// Whole-preprocess benchmark (issue 10 item 6, "Speed"): what `reasonnavi preprocess MAP -o
// site.db` costs on every map of the shared data, against a plain OpenCV room segmentation of
// the same map in the same process.
//
// Each map runs in a forked child, so that its peak RSS (ru_maxrss) is its own. The child makes
// the library calls of cli/src/cmd_preprocess.cpp in the same order: LoadFloorPlan (default
// options: images at 0.05 m/px, ROS YAML and DXF as they say) -> Preprocess with a Progress ->
// cache::WriteNewBundle of the site (moved in, as the CLI does) to a temporary file, removed
// afterwards. Per-stage times come from the Progress log: the child's stderr is a pipe read by a
// thread that stamps each line as it arrives (Preprocess advances the Progress after each stage
// and names the next one). Then, in the same child, the baseline: free mask ->
// cv::distanceTransform -> seeds (clearance >= 0.6 m) -> cv::connectedComponents ->
// cv::watershed, on the loaded grid. The ratio is the whole command's time (load .. bundle
// written) over the baseline's.
//
// Maps (below --data): room_segmentation/{maps,maps_furnished,extra_no_gt},
// room_segmentation_real/{slam_full/maps,slam_partial/*/maps,homes} (a PGM with a YAML beside it
// is loaded through the YAML), ros_maps/*/*.yaml, cad/*.dxf. The target: at most --max-total-s
// (2 s) wall and --max-rss-mb (300 MB) for every map whose grid is at most --max-side (2000) px
// on each side; larger maps are run and shown but not counted.
//
// Usage: reasonnavi_bench_preprocess [--data DIR] [--out preprocess.json] [--only SUBSTR]...
//            [--skip SUBSTR]... [--runs N] [MAP ...]
//   --data defaults to $REASONNAVI_DATA_DIR, else the shared data beside the checkout. Explicit
//   MAP files replace the discovery. --runs N: the fastest of N runs (each its own child) is
//   reported, with the highest peak RSS. Markdown table on stdout, progress on stderr.
//
// Wall times are measured on whatever else the machine runs: compare runs made back to back.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/core/allocator.hpp"
#include "reasonnavi/core/progress.hpp"
#include "reasonnavi/core/text.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"
#include "reasonnavi/preprocess/pipeline.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace reasonnavi;

namespace {

struct Options {
  std::string data;
  std::string out = "preprocess_whole.json";
  std::vector<std::string> only;
  std::vector<std::string> skip;
  std::vector<std::string> maps;
  int max_side_px = 2000;
  double max_total_s = 2.0;
  double max_rss_mb = 300.0;
  int timeout_s = 600;
  int runs = 1;
  bool glibc_malloc_defaults = false;
};

struct MapEntry {
  std::string group;  // Folder it comes from, e.g. "room_segmentation/maps".
  fs::path path;
};

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double RusageCpuS(const rusage& u) {
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

// Regular files in `dir` whose extension (lower case) is one of `exts`, sorted by name.
std::vector<fs::path> FilesIn(const fs::path& dir, const std::vector<std::string>& exts) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = ToLower(e.path().extension().string());
    if (std::find(exts.begin(), exts.end(), ext) != exts.end()) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<fs::path> SubdirsOf(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_directory()) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Every map of the shared data set, in a fixed order.
std::vector<MapEntry> DiscoverMaps(const fs::path& data) {
  std::vector<MapEntry> maps;
  auto add = [&](const std::string& group, const std::vector<fs::path>& files) {
    for (const fs::path& f : files) maps.push_back({.group = group, .path = f});
  };
  const std::vector<std::string> images = {".png", ".pgm", ".jpg", ".bmp"};
  for (const char* sub : {"maps", "maps_furnished", "extra_no_gt"}) {
    add(std::string("room_segmentation/") + sub, FilesIn(data / "room_segmentation" / sub, images));
  }
  const fs::path real = data / "room_segmentation_real";
  add("room_segmentation_real/slam_full", FilesIn(real / "slam_full" / "maps", images));
  for (const fs::path& building : SubdirsOf(real / "slam_partial")) {
    add("room_segmentation_real/slam_partial", FilesIn(building / "maps", images));
  }
  // Homes: a map_server YAML, else the image (a PGM that has a YAML goes through the YAML).
  std::vector<fs::path> homes = FilesIn(real / "homes", {".yaml", ".yml"});
  for (const fs::path& image : FilesIn(real / "homes", images)) {
    fs::path yaml = image;
    yaml.replace_extension(".yaml");
    if (!fs::exists(yaml)) homes.push_back(image);
  }
  std::sort(homes.begin(), homes.end());
  add("room_segmentation_real/homes", homes);
  for (const fs::path& dir : SubdirsOf(data / "ros_maps")) {
    add("ros_maps", FilesIn(dir, {".yaml", ".yml"}));
  }
  add("cad", FilesIn(data / "cad", {".dxf"}));
  return maps;
}

// ---- child -------------------------------------------------------------------------------

// Lines of the Progress log with the time each arrived.
class StderrLog {
 public:
  // Redirects fd 2 to a pipe read by a thread.
  bool Start() {
    int fds[2];
    if (pipe(fds) != 0) return false;
    if (dup2(fds[1], STDERR_FILENO) < 0) return false;
    close(fds[1]);
    fd_ = fds[0];
    reader_ = std::thread([this] { Read(); });
    return true;
  }
  // Closes the write end (fd 2) and waits for the reader; returns the lines.
  std::vector<std::pair<double, std::string>> Stop() {
    std::fflush(stderr);
    close(STDERR_FILENO);
    if (reader_.joinable()) reader_.join();
    close(fd_);
    const std::lock_guard lock(mutex_);
    return lines_;
  }

 private:
  void Read() {
    std::string partial;
    char buf[4096];
    while (true) {
      const ssize_t n = read(fd_, buf, sizeof buf);
      if (n <= 0) break;
      const double stamp = Now();
      partial.append(buf, static_cast<std::size_t>(n));
      std::size_t nl;
      while ((nl = partial.find('\n')) != std::string::npos) {
        const std::lock_guard lock(mutex_);
        lines_.emplace_back(stamp, partial.substr(0, nl));
        partial.erase(0, nl + 1);
      }
    }
  }
  int fd_ = -1;
  std::thread reader_;
  std::mutex mutex_;
  std::vector<std::pair<double, std::string>> lines_;
};

// Seconds of a plain OpenCV room segmentation of `grid`: free mask -> distance transform ->
// seeds where the clearance is at least 0.6 m -> connected components -> watershed.
double BaselineSeconds(const OccupancyGrid& grid, int* seeds_out) {
  const double t0 = Now();
  const int rows = grid.frame.rows;
  const int cols = grid.frame.cols;
  cv::Mat free_mask(rows, cols, CV_8U);
  for (int r = 0; r < rows; ++r) {
    auto* p = free_mask.ptr<std::uint8_t>(r);
    for (int c = 0; c < cols; ++c) p[c] = grid.at({r, c}) == CellState::kFree ? 255 : 0;
  }
  cv::Mat dist;
  cv::distanceTransform(free_mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  cv::Mat seeds;
  cv::threshold(dist, seeds, 0.6 / grid.frame.resolution_m, 255, cv::THRESH_BINARY);
  seeds.convertTo(seeds, CV_8U);
  cv::Mat markers;
  const int count = cv::connectedComponents(seeds, markers, 8, CV_32S);
  markers.setTo(count, free_mask == 0);  // Walls and unknown: one background marker.
  cv::Mat image;
  cv::cvtColor(free_mask, image, cv::COLOR_GRAY2BGR);
  cv::watershed(image, markers);
  *seeds_out = count - 1;
  return Now() - t0;
}

// Runs one map; writes a JSON object to `fd`. Exit code 0 on success.
int RunChild(const fs::path& path, int fd) {
  json out;
  auto finish = [&](int code) {
    const std::string text = out.dump();
    std::size_t off = 0;
    while (off < text.size()) {
      const ssize_t n = write(fd, text.data() + off, text.size() - off);
      if (n <= 0) break;
      off += static_cast<std::size_t>(n);
    }
    return code;
  };
  StderrLog log;
  if (!log.Start()) {
    out["error"] = "cannot capture stderr";
    return finish(1);
  }
  const double t0 = Now();
  auto plan = preprocess::LoadFloorPlan(path);
  const double t1 = Now();
  if (!plan) {
    log.Stop();
    out["error"] = ToString(plan.error());
    return finish(1);
  }
  const OccupancyGrid grid = plan->grid;  // For the baseline (plan moves into Preprocess).
  out["rows"] = grid.frame.rows;
  out["cols"] = grid.frame.cols;
  out["resolution_m"] = grid.frame.resolution_m;

  const preprocess::PreprocessConfig config;
  // Total 10: every Advance (up to 9 stages) moves the log to a new decile, so each stage end
  // is logged whatever the number of stages.
  auto progress = std::make_unique<Progress>("preprocess", 10, true);
  const double t2 = Now();
  auto site = preprocess::Preprocess(std::move(*plan), config, progress.get());
  const double t3 = Now();
  progress->Finish();
  if (!site) {
    log.Stop();
    out["error"] = ToString(site.error());
    return finish(1);
  }
  site->provenance.source_path = fs::absolute(path).lexically_normal().string();
  const fs::path bundle = fs::temp_directory_path() /
                          ("reasonnavi_bench_preprocess_" + std::to_string(getpid()) + ".db");
  const double t4 = Now();
  std::vector<SiteMap> maps;
  maps.push_back(std::move(*site));
  const Status written = cache::WriteNewBundle(bundle, maps);
  const double t5 = Now();
  *site = std::move(maps.front());
  std::error_code ec;
  out["bundle_bytes"] = written ? static_cast<std::int64_t>(fs::file_size(bundle, ec)) : 0;
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(bundle.string() + suffix, ec);
  if (!written) {
    log.Stop();
    out["error"] = ToString(written.error());
    return finish(1);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  out["peak_rss_mb"] = static_cast<double>(usage.ru_maxrss) / 1024.0;  // Up to the bundle.
  out["cpu_s"] = RusageCpuS(usage);

  std::size_t png_bytes = 0;
  for (const Render& r : site->renders) png_bytes += r.png.size();
  out["rooms"] = site->rooms.size();
  out["nodes"] = site->nodes.size();
  out["renders"] = site->renders.size();
  out["render_png_bytes"] = png_bytes;
  site.value() = SiteMap{};  // The baseline runs without the site's memory.

  int seeds = 0;
  out["baseline_s"] = BaselineSeconds(grid, &seeds);
  out["baseline_seeds"] = seeds;

  // Stage ends from the Progress log ("preprocess k/10 T.Ts <stage just finished>"); the
  // last stage ends when Preprocess returns.
  const auto lines = log.Stop();
  const std::regex line_re(R"(^preprocess (\d+)/10 [0-9.]+s ?(.*)$)");
  json stages = json::array();
  double stage_start = t2;
  int last_done = 0;
  for (const auto& [stamp, text] : lines) {
    std::smatch m;
    if (!std::regex_match(text, m, line_re)) continue;
    const int done = std::stoi(m[1].str());
    if (done <= last_done) continue;  // Finish() repeats the last line.
    last_done = done;
    const double end = std::min(stamp, t3);
    stages.push_back({{"stage", m[2].str()}, {"s", end - stage_start}});
    stage_start = end;
  }
  if (!stages.empty() && stage_start < t3) {
    stages.back()["s"] = stages.back()["s"].get<double>() + (t3 - stage_start);
  }
  out["stages"] = stages;
  out["load_s"] = t1 - t0;
  out["preprocess_s"] = t3 - t2;
  out["write_s"] = t5 - t4;
  out["total_s"] = (t1 - t0) + (t3 - t2) + (t5 - t4);
  return finish(0);
}

// ---- parent ------------------------------------------------------------------------------

json RunInChild(const fs::path& path, int timeout_s, bool tune_allocator) {
  int fds[2];
  if (pipe(fds) != 0) return {{"error", "pipe failed"}};
  const double start = Now();
  const pid_t pid = fork();
  if (pid < 0) return {{"error", "fork failed"}};
  if (pid == 0) {
    close(fds[0]);
    alarm(static_cast<unsigned>(timeout_s));                   // A stuck map is killed by SIGALRM.
    if (tune_allocator) reasonnavi::KeepLargeBuffersOnHeap();  // As the CLI's main does.
    const int rc = RunChild(path, fds[1]);
    close(fds[1]);
    _exit(rc);
  }
  close(fds[1]);
  std::string text;
  char buf[4096];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof buf)) > 0) text.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  json result = json::parse(text, nullptr, false);
  if (result.is_discarded() || !result.is_object()) result = json::object();
  if (WIFSIGNALED(status)) {
    result["error"] = std::string("killed by signal ") + std::to_string(WTERMSIG(status)) +
                      (WTERMSIG(status) == SIGALRM ? " (timeout)" : "");
  } else if (!result.contains("error") && (!WIFEXITED(status) || WEXITSTATUS(status) != 0)) {
    result["error"] = "exit status " + std::to_string(WEXITSTATUS(status));
  }
  result["child_peak_rss_mb"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
  result["child_cpu_s"] = RusageCpuS(usage);
  result["child_wall_s"] = Now() - start;
  return result;
}

double Get(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
}

// Seconds of the stages whose name contains `key` (0 if none).
double StageSeconds(const json& row, const std::string& key) {
  double s = 0.0;
  if (!row.contains("stages")) return s;
  for (const json& st : row["stages"]) {
    if (st["stage"].get<std::string>().find(key) != std::string::npos) s += st["s"].get<double>();
  }
  return s;
}

std::string Fmt(double v, int decimals) {
  if (std::isnan(v)) return "–";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

// CLI11 and the standard library may throw; an exception that escapes ends the benchmark run.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  Options o;
  CLI::App app{
      "Whole preprocess (load .. bundle written) on the shared maps, against a plain "
      "distance-transform + watershed baseline"};
  app.add_option("--data", o.data,
                 "Shared data directory; default $REASONNAVI_DATA_DIR or ../shared/data");
  app.add_option("--out", o.out, "JSON output file")->capture_default_str();
  app.add_option("--only", o.only, "Run only maps whose path contains this (repeatable)");
  app.add_option("--skip", o.skip, "Skip maps whose path contains this (repeatable)");
  app.add_option("--max-side", o.max_side_px, "Maps up to this grid side are in the target [px]")
      ->capture_default_str();
  app.add_option("--max-total-s", o.max_total_s, "Target wall time per map [s]")
      ->capture_default_str();
  app.add_option("--max-rss-mb", o.max_rss_mb, "Target peak RSS per map [MB]")
      ->capture_default_str();
  app.add_option("--timeout", o.timeout_s, "A map taking longer is killed [s]")
      ->capture_default_str();
  app.add_option("--runs", o.runs,
                 "Runs per map, each in its own child: the fastest is reported, with the "
                 "highest peak RSS of all")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  app.add_flag("--glibc-malloc-defaults", o.glibc_malloc_defaults,
               "Leave glibc's allocator settings as they are (the CLI raises its mmap threshold: "
               "core/allocator.hpp), to measure what that tuning buys");
  app.add_option("maps", o.maps, "Map files (replace the discovery)");
  CLI11_PARSE(app, argc, argv);

  if (o.data.empty()) {
    const char* env = std::getenv("REASONNAVI_DATA_DIR");
    o.data = env != nullptr && *env != '\0' ? env : REASONNAVI_DEFAULT_SHARED_DATA_DIR;
  }
  std::vector<MapEntry> maps;
  if (!o.maps.empty()) {
    for (const std::string& m : o.maps) maps.push_back({.group = "given", .path = m});
  } else {
    if (!fs::is_directory(o.data)) {
      std::cerr << "error: " << o.data << " is not a directory (use --data or "
                << "$REASONNAVI_DATA_DIR)\n";
      return 2;
    }
    maps = DiscoverMaps(o.data);
  }
  const std::string data_prefix = fs::path(o.data).lexically_normal().string();
  auto shown = [&](const fs::path& p) {
    std::string s = p.lexically_normal().string();
    if (s.rfind(data_prefix, 0) == 0) s = s.substr(data_prefix.size());
    while (!s.empty() && s.front() == '/') s.erase(0, 1);
    return s;
  };
  std::erase_if(maps, [&](const MapEntry& m) {
    const std::string s = shown(m.path);
    const bool wanted = o.only.empty() || std::any_of(o.only.begin(), o.only.end(), [&](auto& f) {
                          return s.find(f) != std::string::npos;
                        });
    const bool skipped = std::any_of(o.skip.begin(), o.skip.end(),
                                     [&](auto& f) { return s.find(f) != std::string::npos; });
    return !wanted || skipped;
  });
  if (maps.empty()) {
    std::cerr << "error: no maps selected\n";
    return 2;
  }

  json rows = json::array();
  for (std::size_t i = 0; i < maps.size(); ++i) {
    const std::string name = shown(maps[i].path);
    std::cerr << "[" << i + 1 << "/" << maps.size() << "] " << name << " ... " << std::flush;
    json row = RunInChild(maps[i].path, o.timeout_s, !o.glibc_malloc_defaults);
    double worst_rss = Get(row, "peak_rss_mb");
    for (int run = 1; run < o.runs && !row.contains("error"); ++run) {
      json again = RunInChild(maps[i].path, o.timeout_s, !o.glibc_malloc_defaults);
      if (again.contains("error")) {
        row = again;
        break;
      }
      worst_rss = std::max(worst_rss, Get(again, "peak_rss_mb"));
      if (Get(again, "total_s") < Get(row, "total_s")) row = again;
    }
    if (!row.contains("error")) row["peak_rss_mb"] = worst_rss;
    row["runs"] = o.runs;
    row["map"] = name;
    row["group"] = maps[i].group;
    const bool ok = !row.contains("error");
    const double rows_px = Get(row, "rows"), cols_px = Get(row, "cols");
    row["in_target"] = !std::isnan(rows_px) && rows_px <= o.max_side_px && cols_px <= o.max_side_px;
    if (ok) {
      row["ratio"] = Get(row, "total_s") / Get(row, "baseline_s");
      row["over_time"] = Get(row, "total_s") > o.max_total_s;
      row["over_memory"] = Get(row, "peak_rss_mb") > o.max_rss_mb;
      std::cerr << Fmt(Get(row, "total_s"), 2) << " s, " << Fmt(Get(row, "peak_rss_mb"), 0)
                << " MB, " << row["rooms"].get<int>() << " rooms\n";
    } else {
      std::cerr << "ERROR " << row["error"].get<std::string>() << "\n";
    }
    rows.push_back(row);
  }

  // Markdown table.
  std::printf("## reasonnavi preprocess: whole command per map\n\n");
  std::printf(
      "Wall seconds on this machine (%u hardware threads); ratio = total / baseline "
      "(distance transform + watershed of the same grid, same process); cpu = user + "
      "system seconds of the child up to the bundle written (over 2 threads). Target: "
      "total <= %.1f s and peak RSS <= %.0f MB for grids up to %dx%d px.\n\n",
      std::thread::hardware_concurrency(), o.max_total_s, o.max_rss_mb, o.max_side_px,
      o.max_side_px);
  std::printf(
      "| map | grid | rooms | renders | total s | ratio | baseline s | cpu s | load | "
      "clean | rooms | nodes | graph | renders | write | peak MB | |\n");
  std::printf(
      "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
  std::vector<std::string> over;
  std::vector<std::string> errors;
  int in_target = 0, met = 0;
  double worst_total = 0.0, worst_rss = 0.0;
  for (const json& row : rows) {
    const std::string name = row["map"].get<std::string>();
    const std::string grid = row.contains("rows") ? std::to_string(row["cols"].get<int>()) + "x" +
                                                        std::to_string(row["rows"].get<int>())
                                                  : "–";
    if (row.contains("error")) {
      std::printf("| %s | %s | | | | | | | | | | | | | | | **error**: %s |\n", name.c_str(),
                  grid.c_str(), row["error"].get<std::string>().c_str());
      errors.push_back(name + ": " + row["error"].get<std::string>());
      continue;
    }
    const bool target = row["in_target"].get<bool>();
    const bool slow = row["over_time"].get<bool>();
    const bool fat = row["over_memory"].get<bool>();
    std::string flag = !target       ? "outside target (> " + std::to_string(o.max_side_px) + " px)"
                       : slow && fat ? "**OVER 2 s, OVER 300 MB**"
                       : slow        ? "**OVER time**"
                       : fat         ? "**OVER memory**"
                                     : "ok";
    if (target) {
      ++in_target;
      worst_total = std::max(worst_total, Get(row, "total_s"));
      worst_rss = std::max(worst_rss, Get(row, "peak_rss_mb"));
      if (!slow && !fat) {
        ++met;
      } else {
        over.push_back(name + ": " + Fmt(Get(row, "total_s"), 2) + " s, " +
                       Fmt(Get(row, "peak_rss_mb"), 0) + " MB");
      }
    }
    std::printf(
        "| %s | %s | %d | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s "
        "|\n",
        name.c_str(), grid.c_str(), row["rooms"].get<int>(), row["renders"].get<int>(),
        Fmt(Get(row, "total_s"), 2).c_str(), Fmt(Get(row, "ratio"), 1).c_str(),
        Fmt(Get(row, "baseline_s"), 3).c_str(), Fmt(Get(row, "cpu_s"), 2).c_str(),
        Fmt(Get(row, "load_s"), 2).c_str(), Fmt(StageSeconds(row, "clean"), 2).c_str(),
        Fmt(StageSeconds(row, "rooms"), 2).c_str(), Fmt(StageSeconds(row, "nodes"), 2).c_str(),
        Fmt(StageSeconds(row, "graph"), 2).c_str(), Fmt(StageSeconds(row, "render"), 2).c_str(),
        Fmt(Get(row, "write_s"), 2).c_str(), Fmt(Get(row, "peak_rss_mb"), 0).c_str(), flag.c_str());
  }
  std::printf("\n%d of %d maps in the target meet it (worst: %.2f s, %.0f MB).\n", met, in_target,
              worst_total, worst_rss);
  if (!over.empty()) {
    std::printf("\n**Over the target (%.1f s or %.0f MB):**\n\n", o.max_total_s, o.max_rss_mb);
    for (const std::string& s : over) std::printf("- %s\n", s.c_str());
  }
  if (!errors.empty()) {
    std::printf("\n**Failed (not counted):**\n\n");
    for (const std::string& s : errors) std::printf("- %s\n", s.c_str());
  }

  json doc = {{"note",
               "wall seconds; peak RSS of a forked child per map, up to the bundle "
               "write (peak_rss_mb) and over the whole child (child_peak_rss_mb)"},
              {"target",
               {{"max_side_px", o.max_side_px},
                {"max_total_s", o.max_total_s},
                {"max_rss_mb", o.max_rss_mb}}},
              {"hardware_threads", std::thread::hardware_concurrency()},
              {"maps", rows},
              {"summary",
               {{"in_target", in_target},
                {"meeting_target", met},
                {"failed", errors.size()},
                {"worst_total_s", worst_total},
                {"worst_peak_rss_mb", worst_rss}}}};
  std::ofstream(o.out) << doc.dump(1) << "\n";
  std::fprintf(stderr, "wrote %s\n", o.out.c_str());
  return 0;
}
