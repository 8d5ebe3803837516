// reasonnavi_bench_ipa: room segmentation on the IPA benchmark (Bormann et al., ICRA 2016).
//
// Loads the 20 IPA maps (with and without furniture) from <data>/room_segmentation, binarises
// them as the IPA evaluation node does (v >= 250 free, else not free; the flat grey that fills
// the outside becomes unknown, every other value occupied), derives the ground truth by the
// IPA rule (gt > 250, 8-connected flood fill, drop regions <= 100 px), runs SegmentRooms with
// both methods, and scores max-overlap precision / recall (docs/reference/room_segmentation.md
// §2) both averaged per room / per segment and pooled over pixels. Furnished maps are scored
// against the unfurnished GT. Runtime is the median of --runs runs of SegmentRooms alone,
// reported in ms and as a ratio against a baseline timed in the same process (a plain
// cv::distanceTransform + fixed-threshold seeds + cv::watershed of the same map). Both wall
// time and this thread's CPU time are reported; on a loaded machine the CPU time is the
// better estimate of the unloaded wall time.
//
// Example:
//   reasonnavi_bench_ipa --out bench-out/ipa          # Markdown table on stdout, JSON + CSV
//   reasonnavi_bench_ipa --maps lab_ipa,NLB --runs 1 --set max_door_width_m=1.4

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "reasonnavi/preprocess/room_segmentation.hpp"

namespace fs = std::filesystem;
using reasonnavi::CellState;
using reasonnavi::GridFrame;
using reasonnavi::OccupancyGrid;
using reasonnavi::preprocess::RoomSegmentationConfig;
using reasonnavi::preprocess::SegmentationMethod;
using reasonnavi::preprocess::SegmentRooms;

namespace {

const std::vector<std::string> kMaps = {
    "lab_ipa",   "lab_c_scan",       "Freiburg52_scan", "Freiburg79_scan", "lab_b_scan",
    "lab_intel", "Freiburg101_scan", "lab_d_scan",      "lab_f_scan",      "lab_a_scan",
    "NLB",       "office_a",         "office_b",        "office_c",        "office_d",
    "office_e",  "office_f",         "office_g",        "office_h",        "office_i"};

constexpr double kResolution = 0.05;

struct Scores {
  double recall_rooms = 0.0;      // Mean over GT rooms of max overlap / |G| (IPA recall_micro).
  double recall_pooled = 0.0;     // Sum max overlap / sum |G| (IPA recall_macro).
  double precision_segs = 0.0;    // Mean over segments of max overlap / |S| (IPA precision_micro).
  double precision_pooled = 0.0;  // Sum max overlap / sum |S| (IPA precision_macro).
  int gt_rooms = 0;
  int segments = 0;
};

// Regions of 8-connected pixels > 250, keeping those with more than 100 px (IPA rule).
cv::Mat GroundTruthLabels(const cv::Mat& gt, int& count) {
  cv::Mat bin = gt > 250;
  cv::Mat cc;
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(bin, cc, stats, centroids, 8, CV_32S);
  std::vector<int> remap(static_cast<std::size_t>(n), 0);
  count = 0;
  for (int k = 1; k < n; ++k) {
    if (stats.at<int>(k, cv::CC_STAT_AREA) > 100) remap[static_cast<std::size_t>(k)] = ++count;
  }
  for (int r = 0; r < cc.rows; ++r) {
    int* p = cc.ptr<int>(r);
    for (int c = 0; c < cc.cols; ++c) p[c] = remap[static_cast<std::size_t>(p[c])];
  }
  return cc;
}

Scores Score(const cv::Mat& gt_labels, int gt_count, const std::vector<std::int32_t>& seg) {
  std::int32_t seg_max = 0;
  for (auto v : seg) seg_max = std::max(seg_max, v);
  std::vector<std::int64_t> seg_size(static_cast<std::size_t>(seg_max) + 1, 0);
  std::vector<std::int64_t> gt_size(static_cast<std::size_t>(gt_count) + 1, 0);
  std::map<std::pair<int, int>, std::int64_t> overlap;
  for (int r = 0; r < gt_labels.rows; ++r) {
    const int* g = gt_labels.ptr<int>(r);
    for (int c = 0; c < gt_labels.cols; ++c) {
      const int s = seg[static_cast<std::size_t>(r) * static_cast<std::size_t>(gt_labels.cols) +
                        static_cast<std::size_t>(c)];
      if (g[c] > 0) ++gt_size[static_cast<std::size_t>(g[c])];
      if (s > 0) ++seg_size[static_cast<std::size_t>(s)];
      if (s > 0 && g[c] > 0) ++overlap[{s, g[c]}];
    }
  }
  std::vector<std::int64_t> best_for_seg(seg_size.size(), 0);
  std::vector<std::int64_t> best_for_gt(gt_size.size(), 0);
  for (const auto& [key, o] : overlap) {
    if (seg_size[static_cast<std::size_t>(key.first)] <= 100) continue;
    auto& bs = best_for_seg[static_cast<std::size_t>(key.first)];
    bs = std::max(bs, o);
    auto& bg = best_for_gt[static_cast<std::size_t>(key.second)];
    bg = std::max(bg, o);
  }
  Scores s;
  std::int64_t sum_seg = 0;
  std::int64_t sum_seg_best = 0;
  for (std::size_t i = 1; i < seg_size.size(); ++i) {
    if (seg_size[i] <= 100) continue;
    ++s.segments;
    s.precision_segs += static_cast<double>(best_for_seg[i]) / static_cast<double>(seg_size[i]);
    sum_seg += seg_size[i];
    sum_seg_best += best_for_seg[i];
  }
  std::int64_t sum_gt = 0;
  std::int64_t sum_gt_best = 0;
  for (std::size_t j = 1; j < gt_size.size(); ++j) {
    ++s.gt_rooms;
    s.recall_rooms += static_cast<double>(best_for_gt[j]) / static_cast<double>(gt_size[j]);
    sum_gt += gt_size[j];
    sum_gt_best += best_for_gt[j];
  }
  if (s.segments > 0) s.precision_segs /= s.segments;
  if (s.gt_rooms > 0) s.recall_rooms /= s.gt_rooms;
  s.precision_pooled =
      sum_seg > 0 ? static_cast<double>(sum_seg_best) / static_cast<double>(sum_seg) : 0.0;
  s.recall_pooled =
      sum_gt > 0 ? static_cast<double>(sum_gt_best) / static_cast<double>(sum_gt) : 0.0;
  return s;
}

// IPA binarisation: v >= 250 free; the flat grey of the image border (outside) unknown;
// everything else occupied.
OccupancyGrid ToGrid(const cv::Mat& image) {
  std::map<int, int> border_counts;
  for (int c = 0; c < image.cols; ++c) {
    ++border_counts[image.at<std::uint8_t>(0, c)];
    ++border_counts[image.at<std::uint8_t>(image.rows - 1, c)];
  }
  for (int r = 0; r < image.rows; ++r) {
    ++border_counts[image.at<std::uint8_t>(r, 0)];
    ++border_counts[image.at<std::uint8_t>(r, image.cols - 1)];
  }
  int unknown_grey = -1;
  int best = 0;
  for (const auto& [v, n] : border_counts) {
    if (v < 250 && v > 120 && n > best) {
      best = n;
      unknown_grey = v;
    }
  }
  OccupancyGrid grid;
  grid.frame = GridFrame{.rows = image.rows, .cols = image.cols, .resolution_m = kResolution};
  grid.cells.resize(grid.frame.size());
  for (int r = 0; r < image.rows; ++r) {
    const auto* p = image.ptr<std::uint8_t>(r);
    for (int c = 0; c < image.cols; ++c) {
      CellState s = CellState::kOccupied;
      if (p[c] >= 250) {
        s = CellState::kFree;
      } else if (p[c] == unknown_grey) {
        s = CellState::kUnknown;
      }
      grid.cells[static_cast<std::size_t>(r) * static_cast<std::size_t>(image.cols) +
                 static_cast<std::size_t>(c)] = s;
    }
  }
  return grid;
}

// Baseline for runtime ratios: EDT, seeds above half the maximum clearance, watershed.
void Baseline(const cv::Mat& image) {
  cv::Mat free = image >= 250;
  cv::Mat dist;
  cv::distanceTransform(free, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  double max_d = 0.0;
  cv::minMaxLoc(dist, nullptr, &max_d);
  cv::Mat seeds = dist > 0.5 * max_d;
  cv::Mat markers;
  cv::connectedComponents(seeds, markers, 8, CV_32S);
  markers += 1;                     // Seeds 2..n+1, everything else 1 (background) ...
  markers.setTo(0, free & ~seeds);  // ... except free space outside the seeds: flooded.
  cv::Mat bgr;
  cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  cv::watershed(bgr, markers);
}

struct Timing {
  double wall_ms = 0.0;  // Median wall-clock time.
  double cpu_ms = 0.0;   // Median CPU time of this thread (less sensitive to a loaded machine).
};

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

template <typename F>
Timing Median(int runs, F&& f) {
  std::vector<double> wall;
  std::vector<double> cpu;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = ThreadCpuMs();
    f();
    const double c1 = ThreadCpuMs();
    const auto t1 = std::chrono::steady_clock::now();
    wall.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    cpu.push_back(c1 - c0);
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {.wall_ms = wall[wall.size() / 2], .cpu_ms = cpu[cpu.size() / 2]};
}

struct Row {
  std::string map;
  std::string method;
  bool furnished = false;
  Scores scores;
  double ms = 0.0;
  double cpu_ms = 0.0;
  double baseline_ms = 0.0;
  double baseline_cpu_ms = 0.0;
};

void WriteDebugPng(const fs::path& path, const cv::Mat& image,
                   const std::vector<std::int32_t>& labels) {
  cv::Mat out(image.rows, image.cols, CV_8UC3);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const int l = labels[static_cast<std::size_t>(r) * static_cast<std::size_t>(image.cols) +
                           static_cast<std::size_t>(c)];
      cv::Vec3b px;
      if (l == 0) {
        const auto v = image.at<std::uint8_t>(r, c);
        px = cv::Vec3b(v / 2, v / 2, v / 2);
      } else {
        const auto h = static_cast<unsigned>(l) * 2654435761U;
        px = cv::Vec3b(static_cast<std::uint8_t>(80 + (h & 0x7F)),
                       static_cast<std::uint8_t>(80 + ((h >> 8) & 0x7F)),
                       static_cast<std::uint8_t>(80 + ((h >> 16) & 0x7F)));
      }
      out.at<cv::Vec3b>(r, c) = px;
    }
  }
  cv::imwrite(path.string(), out);
}

bool SetField(RoomSegmentationConfig& config, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) return false;
  const std::string key = assignment.substr(0, eq);
  const double v = std::stod(assignment.substr(eq + 1));
  std::map<std::string, double*> fields = {
      {"min_room_area_m2", &config.min_room_area_m2},
      {"min_component_area_m2", &config.min_component_area_m2},
      {"wall_closing_radius_m", &config.wall_closing_radius_m},
      {"paper_blur_sigma_m", &config.paper_blur_sigma_m},
      {"paper_wall_dilation_m", &config.paper_wall_dilation_m},
      {"max_door_width_m", &config.max_door_width_m},
      {"min_core_clearance_m", &config.min_core_clearance_m},
      {"min_persistence_m", &config.min_persistence_m},
      {"min_peak_ratio", &config.min_peak_ratio},
      {"min_core_area_m2", &config.min_core_area_m2},
      {"max_furniture_area_m2", &config.max_furniture_area_m2},
      {"max_furniture_elongation", &config.max_furniture_elongation},
  };
  auto it = fields.find(key);
  if (it == fields.end()) return false;
  *it->second = v;
  return true;
}

std::string Pct(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", 100.0 * v);
  return buf;
}

}  // namespace

// CLI11 and the standard library may throw; an exception that escapes ends the run.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app{"Room segmentation on the IPA benchmark (Bormann et al., ICRA 2016)"};
  std::string data_dir;
  std::string out_dir;
  std::string maps_flag;
  std::string methods_flag = "paper,adaptive";
  std::string debug_dir;
  std::vector<std::string> sets;
  int runs = 3;
  bool per_map = true;
  app.add_option("--data", data_dir,
                 "Shared data directory (holds room_segmentation/); default "
                 "$REASONNAVI_DATA_DIR or ../shared/data");
  app.add_option("--out", out_dir, "Directory for ipa_segmentation.json and .csv");
  app.add_option("--maps", maps_flag, "Comma-separated subset of the 20 maps");
  app.add_option("--methods", methods_flag, "paper,adaptive (comma-separated)");
  app.add_option("--runs", runs, "Timed runs per map (median reported)")->check(CLI::Range(1, 50));
  app.add_option("--set", sets, "Override an adaptive config field: name=value (repeatable)");
  app.add_option("--debug-png", debug_dir, "Write coloured label images here");
  app.add_flag("!--no-per-map", per_map, "Print only the means");
  CLI11_PARSE(app, argc, argv);

  if (data_dir.empty()) {
    if (const char* env = std::getenv("REASONNAVI_DATA_DIR"); env != nullptr && *env != '\0') {
      data_dir = env;
    } else if (fs::is_directory("../shared/data")) {
      data_dir = "../shared/data";
    } else {
      data_dir = REASONNAVI_DEFAULT_SHARED_DATA_DIR;
    }
  }
  const fs::path root = fs::path(data_dir) / "room_segmentation";
  if (!fs::is_directory(root)) {
    std::cerr << "error: " << root << " does not exist (use --data or $REASONNAVI_DATA_DIR)\n";
    return 2;
  }
  std::vector<std::string> maps;
  if (maps_flag.empty()) {
    maps = kMaps;
  } else {
    std::stringstream ss(maps_flag);
    for (std::string m; std::getline(ss, m, ',');) {
      if (std::find(kMaps.begin(), kMaps.end(), m) == kMaps.end()) {
        std::cerr << "error: --maps: unknown map '" << m << "'\n";
        return 2;
      }
      maps.push_back(m);
    }
  }
  std::vector<std::pair<std::string, SegmentationMethod>> methods;
  {
    std::stringstream ss(methods_flag);
    for (std::string m; std::getline(ss, m, ',');) {
      if (m == "paper") {
        methods.emplace_back(m, SegmentationMethod::kPaper);
      } else if (m == "adaptive") {
        methods.emplace_back(m, SegmentationMethod::kAdaptive);
      } else {
        std::cerr << "error: --methods: unknown method '" << m << "' (paper, adaptive)\n";
        return 2;
      }
    }
  }
  RoomSegmentationConfig base;
  for (const auto& s : sets) {
    if (!SetField(base, s)) {
      std::cerr << "error: --set: cannot apply '" << s << "'\n";
      return 2;
    }
  }
  if (!debug_dir.empty()) fs::create_directories(debug_dir);

  std::vector<Row> rows;
  for (const auto& name : maps) {
    const cv::Mat gt =
        cv::imread((root / "gt" / (name + "_gt.png")).string(), cv::IMREAD_GRAYSCALE);
    if (gt.empty()) {
      std::cerr << "error: cannot read GT of " << name << "\n";
      return 2;
    }
    int gt_count = 0;
    const cv::Mat gt_labels = GroundTruthLabels(gt, gt_count);
    for (bool furnished : {false, true}) {
      const fs::path map_path = furnished ? root / "maps_furnished" / (name + "_furnitures.png")
                                          : root / "maps" / (name + ".png");
      const cv::Mat image = cv::imread(map_path.string(), cv::IMREAD_GRAYSCALE);
      if (image.empty() || image.size() != gt.size()) {
        std::cerr << "error: cannot read " << map_path << " or its size differs from the GT\n";
        return 2;
      }
      const OccupancyGrid grid = ToGrid(image);
      const Timing baseline = Median(runs, [&] { Baseline(image); });
      for (const auto& [method_name, method] : methods) {
        RoomSegmentationConfig config = base;
        config.method = method;
        auto result = SegmentRooms(grid, config);
        if (!result) {
          std::cerr << "error: " << name << ": " << reasonnavi::ToString(result.error()) << "\n";
          return 1;
        }
        const Timing t = Median(runs, [&] { (void)SegmentRooms(grid, config); });
        Row row{.map = name,
                .method = method_name,
                .furnished = furnished,
                .scores = Score(gt_labels, gt_count, result->labels.data),
                .ms = t.wall_ms,
                .cpu_ms = t.cpu_ms,
                .baseline_ms = baseline.wall_ms,
                .baseline_cpu_ms = baseline.cpu_ms};
        rows.push_back(row);
        if (!debug_dir.empty()) {
          std::string file = name;
          file += furnished ? "_furn_" : "_";
          file += method_name;
          file += ".png";
          WriteDebugPng(fs::path(debug_dir) / file, image, result->labels.data);
        }
      }
    }
  }

  // Markdown output.
  auto print_table = [&](bool furnished) {
    std::cout << "\n### " << (furnished ? "With furniture" : "Without furniture")
              << " (scored against the unfurnished GT)\n\n";
    if (per_map) {
      std::cout << "| map | method | GT rooms | segments | recall rooms % | recall pooled % | "
                   "precision segs % | precision pooled % | wall ms | cpu ms | cpu / baseline |\n"
                   "|---|---|---|---|---|---|---|---|---|---|---|\n";
      for (const auto& r : rows) {
        if (r.furnished != furnished) continue;
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.1f | %.1f | %.2f", r.ms, r.cpu_ms,
                      r.cpu_ms / r.baseline_cpu_ms);
        std::cout << "| " << r.map << " | " << r.method << " | " << r.scores.gt_rooms << " | "
                  << r.scores.segments << " | " << Pct(r.scores.recall_rooms) << " | "
                  << Pct(r.scores.recall_pooled) << " | " << Pct(r.scores.precision_segs) << " | "
                  << Pct(r.scores.precision_pooled) << " | " << buf << " |\n";
      }
      std::cout << "\n";
    }
    std::cout
        << "| method (mean over maps) | recall rooms % | recall pooled % | precision segs % | "
           "precision pooled % | mean wall ms | mean cpu ms | max cpu ms | cpu / baseline |\n"
           "|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& [method_name, method] : methods) {
      Scores mean;
      double ms = 0.0;
      double cpu = 0.0;
      double max_ms = 0.0;
      double ratio = 0.0;
      int n = 0;
      for (const auto& r : rows) {
        if (r.furnished != furnished || r.method != method_name) continue;
        mean.recall_rooms += r.scores.recall_rooms;
        mean.recall_pooled += r.scores.recall_pooled;
        mean.precision_segs += r.scores.precision_segs;
        mean.precision_pooled += r.scores.precision_pooled;
        ms += r.ms;
        cpu += r.cpu_ms;
        max_ms = std::max(max_ms, r.cpu_ms);
        ratio += r.cpu_ms / r.baseline_cpu_ms;
        ++n;
      }
      char buf[96];
      std::snprintf(buf, sizeof buf, "%.1f | %.1f | %.1f | %.2f", ms / n, cpu / n, max_ms,
                    ratio / n);
      std::cout << "| reasonnavi " << method_name << " | " << Pct(mean.recall_rooms / n) << " | "
                << Pct(mean.recall_pooled / n) << " | " << Pct(mean.precision_segs / n) << " | "
                << Pct(mean.precision_pooled / n) << " | " << buf << " |\n";
    }
    if (furnished) {
      std::cout << "| Bormann 2016 morphological (published) | 84.6 | | 90.5 | | 1600 | | | |\n"
                   "| Bormann 2016 distance (published) | 76.1 | | 88.4 | | 1800 | | | |\n"
                   "| Bormann 2016 Voronoi (published) | 86.6 | | 94.5 | | 13000 | | | |\n";
    } else {
      std::cout << "| Bormann 2016 morphological (published) | 98.1 | | 88.5 | | 1600 | | | |\n"
                   "| Bormann 2016 distance (published) | 96.9 | | 88.4 | | 1800 | | | |\n"
                   "| Bormann 2016 Voronoi (published) | 95.0 | | 94.8 | | 13000 | | | |\n";
    }
  };
  print_table(false);
  print_table(true);
  std::cout
      << "\nPublished figures: Bormann et al., ICRA 2016, via a secondary source (unverified; "
         "averaging form not stated). Runtime of the published methods includes ROS "
         "transport.\n";

  if (!out_dir.empty()) {
    fs::create_directories(out_dir);
    nlohmann::json j = nlohmann::json::array();
    std::ofstream csv(fs::path(out_dir) / "ipa_segmentation.csv");
    csv << "map,furnished,method,gt_rooms,segments,recall_rooms,recall_pooled,precision_segments,"
           "precision_pooled,wall_ms,cpu_ms,baseline_wall_ms,baseline_cpu_ms\n";
    for (const auto& r : rows) {
      j.push_back({{"map", r.map},
                   {"furnished", r.furnished},
                   {"method", r.method},
                   {"gt_rooms", r.scores.gt_rooms},
                   {"segments", r.scores.segments},
                   {"recall_rooms", r.scores.recall_rooms},
                   {"recall_pooled", r.scores.recall_pooled},
                   {"precision_segments", r.scores.precision_segs},
                   {"precision_pooled", r.scores.precision_pooled},
                   {"wall_ms", r.ms},
                   {"cpu_ms", r.cpu_ms},
                   {"baseline_wall_ms", r.baseline_ms},
                   {"baseline_cpu_ms", r.baseline_cpu_ms}});
      csv << r.map << "," << (r.furnished ? 1 : 0) << "," << r.method << "," << r.scores.gt_rooms
          << "," << r.scores.segments << "," << r.scores.recall_rooms << ","
          << r.scores.recall_pooled << "," << r.scores.precision_segs << ","
          << r.scores.precision_pooled << "," << r.ms << "," << r.cpu_ms << "," << r.baseline_ms
          << "," << r.baseline_cpu_ms << "\n";
    }
    std::ofstream(fs::path(out_dir) / "ipa_segmentation.json") << j.dump(2) << "\n";
  }
  return 0;
}
