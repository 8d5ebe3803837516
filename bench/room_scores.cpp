// reasonnavi_bench_rooms: room-segmentation scores on the user's path (issue 10, items 3 and 4).
//
// Scores exactly what a user gets: for every map it runs the real `reasonnavi` binary as a
// subprocess (`preprocess MAP -o site.db -q --method M`, raster maps with `--resolution 0.05`,
// ROS YAML and DXF with their own scale), then `export site.db --rooms-png rooms.png` and
// `inspect site.db --json`, reads the 16-bit rooms PNG (pixel = room number, 0 = none) and
// scores it against the ground truth. Nothing of the library is linked in, so `--cli` can point
// at an older binary for "before" figures.
//
// Metric (docs/reference/room_segmentation.md §2, averaged per room / per segment), per map:
//   recall    = mean over GT rooms G of max_S |G ∩ S| / |G|
//   precision = mean over segments S of max_G |G ∩ S| / |S|
// where S ranges over every room label in rooms.png and |S| is the segment's whole area, so its
// pixels outside every GT room count against it. Unlike the IPA evaluator, small segments are
// not dropped: the user gets them. A map with no segment has precision 0.
//
// Sets (paths relative to --data):
//   ipa            room_segmentation/maps/NAME.png, GT room_segmentation/gt/NAME_gt.png by the
//                  IPA rule (pixels > 250, 8-connected regions, regions <= 100 px dropped)
//   ipa_furnished  room_segmentation/maps_furnished/NAME_furnitures.png, the same unfurnished GT
//   slam           room_segmentation_real/slam_full/maps/NAME.png, colour GT gt/NAME_gt.png: one
//                  colour per room (disconnected pixels included), black outside, colours of
//                  fewer than 200 px are no room
//   all            no GT, node check only: every map under the folders of kAllSources; a raster
//                  that a ROS YAML beside it names is run through the YAML only
// A map run by several sets with the same method (e.g. slam and all) is preprocessed once.
//
// For every map it reports the room count, the rooms that got no navigation node, and the
// wall and CPU time of the preprocess call (with --jobs > 1 the calls share the machine).
// --check exits 1 naming the map and figure when a room has no node, a map failed, or a mean
// falls below --min-recall / --min-precision / --min-worst-precision. A map the CLI rightly
// rejects (e.g. a DXF site plan without walls) is named by --expect-fail: its failure is still
// reported, and --check then fails if it stops failing.
//
// Exit codes: 0 ok; 1 a map failed (not named by --expect-fail) or --check failed; 2 bad flags,
// or data missing under --require-data (or REASONNAVI_REQUIRE_DATA=1); 77 nothing ran because
// all data is missing (ctest's SKIP_RETURN_CODE).
//
// Example:
//   reasonnavi_bench_rooms --sets ipa,slam --methods adaptive --out bench-out/rooms
//   reasonnavi_bench_rooms --cli /old/reasonnavi --sets all --methods adaptive --check

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/text.hpp"

extern char** environ;

namespace fs = std::filesystem;
using reasonnavi::Error;
using reasonnavi::ErrorCode;
using reasonnavi::MakeError;
using reasonnavi::OkStatus;
using reasonnavi::Result;
using reasonnavi::Status;
using reasonnavi::ToLower;

namespace {

constexpr double kImageResolutionM = 0.05;  // Raster maps without a YAML [m/px] (IPA, SLAM).
constexpr int kIpaFreeAbove = 250;          // IPA GT: pixels > 250 are room space.
constexpr int kIpaMaxDroppedPx = 100;       // IPA GT: regions of <= 100 px are dropped.
constexpr int kColourMinRoomPx = 200;       // Colour GT: fewer pixels is drawing noise.
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;
constexpr int kExitNothingRan = 77;  // ctest's SKIP_RETURN_CODE.

const std::vector<std::string> kSetNames = {"ipa", "ipa_furnished", "slam", "all"};

// Where `all` looks for maps: <data>/<folder>, or each sub-folder <data>/<folder>/*/<sub> when
// `sub` is set ("." = the sub-folder itself). floorplans/ holds JSON layouts (HouseExpo,
// RPLAN, ProcTHOR) and semantic HM3D renders that are no occupancy map; only its real SLAM home
// grids are maps (their README: 0.05 m/px, unverified).
struct AllSource {
  std::string folder;
  std::string sub;
};
const std::vector<AllSource> kAllSources = {
    {"room_segmentation/maps", ""},
    {"room_segmentation/maps_furnished", ""},
    {"room_segmentation/extra_no_gt", ""},
    {"room_segmentation_real/slam_full/maps", ""},
    {"room_segmentation_real/slam_partial", "maps"},
    {"room_segmentation_real/homes", ""},
    {"ros_maps", "."},
    {"cad", ""},
    {"floorplans/rrce_real_home_gridmaps", ""},
};

enum class GtKind { kIpa, kColour };

// One map file as `reasonnavi preprocess` gets it.
struct MapInput {
  fs::path path;
  bool raster = false;  // Image without YAML: gets --resolution.
};

struct GtRef {
  GtKind kind = GtKind::kIpa;
  fs::path path;
};

// One map of one set, as listed before anything runs.
struct Entry {
  std::string set;
  std::string name;                  // Unique within the set; shown in the tables.
  std::vector<std::string> aliases;  // Also accepted by --maps (file stem, relative path).
  MapInput input;
  std::optional<GtRef> gt;  // Scored sets only.
  std::string list_error;   // Set when the map cannot be scored as listed (its GT is missing).
};

struct Scores {
  int gt_rooms = 0;
  int segments = 0;
  int small_segments = 0;  // Segments of <= 100 px (the IPA evaluator would drop them).
  double recall = 0.0;
  double precision = 0.0;
};

// One `preprocess` + `export` + `inspect` of one map file with one method, scored against
// every GT of the entries that share it.
struct Run {
  MapInput input;
  std::string method;
  std::string label;       // "set/method name" of the first entry, for progress lines.
  std::vector<GtRef> gts;  // Distinct GTs to score against.
  // Results:
  bool ok = false;
  std::string error;    // Why the run failed (stage and the CLI's own message).
  double wall_s = 0.0;  // Wall time of the preprocess call.
  double cpu_s = 0.0;   // User + system CPU time of the preprocess call.
  int rooms = 0;
  int nodes = 0;
  std::vector<int> rooms_without_node;  // Room numbers.
  int png_labels = 0;                   // Distinct non-zero labels in rooms.png.
  std::string version;                  // provenance.reasonnavi_version of the bundle.
  std::vector<Result<Scores>> scores;   // Parallel to gts.
};

// One row of output: an entry with its run.
struct Row {
  std::string set;
  std::string method;
  std::string name;
  std::size_t run = 0;
  int gt = -1;               // Index into Run::gts, -1 for `all`.
  std::string list_error;    // From the entry.
  bool expect_fail = false;  // Named by --expect-fail: its failure is no error, success is.
};

// ---------------------------------------------------------------- small helpers

std::vector<std::string> SplitCsv(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The CLI's message on one line: non-empty lines joined by " | ", at most `limit` chars.
std::string OneLine(const std::string& text, std::size_t limit = 400) {
  std::string out;
  std::stringstream ss(text);
  for (std::string line; std::getline(ss, line);) {
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    if (line.empty()) continue;
    if (!out.empty()) out += " | ";
    out += line;
  }
  if (out.size() > limit) out = out.substr(0, limit) + "...";
  return out;
}

std::string Pct(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", 100.0 * v);
  return buf;
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string JoinInts(const std::vector<int>& v, const char* sep) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + std::to_string(v[i]);
  return out;
}

// A Markdown table cell: '|' escaped, newlines as spaces.
std::string Cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c == '\n' || c == '\r' ? ' ' : c;
  }
  return out;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// ---------------------------------------------------------------- subprocess

struct ProcessOutcome {
  int exit_code = -1;   // -1: killed by a signal, timed out or not started.
  std::string failure;  // Set when exit_code != 0: how it ended and its output.
  std::string out;      // stdout.
  double wall_s = 0.0;
  double cpu_s = 0.0;
};

// Runs argv[0] with stdout/stderr captured in `dir`, killing it after `timeout_s`.
// posix_spawn is safe from several threads at once (glibc spawns with CLONE_VFORK).
ProcessOutcome RunProcess(const std::vector<std::string>& argv, const fs::path& dir,
                          const std::string& stage, double timeout_s) {
  ProcessOutcome o;
  const fs::path out_path = dir / (stage + ".out");
  const fs::path err_path = dir / (stage + ".err");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    o.failure = stage + ": cannot start " + argv[0] + ": " + std::strerror(rc);
    return o;
  }
  int status = 0;
  rusage usage{};
  bool timed_out = false;
  while (true) {
    const pid_t r = wait4(pid, &status, WNOHANG, &usage);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) {
      o.failure = stage + ": wait4 failed: " + std::strerror(errno);
      return o;
    }
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!timed_out && elapsed > timeout_s) {
      kill(pid, SIGKILL);
      timed_out = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.cpu_s = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
            1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  o.out = ReadFile(out_path);
  const std::string err = ReadFile(err_path);
  if (timed_out) {
    o.failure = stage + ": killed after the --timeout of " + Fixed(timeout_s, 0) + " s";
  } else if (WIFSIGNALED(status)) {
    o.failure = stage + ": killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
                strsignal(WTERMSIG(status)) + ")";
  } else {
    o.exit_code = WEXITSTATUS(status);
    if (o.exit_code != 0) o.failure = stage + ": exit " + std::to_string(o.exit_code);
  }
  if (!o.failure.empty()) {
    const std::string text = OneLine(err + "\n" + o.out);
    if (!text.empty()) o.failure += ": " + text;
  }
  return o;
}

// ---------------------------------------------------------------- ground truth and scoring

struct GroundTruth {
  cv::Mat labels;  // CV_32S, 0 = no room, 1..rooms.
  int rooms = 0;
};

// IPA rule (as bench/ipa_segmentation.cpp): pixels > 250, 8-connected regions, > 100 px kept.
Result<GroundTruth> IpaGroundTruth(const fs::path& path) {
  const cv::Mat gt = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (gt.empty()) return MakeError(ErrorCode::kNotFound, "cannot read GT ", path.string());
  const cv::Mat bin = gt > kIpaFreeAbove;
  cv::Mat cc;
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(bin, cc, stats, centroids, 8, CV_32S);
  std::vector<int> remap(static_cast<std::size_t>(n), 0);
  GroundTruth out;
  for (int k = 1; k < n; ++k) {
    if (stats.at<int>(k, cv::CC_STAT_AREA) > kIpaMaxDroppedPx) {
      remap[static_cast<std::size_t>(k)] = ++out.rooms;
    }
  }
  for (int r = 0; r < cc.rows; ++r) {
    int* p = cc.ptr<int>(r);
    for (int c = 0; c < cc.cols; ++c) p[c] = remap[static_cast<std::size_t>(p[c])];
  }
  out.labels = cc;
  return out;
}

// One colour per room (its pixels need not be connected), black = outside; colours of fewer
// than 200 px are no room. Rooms are numbered in increasing (R, G, B) order.
Result<GroundTruth> ColourGroundTruth(const fs::path& path) {
  const cv::Mat gt = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (gt.empty()) return MakeError(ErrorCode::kNotFound, "cannot read GT ", path.string());
  auto key = [](const cv::Vec3b& bgr) {
    return (static_cast<std::uint32_t>(bgr[2]) << 16) | (static_cast<std::uint32_t>(bgr[1]) << 8) |
           static_cast<std::uint32_t>(bgr[0]);
  };
  std::map<std::uint32_t, int> counts;
  for (int r = 0; r < gt.rows; ++r) {
    const auto* p = gt.ptr<cv::Vec3b>(r);
    for (int c = 0; c < gt.cols; ++c) ++counts[key(p[c])];
  }
  std::map<std::uint32_t, int> label;
  GroundTruth out;
  for (const auto& [colour, n] : counts) {
    if (colour != 0 && n >= kColourMinRoomPx) label[colour] = ++out.rooms;
  }
  out.labels = cv::Mat(gt.rows, gt.cols, CV_32S, cv::Scalar(0));
  for (int r = 0; r < gt.rows; ++r) {
    const auto* p = gt.ptr<cv::Vec3b>(r);
    int* q = out.labels.ptr<int>(r);
    for (int c = 0; c < gt.cols; ++c) {
      const auto it = label.find(key(p[c]));
      q[c] = it == label.end() ? 0 : it->second;
    }
  }
  if (out.rooms == 0) {
    return MakeError(ErrorCode::kInvalidArgument, "GT ", path.string(),
                     " has no colour of >= ", kColourMinRoomPx, " px besides black");
  }
  return out;
}

Result<GroundTruth> LoadGroundTruth(const GtRef& ref) {
  return ref.kind == GtKind::kIpa ? IpaGroundTruth(ref.path) : ColourGroundTruth(ref.path);
}

// `seg` is rooms.png (CV_16U), `gt` its ground truth of the same size.
Scores Score(const GroundTruth& gt, const cv::Mat& seg) {
  std::vector<int> index(65536, -1);  // Room label -> dense segment index.
  std::vector<std::int64_t> seg_size;
  for (int r = 0; r < seg.rows; ++r) {
    const auto* s = seg.ptr<std::uint16_t>(r);
    for (int c = 0; c < seg.cols; ++c) {
      if (s[c] == 0) continue;
      int& i = index[s[c]];
      if (i < 0) {
        i = static_cast<int>(seg_size.size());
        seg_size.push_back(0);
      }
      ++seg_size[static_cast<std::size_t>(i)];
    }
  }
  const std::size_t n_gt = static_cast<std::size_t>(gt.rooms) + 1;
  std::vector<std::int64_t> gt_size(n_gt, 0);
  std::vector<std::int64_t> overlap(seg_size.size() * n_gt, 0);
  for (int r = 0; r < seg.rows; ++r) {
    const auto* s = seg.ptr<std::uint16_t>(r);
    const int* g = gt.labels.ptr<int>(r);
    for (int c = 0; c < seg.cols; ++c) {
      const auto gj = static_cast<std::size_t>(g[c]);
      if (gj == 0) continue;
      ++gt_size[gj];
      if (s[c] != 0) ++overlap[static_cast<std::size_t>(index[s[c]]) * n_gt + gj];
    }
  }
  Scores out{.gt_rooms = gt.rooms, .segments = static_cast<int>(seg_size.size())};
  for (std::size_t i = 0; i < seg_size.size(); ++i) {
    std::int64_t best = 0;
    for (std::size_t j = 1; j < n_gt; ++j) best = std::max(best, overlap[i * n_gt + j]);
    out.precision += static_cast<double>(best) / static_cast<double>(seg_size[i]);
    if (seg_size[i] <= kIpaMaxDroppedPx) ++out.small_segments;
  }
  if (!seg_size.empty()) out.precision /= static_cast<double>(seg_size.size());
  int counted = 0;
  for (std::size_t j = 1; j < n_gt; ++j) {
    if (gt_size[j] == 0) continue;  // Cannot happen: every label has pixels.
    std::int64_t best = 0;
    for (std::size_t i = 0; i < seg_size.size(); ++i) best = std::max(best, overlap[i * n_gt + j]);
    out.recall += static_cast<double>(best) / static_cast<double>(gt_size[j]);
    ++counted;
  }
  if (counted > 0) out.recall /= counted;
  return out;
}

// ---------------------------------------------------------------- listing the sets

bool IsRaster(const fs::path& p) {
  const std::string ext = ToLower(p.extension().string());
  return ext == ".png" || ext == ".pgm" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp";
}

bool IsYaml(const fs::path& p) {
  const std::string ext = ToLower(p.extension().string());
  return ext == ".yaml" || ext == ".yml";
}

// The image a ROS map YAML names, resolved beside the YAML; nullopt when it names none.
std::optional<fs::path> YamlImage(const fs::path& yaml) {
  std::ifstream in(yaml);
  const std::regex key(R"(^\s*image\s*:\s*["']?([^"'#]*?)["']?\s*(#.*)?$)");
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_match(line, m, key) && !m[1].str().empty()) {
      fs::path image = m[1].str();
      return image.is_absolute() ? image : yaml.parent_path() / image;
    }
  }
  return std::nullopt;
}

std::vector<fs::path> SortedFiles(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file()) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<fs::path> SortedDirs(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_directory()) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

struct Listing {
  std::vector<Entry> entries;
  std::vector<std::string> missing;  // Absent folders, as paths.
};

// NAME.png maps (NAME = stem minus `suffix`) with GT <gt_dir>/NAME_gt.png.
void ListScoredSet(const std::string& set, const fs::path& data, const std::string& maps_rel,
                   const std::string& gt_rel, const std::string& suffix, GtKind kind,
                   Listing& out) {
  const fs::path maps = data / maps_rel;
  const fs::path gts = data / gt_rel;
  bool absent = false;
  for (const auto& dir : {maps, gts}) {
    if (!fs::is_directory(dir)) {
      out.missing.push_back(set + ": " + dir.string());
      absent = true;
    }
  }
  if (absent) return;
  std::size_t listed = 0;
  for (const auto& file : SortedFiles(maps)) {
    if (ToLower(file.extension().string()) != ".png") continue;
    std::string name = file.stem().string();
    if (!suffix.empty() && name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      name.resize(name.size() - suffix.size());
    }
    Entry e{.set = set,
            .name = name,
            .aliases = {file.stem().string()},
            .input = {.path = file, .raster = true}};
    const fs::path gt = gts / (name + "_gt.png");
    if (fs::is_regular_file(gt)) {
      e.gt = GtRef{.kind = kind, .path = gt};
    } else {
      e.list_error = "missing GT " + gt.string();
    }
    out.entries.push_back(std::move(e));
    ++listed;
  }
  if (listed == 0) out.missing.push_back(set + ": no .png map in " + maps.string());
}

// Maps of one folder for `all`: rasters, ROS YAMLs (their image is then not run on its own), DXF.
void ListFolder(const fs::path& data, const fs::path& dir, Listing& out) {
  const auto files = SortedFiles(dir);
  std::set<fs::path> named_by_yaml;
  for (const auto& f : files) {
    if (!IsYaml(f)) continue;
    if (auto image = YamlImage(f)) named_by_yaml.insert(fs::weakly_canonical(*image));
  }
  for (const auto& f : files) {
    MapInput input{.path = f};
    if (IsYaml(f)) {
      if (!YamlImage(f)) continue;  // Not a map_server YAML.
    } else if (IsRaster(f)) {
      if (named_by_yaml.count(fs::weakly_canonical(f)) > 0) continue;
      input.raster = true;
    } else if (ToLower(f.extension().string()) != ".dxf") {
      continue;
    }
    const std::string rel = fs::relative(f, data).string();
    out.entries.push_back(
        Entry{.set = "all", .name = rel, .aliases = {f.stem().string()}, .input = input});
  }
}

void ListAll(const fs::path& data, Listing& out) {
  for (const auto& src : kAllSources) {
    const fs::path dir = data / src.folder;
    if (!fs::is_directory(dir)) {
      out.missing.push_back("all: " + dir.string());
      continue;
    }
    if (src.sub.empty()) {
      ListFolder(data, dir, out);
      continue;
    }
    for (const auto& child : SortedDirs(dir)) {
      const fs::path d = src.sub == "." ? child : child / src.sub;
      if (fs::is_directory(d)) ListFolder(data, d, out);
    }
  }
}

// ---------------------------------------------------------------- one run

struct Settings {
  std::string cli;
  double timeout_s = 1800.0;
  bool keep_work = false;
};

Status ParseInspect(const std::string& text, Run& run) {
  try {
    const auto j = nlohmann::json::parse(text);
    const auto& maps = j.at("maps");
    if (maps.size() != 1) {
      return MakeError(ErrorCode::kInvalidArgument, "inspect: expected 1 map, got ", maps.size());
    }
    const auto& m = maps.at(0);
    run.rooms = m.at("room_count").get<int>();
    run.nodes = m.at("node_count").get<int>();
    for (const auto& room : m.at("rooms")) {
      if (room.at("nodes").get<int>() == 0) {
        run.rooms_without_node.push_back(room.at("number").get<int>());
      }
    }
    if (m.contains("provenance") && m["provenance"].contains("reasonnavi_version")) {
      run.version = m["provenance"]["reasonnavi_version"].get<std::string>();
    }
  } catch (const nlohmann::json::exception& e) {
    return MakeError(ErrorCode::kDataLoss, "inspect --json: ", e.what());
  }
  return OkStatus();
}

// Size of a raster map, for checking it against its GT before anything runs.
Result<cv::Size> ImageSize(const fs::path& path) {
  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (image.empty()) return MakeError(ErrorCode::kNotFound, "cannot read map ", path.string());
  return image.size();
}

std::string SizeText(const cv::Size& s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

void Execute(Run& run, const fs::path& dir, const Settings& settings) {
  // Ground truths first: a broken GT is reported by name, and the node check still runs.
  std::vector<std::optional<GroundTruth>> gts(run.gts.size());
  run.scores.assign(run.gts.size(), Result<Scores>(Scores{}));
  std::optional<cv::Size> map_size;
  for (std::size_t i = 0; i < run.gts.size(); ++i) {
    auto gt = LoadGroundTruth(run.gts[i]);
    if (!gt) {
      run.scores[i] = gt.error();
      continue;
    }
    if (!map_size) {
      auto size = ImageSize(run.input.path);
      if (!size) {
        run.scores[i] = size.error();
        continue;
      }
      map_size = *size;
    }
    if (gt->labels.size() != *map_size) {
      run.scores[i] = MakeError(ErrorCode::kInvalidArgument, "map ", run.input.path.string(),
                                " is ", SizeText(*map_size), " but its GT ",
                                run.gts[i].path.string(), " is ", SizeText(gt->labels.size()));
      continue;
    }
    gts[i] = std::move(*gt);
  }

  fs::create_directories(dir);
  const std::string db = (dir / "site.db").string();
  const std::string png = (dir / "rooms.png").string();
  std::vector<std::string> pre = {
      settings.cli, "preprocess", run.input.path.string(), "-o", db, "-q", "--method", run.method};
  if (run.input.raster) {
    pre.push_back("--resolution");
    pre.push_back(Fixed(kImageResolutionM, 2));
  }
  const auto p = RunProcess(pre, dir, "preprocess", settings.timeout_s);
  run.wall_s = p.wall_s;
  run.cpu_s = p.cpu_s;
  auto finish = [&](std::string error) {
    run.error = std::move(error);
    run.ok = run.error.empty();
    if (!run.ok) {
      for (auto& s : run.scores) {
        if (s) s = MakeError(ErrorCode::kFailedPrecondition, run.error);
      }
    }
    if (!settings.keep_work) {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  };
  if (p.exit_code != 0) return finish(p.failure);
  const auto e = RunProcess({settings.cli, "export", db, "--rooms-png", png}, dir, "export",
                            settings.timeout_s);
  if (e.exit_code != 0) return finish(e.failure);
  const auto in =
      RunProcess({settings.cli, "inspect", db, "--json"}, dir, "inspect", settings.timeout_s);
  if (in.exit_code != 0) return finish(in.failure);
  if (auto s = ParseInspect(in.out, run); !s) return finish(s.error().message);

  const cv::Mat seg = cv::imread(png, cv::IMREAD_UNCHANGED);
  if (seg.empty()) return finish("cannot read the exported " + png);
  if (seg.type() != CV_16UC1) {
    return finish("exported rooms png is not 16-bit grey (OpenCV type " +
                  std::to_string(seg.type()) + ")");
  }
  std::vector<bool> present(65536, false);
  for (int r = 0; r < seg.rows; ++r) {
    const auto* s = seg.ptr<std::uint16_t>(r);
    for (int c = 0; c < seg.cols; ++c) present[s[c]] = true;
  }
  run.png_labels = static_cast<int>(std::count(present.begin() + 1, present.end(), true));
  for (std::size_t i = 0; i < run.gts.size(); ++i) {
    if (!gts[i]) continue;
    if (gts[i]->labels.size() != seg.size()) {
      run.scores[i] =
          MakeError(ErrorCode::kInvalidArgument, "rooms.png of ", run.input.path.string(), " is ",
                    SizeText(seg.size()), " but its GT ", run.gts[i].path.string(), " is ",
                    SizeText(gts[i]->labels.size()));
      continue;
    }
    run.scores[i] = Score(*gts[i], seg);
  }
  finish("");
}

// ---------------------------------------------------------------- summaries and output

struct Summary {
  std::string set;
  std::string method;
  int maps = 0;
  int failed = 0;           // Including the expected failures.
  int expected_failed = 0;  // Failures of maps named by --expect-fail.
  int scored = 0;           // Maps with scores (scored sets).
  double mean_recall = 0.0;
  double mean_precision = 0.0;
  std::string worst_precision_map;
  double worst_precision = 0.0;
  std::string worst_recall_map;
  double worst_recall = 0.0;
  int maps_with_roomless = 0;  // Maps with a room without node.
  int rooms_without_node = 0;  // Summed over maps.
  double wall_s = 0.0;
  double cpu_s = 0.0;
};

// A row's failure: its listing error, the run's error, or its GT's error.
std::string RowError(const Row& row, const std::vector<Run>& runs) {
  if (!row.list_error.empty()) return row.list_error;
  const Run& run = runs[row.run];
  if (!run.ok) return run.error;
  if (row.gt >= 0 && !run.scores[static_cast<std::size_t>(row.gt)]) {
    return run.scores[static_cast<std::size_t>(row.gt)].error().message;
  }
  return "";
}

// "0", or the count and the first room numbers (all of them are in the CSV and JSON).
std::string RoomlessText(const Run& run) {
  constexpr std::size_t kShown = 8;
  const auto& v = run.rooms_without_node;
  if (v.empty()) return "0";
  std::vector<int> shown(v.begin(),
                         v.begin() + static_cast<std::ptrdiff_t>(std::min(kShown, v.size())));
  return std::to_string(v.size()) + " (rooms " + JoinInts(shown, ", ") +
         (v.size() > kShown ? ", ..." : "") + ")";
}

std::vector<Summary> Summarise(const std::vector<Row>& rows, const std::vector<Run>& runs) {
  std::vector<Summary> out;
  std::map<std::pair<std::string, std::string>, std::size_t> where;
  for (const Row& row : rows) {
    const auto key = std::make_pair(row.set, row.method);
    if (where.count(key) == 0) {
      where[key] = out.size();
      out.push_back(Summary{.set = row.set, .method = row.method});
    }
    Summary& s = out[where[key]];
    ++s.maps;
    const Run& run = runs[row.run];
    if (run.ok) {
      s.wall_s += run.wall_s;
      s.cpu_s += run.cpu_s;
      s.rooms_without_node += static_cast<int>(run.rooms_without_node.size());
      if (!run.rooms_without_node.empty()) ++s.maps_with_roomless;
    }
    if (!RowError(row, runs).empty()) {
      ++s.failed;
      if (row.expect_fail) ++s.expected_failed;
      continue;
    }
    if (row.gt < 0) continue;
    const Scores& sc = *run.scores[static_cast<std::size_t>(row.gt)];
    if (s.scored == 0 || sc.precision < s.worst_precision) {
      s.worst_precision = sc.precision;
      s.worst_precision_map = row.name;
    }
    if (s.scored == 0 || sc.recall < s.worst_recall) {
      s.worst_recall = sc.recall;
      s.worst_recall_map = row.name;
    }
    s.mean_recall += sc.recall;
    s.mean_precision += sc.precision;
    ++s.scored;
  }
  for (Summary& s : out) {
    if (s.scored > 0) {
      s.mean_recall /= s.scored;
      s.mean_precision /= s.scored;
    }
  }
  return out;
}

struct Thresholds {
  std::optional<double> min_recall;
  std::optional<double> min_precision;
  std::optional<double> min_worst_precision;
};

// Every reason for --check to fail, one line each, naming the map and figure.
std::vector<std::string> CheckFailures(const std::vector<Row>& rows, const std::vector<Run>& runs,
                                       const std::vector<Summary>& summaries, const Thresholds& t) {
  std::vector<std::string> out;
  std::set<std::size_t> reported_runs;  // A run shared by several rows is reported once.
  for (const Row& row : rows) {
    const std::string label = row.set + "/" + row.method + " " + row.name;
    const Run& run = runs[row.run];
    const bool first = reported_runs.insert(row.run).second;
    if (row.expect_fail) {
      if (RowError(row, runs).empty()) {
        out.push_back(label + ": named by --expect-fail but it did not fail (" +
                      std::to_string(run.rooms) + " rooms)");
      }
      continue;
    }
    if (!row.list_error.empty()) out.push_back(label + ": failed: " + row.list_error);
    if (!run.ok) {
      if (first) out.push_back(label + ": failed: " + run.error);
      continue;
    }
    if (row.gt >= 0 && !run.scores[static_cast<std::size_t>(row.gt)]) {
      out.push_back(label +
                    ": failed: " + run.scores[static_cast<std::size_t>(row.gt)].error().message);
    }
    if (first && !run.rooms_without_node.empty()) {
      out.push_back(label + ": " + std::to_string(run.rooms_without_node.size()) + " of " +
                    std::to_string(run.rooms) + " rooms have no node (rooms " +
                    JoinInts(run.rooms_without_node, ", ") + ")");
    }
  }
  for (const Summary& s : summaries) {
    if (s.set == "all") continue;
    const std::string label = s.set + "/" + s.method;
    if (s.scored == 0) {
      if (t.min_recall || t.min_precision || t.min_worst_precision) {
        out.push_back(label + ": no map was scored, thresholds cannot hold");
      }
      continue;
    }
    if (t.min_recall && s.mean_recall < *t.min_recall) {
      out.push_back(label + ": mean recall " + Fixed(s.mean_recall, 4) + " < --min-recall " +
                    Fixed(*t.min_recall, 4));
    }
    if (t.min_precision && s.mean_precision < *t.min_precision) {
      out.push_back(label + ": mean precision " + Fixed(s.mean_precision, 4) +
                    " < --min-precision " + Fixed(*t.min_precision, 4));
    }
    if (t.min_worst_precision && s.worst_precision < *t.min_worst_precision) {
      out.push_back(label + ": precision of " + s.worst_precision_map + " " +
                    Fixed(s.worst_precision, 4) + " < --min-worst-precision " +
                    Fixed(*t.min_worst_precision, 4));
    }
  }
  return out;
}

void PrintMarkdown(std::ostream& os, const std::vector<Row>& rows, const std::vector<Run>& runs,
                   const std::vector<Summary>& summaries, const std::string& cli,
                   const std::set<std::string>& versions, const fs::path& data, int jobs,
                   const std::vector<std::string>& missing) {
  os << "# Room segmentation on the user's path\n\n"
     << "CLI `" << cli << "`";
  if (!versions.empty()) {
    os << " (bundle version";
    for (const auto& v : versions) os << " " << v;
    os << ")";
  }
  os << ", data `" << data.string() << "`, " << jobs
     << " map(s) at a time. Recall = mean over GT rooms of the best overlap / room; precision = "
        "mean over all segments of rooms.png of the best overlap / whole segment. Seconds = wall "
        "time of `reasonnavi preprocess` (with several maps at a time they share the machine); "
        "cpu s = its user + system time.\n\n";
  if (!missing.empty()) {
    os << "**Data missing** (these maps were not run):\n\n";
    for (const auto& m : missing) os << "- " << m << "\n";
    os << "\n";
  }
  os << "## Summary\n\n"
        "| set | method | maps | failed | mean recall % | mean precision % | worst precision % "
        "(map) | worst recall % (map) | maps with a room without node | rooms without node | "
        "preprocess wall s (sum) | cpu s (sum) "
        "|\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Summary& s : summaries) {
    os << "| " << s.set << " | " << s.method << " | " << s.maps << " | " << s.failed
       << (s.expected_failed > 0 ? " (" + std::to_string(s.expected_failed) + " expected)" : "")
       << " | ";
    if (s.scored > 0) {
      os << Pct(s.mean_recall) << " | " << Pct(s.mean_precision) << " | " << Pct(s.worst_precision)
         << " (" << s.worst_precision_map << ") | " << Pct(s.worst_recall) << " ("
         << s.worst_recall_map << ") | ";
    } else {
      os << "- | - | - | - | ";
    }
    os << s.maps_with_roomless << " | " << s.rooms_without_node << " | " << Fixed(s.wall_s, 1)
       << " | " << Fixed(s.cpu_s, 1) << " |\n";
  }
  for (const Summary& s : summaries) {
    os << "\n## " << s.set << " / " << s.method << "\n\n";
    const bool scored = s.set != "all";
    if (scored) {
      os << "| map | GT rooms | segments (<= 100 px) | recall % | precision % | rooms without "
            "node | seconds | cpu s | note |\n|---|---|---|---|---|---|---|---|---|\n";
    } else {
      os << "| map | rooms | nodes | rooms without node | seconds | cpu s | note |\n"
            "|---|---|---|---|---|---|---|\n";
    }
    for (const Row& row : rows) {
      if (row.set != s.set || row.method != s.method) continue;
      const Run& run = runs[row.run];
      const std::string error = RowError(row, runs);
      std::string note;
      if (!error.empty()) note = (row.expect_fail ? "FAILED (expected): " : "FAILED: ") + error;
      if (error.empty() && row.expect_fail) note = "--expect-fail, but it ran";
      if (run.ok && run.png_labels != run.rooms) {
        note += std::string(note.empty() ? "" : "; ") + "rooms.png has " +
                std::to_string(run.png_labels) + " labels, the bundle " +
                std::to_string(run.rooms) + " rooms";
      }
      const bool started = run.ok || run.wall_s > 0.0;
      const std::string secs = started ? Fixed(run.wall_s, 2) : "-";
      const std::string cpu = started ? Fixed(run.cpu_s, 2) : "-";
      os << "| " << Cell(row.name) << " | ";
      if (scored) {
        if (error.empty()) {
          const Scores& sc = *run.scores[static_cast<std::size_t>(row.gt)];
          os << sc.gt_rooms << " | " << sc.segments << " (" << sc.small_segments << ") | "
             << Pct(sc.recall) << " | " << Pct(sc.precision) << " | ";
        } else {
          os << "- | " << (run.ok ? std::to_string(run.png_labels) : "-") << " | - | - | ";
        }
      } else {
        os << (run.ok ? std::to_string(run.rooms) : "-") << " | "
           << (run.ok ? std::to_string(run.nodes) : "-") << " | ";
      }
      os << (run.ok ? RoomlessText(run) : "-") << " | " << secs << " | " << cpu << " | "
         << Cell(note) << " |\n";
    }
  }
}

nlohmann::json SummaryJson(const Summary& s) {
  nlohmann::json j = {{"set", s.set},
                      {"method", s.method},
                      {"maps", s.maps},
                      {"failed", s.failed},
                      {"expected_failed", s.expected_failed},
                      {"maps_with_room_without_node", s.maps_with_roomless},
                      {"rooms_without_node", s.rooms_without_node},
                      {"preprocess_wall_s", s.wall_s},
                      {"preprocess_cpu_s", s.cpu_s}};
  if (s.set != "all") {
    j["scored"] = s.scored;
    if (s.scored > 0) {
      j["mean_recall"] = s.mean_recall;
      j["mean_precision"] = s.mean_precision;
      j["worst_precision"] = {{"map", s.worst_precision_map}, {"value", s.worst_precision}};
      j["worst_recall"] = {{"map", s.worst_recall_map}, {"value", s.worst_recall}};
    }
  }
  return j;
}

Status WriteOutputs(const fs::path& out_dir, const std::vector<Row>& rows,
                    const std::vector<Run>& runs, const std::vector<Summary>& summaries,
                    nlohmann::json meta) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    return MakeError(ErrorCode::kPermissionDenied, "--out ", out_dir.string(), ": ", ec.message());
  }
  std::ofstream csv(out_dir / "per_map.csv");
  csv << "set,method,map,input,status,error,gt_rooms,segments,small_segments,recall,precision,"
         "rooms,nodes,"
         "rooms_without_node,rooms_without_node_numbers,png_labels,preprocess_wall_s,"
         "preprocess_cpu_s\n";
  nlohmann::json maps = nlohmann::json::array();
  for (const Row& row : rows) {
    const Run& run = runs[row.run];
    const std::string error = RowError(row, runs);
    std::optional<Scores> sc;
    if (error.empty() && row.gt >= 0) sc = *run.scores[static_cast<std::size_t>(row.gt)];
    csv << row.set << "," << row.method << "," << CsvField(row.name) << ","
        << CsvField(run.input.path.string()) << ","
        << (error.empty()     ? "ok"
            : row.expect_fail ? "failed_expected"
                              : "failed")
        << "," << CsvField(error) << "," << (sc ? std::to_string(sc->gt_rooms) : "") << ","
        << (sc ? std::to_string(sc->segments) : "") << ","
        << (sc ? std::to_string(sc->small_segments) : "") << "," << (sc ? Fixed(sc->recall, 6) : "")
        << "," << (sc ? Fixed(sc->precision, 6) : "") << ","
        << (run.ok ? std::to_string(run.rooms) : "") << ","
        << (run.ok ? std::to_string(run.nodes) : "") << ","
        << (run.ok ? std::to_string(run.rooms_without_node.size()) : "") << ","
        << JoinInts(run.rooms_without_node, " ") << ","
        << (run.ok ? std::to_string(run.png_labels) : "") << "," << Fixed(run.wall_s, 3) << ","
        << Fixed(run.cpu_s, 3) << "\n";
    nlohmann::json m = {{"set", row.set},
                        {"method", row.method},
                        {"map", row.name},
                        {"input", run.input.path.string()},
                        {"ok", error.empty()},
                        {"preprocess_wall_s", run.wall_s},
                        {"preprocess_cpu_s", run.cpu_s}};
    if (!error.empty()) m["error"] = error;
    if (row.expect_fail) m["expect_fail"] = true;
    if (run.ok) {
      m["rooms"] = run.rooms;
      m["nodes"] = run.nodes;
      m["rooms_without_node"] = run.rooms_without_node;
      m["png_labels"] = run.png_labels;
    }
    if (sc) {
      m["gt_rooms"] = sc->gt_rooms;
      m["segments"] = sc->segments;
      m["small_segments"] = sc->small_segments;
      m["recall"] = sc->recall;
      m["precision"] = sc->precision;
    }
    maps.push_back(m);
  }
  nlohmann::json sets = nlohmann::json::array();
  for (const Summary& s : summaries) sets.push_back(SummaryJson(s));
  meta["sets"] = sets;
  meta["maps"] = maps;
  std::ofstream(out_dir / "summary.json") << meta.dump(2) << "\n";
  if (!csv)
    return MakeError(ErrorCode::kPermissionDenied, "cannot write ",
                     (out_dir / "per_map.csv").string());
  return OkStatus();
}

bool EnvIs(const char* name, const char* value) {
  const char* v = std::getenv(name);
  return v != nullptr && std::string(v) == value;
}

int Main(int argc, char** argv) {
  CLI::App app{"Room-segmentation scores of the reasonnavi CLI (preprocess, export, inspect)"};
  std::string cli = REASONNAVI_BENCH_ROOMS_CLI;
  std::string data_flag;
  std::string sets_flag = "ipa,ipa_furnished,slam,all";
  std::string methods_flag = "adaptive,paper";
  std::string maps_flag;
  std::string expect_fail_flag;
  std::string out_dir;
  std::string work_flag;
  int jobs = 2;
  bool check = false;
  bool require_data = false;
  bool keep_work = false;
  double timeout_s = 1800.0;
  Thresholds thresholds;
  app.add_option("--cli", cli, "The reasonnavi binary to score")->capture_default_str();
  app.add_option("--data", data_flag,
                 "Shared data directory (default $REASONNAVI_DATA_DIR, else " +
                     std::string(REASONNAVI_DEFAULT_SHARED_DATA_DIR) + ")");
  app.add_option("--sets", sets_flag, "Comma-separated: ipa, ipa_furnished, slam, all")
      ->capture_default_str();
  app.add_option("--methods", methods_flag, "Comma-separated: adaptive, paper")
      ->capture_default_str();
  app.add_option("--maps", maps_flag, "Only these maps (name, file stem or path under --data)");
  app.add_option("--expect-fail", expect_fail_flag,
                 "Maps the CLI is expected to reject (as --maps): their failure is reported but "
                 "is no error; their success is a --check failure");
  app.add_option("--jobs", jobs, "Maps run in parallel")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--out", out_dir, "Write summary.json and per_map.csv here");
  app.add_option("--work", work_flag, "Scratch directory (default: a fresh one under $TMPDIR)");
  app.add_flag("--keep-work", keep_work, "Keep each map's site.db, rooms.png and CLI logs");
  app.add_option("--timeout", timeout_s, "Kill a CLI call after this many seconds")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--check", check,
               "Exit 1 if a map failed, a room has no node, or a mean is below a threshold");
  app.add_option("--min-recall", thresholds.min_recall, "--check: minimum mean recall [0, 1]")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--min-precision", thresholds.min_precision,
                 "--check: minimum mean precision [0, 1]")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--min-worst-precision", thresholds.min_worst_precision,
                 "--check: minimum precision of every set's worst map [0, 1]")
      ->check(CLI::Range(0.0, 1.0));
  app.add_flag("--require-data", require_data,
               "Missing data is an error (also when REASONNAVI_REQUIRE_DATA=1)");
  CLI11_PARSE(app, argc, argv);
  if (EnvIs("REASONNAVI_REQUIRE_DATA", "1")) require_data = true;

  fs::path data = data_flag;
  if (data.empty()) {
    const char* env = std::getenv("REASONNAVI_DATA_DIR");
    data = env != nullptr && *env != '\0' ? fs::path(env)
                                          : fs::path(REASONNAVI_DEFAULT_SHARED_DATA_DIR);
  }
  if (::access(cli.c_str(), X_OK) != 0) {
    std::cerr << "error: --cli " << cli << " is not an executable file\n";
    return kExitUsage;
  }
  const auto sets = SplitCsv(sets_flag);
  const auto methods = SplitCsv(methods_flag);
  for (const auto& s : sets) {
    if (std::find(kSetNames.begin(), kSetNames.end(), s) == kSetNames.end()) {
      std::cerr << "error: --sets: unknown set '" << s << "' (ipa, ipa_furnished, slam, all)\n";
      return kExitUsage;
    }
  }
  for (const auto& m : methods) {
    if (m != "adaptive" && m != "paper") {
      std::cerr << "error: --methods: unknown method '" << m << "' (adaptive, paper)\n";
      return kExitUsage;
    }
  }
  if (sets.empty() || methods.empty()) {
    std::cerr << "error: --sets and --methods must name at least one\n";
    return kExitUsage;
  }

  // List the maps of every set, in --sets order.
  Listing listing;
  if (!fs::is_directory(data)) {
    listing.missing.push_back("data directory " + data.string() +
                              " (use --data or $REASONNAVI_DATA_DIR)");
  } else {
    for (const auto& set : sets) {
      if (set == "ipa") {
        ListScoredSet(set, data, "room_segmentation/maps", "room_segmentation/gt", "", GtKind::kIpa,
                      listing);
      } else if (set == "ipa_furnished") {
        ListScoredSet(set, data, "room_segmentation/maps_furnished", "room_segmentation/gt",
                      "_furnitures", GtKind::kIpa, listing);
      } else if (set == "slam") {
        ListScoredSet(set, data, "room_segmentation_real/slam_full/maps",
                      "room_segmentation_real/slam_full/gt", "", GtKind::kColour, listing);
      } else {
        ListAll(data, listing);
      }
    }
  }
  for (const auto& m : listing.missing) {
    std::cerr << (require_data ? "error" : "warning") << ": shared data missing: " << m
              << (require_data ? ""
                               : " (skipped; --require-data or REASONNAVI_REQUIRE_DATA=1 "
                                 "makes this fail)")
              << "\n";
  }
  if (require_data && !listing.missing.empty()) return kExitUsage;

  auto matches = [](const Entry& e, const std::string& w) {
    return w == e.name || std::find(e.aliases.begin(), e.aliases.end(), w) != e.aliases.end();
  };
  const auto expect_fail = SplitCsv(expect_fail_flag);
  for (const auto& w : expect_fail) {
    const bool known = std::any_of(listing.entries.begin(), listing.entries.end(),
                                   [&](const Entry& e) { return matches(e, w); });
    if (!known && listing.missing.empty()) {
      std::cerr << "error: --expect-fail: no map '" << w << "' in the sets " << sets_flag << "\n";
      return kExitUsage;
    }
  }

  // --maps filter.
  if (!maps_flag.empty()) {
    const auto wanted = SplitCsv(maps_flag);
    std::set<std::string> matched;
    std::vector<Entry> kept;
    for (auto& e : listing.entries) {
      bool keep = false;
      for (const auto& w : wanted) {
        if (matches(e, w)) {
          matched.insert(w);
          keep = true;
        }
      }
      if (keep) kept.push_back(std::move(e));
    }
    for (const auto& w : wanted) {
      if (matched.count(w) == 0 && listing.missing.empty()) {
        std::cerr << "error: --maps: no map '" << w << "' in the sets " << sets_flag << "\n";
        return kExitUsage;
      }
    }
    listing.entries = std::move(kept);
  }
  if (listing.entries.empty()) {
    std::cerr << "nothing to run: no map found\n";
    return listing.missing.empty() ? kExitUsage : kExitNothingRan;
  }

  // Runs: one per (map file, method); rows in set, method, map order.
  std::vector<Run> runs;
  std::vector<Row> rows;
  std::map<std::pair<std::string, std::string>, std::size_t> run_of;
  for (const auto& set : sets) {
    for (const auto& method : methods) {
      for (const Entry& e : listing.entries) {
        if (e.set != set) continue;
        const auto key = std::make_pair(fs::weakly_canonical(e.input.path).string(), method);
        auto it = run_of.find(key);
        if (it == run_of.end()) {
          it = run_of.emplace(key, runs.size()).first;
          std::string label = set;
          label.append("/").append(method).append(" ").append(e.name);
          runs.push_back(Run{.input = e.input, .method = method, .label = std::move(label)});
        }
        Run& run = runs[it->second];
        Row row{.set = set,
                .method = method,
                .name = e.name,
                .run = it->second,
                .list_error = e.list_error,
                .expect_fail = std::any_of(expect_fail.begin(), expect_fail.end(),
                                           [&](const std::string& w) { return matches(e, w); })};
        if (e.gt) {
          auto g = std::find_if(run.gts.begin(), run.gts.end(),
                                [&](const GtRef& r) { return r.path == e.gt->path; });
          if (g == run.gts.end()) {
            run.gts.push_back(*e.gt);
            g = run.gts.end() - 1;
          }
          row.gt = static_cast<int>(g - run.gts.begin());
        }
        rows.push_back(std::move(row));
      }
    }
  }

  fs::path work = work_flag;
  if (work.empty()) {
    work = fs::temp_directory_path() / ("reasonnavi_bench_rooms." + std::to_string(::getpid()));
  }
  std::error_code ec;
  fs::create_directories(work, ec);
  if (ec) {
    std::cerr << "error: --work " << work << ": " << ec.message() << "\n";
    return kExitUsage;
  }
  const Settings settings{.cli = cli, .timeout_s = timeout_s, .keep_work = keep_work};

  // Largest files first, so a slow map does not start last.
  std::vector<std::size_t> order(runs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::vector<std::uintmax_t> sizes(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::error_code size_ec;
    fs::path p = runs[i].input.path;
    if (IsYaml(p)) p = YamlImage(p).value_or(p);
    sizes[i] = fs::file_size(p, size_ec);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return sizes[a] > sizes[b]; });

  const auto t0 = std::chrono::steady_clock::now();
  std::atomic<std::size_t> next{0};
  std::mutex print_mutex;
  std::size_t done = 0;
  auto worker = [&] {
    while (true) {
      const std::size_t k = next.fetch_add(1);
      if (k >= order.size()) return;
      Run& run = runs[order[k]];
      try {
        Execute(run, work / ("run_" + std::to_string(order[k])), settings);
      } catch (const std::exception& e) {  // cv::Exception, std::bad_alloc, filesystem errors.
        run.ok = false;
        run.error = std::string("bench: ") + e.what();
      }
      std::lock_guard<std::mutex> lock(print_mutex);
      ++done;
      std::cerr << "[" << done << "/" << runs.size() << "] " << run.label << ": ";
      if (run.ok) {
        std::cerr << run.rooms << " rooms, " << run.rooms_without_node.size() << " without node, "
                  << Fixed(run.wall_s, 1) << " s\n";
      } else {
        std::cerr << "FAILED: " << run.error << "\n";
      }
    }
  };
  {
    std::vector<std::thread> pool;
    const auto n = std::min<std::size_t>(static_cast<std::size_t>(jobs), runs.size());
    for (std::size_t i = 0; i < n; ++i) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (keep_work) {
    std::cerr << "kept each map's site.db, rooms.png and CLI logs under " << work.string() << "\n";
  } else if (work_flag.empty()) {
    fs::remove_all(work, ec);
  }

  const auto summaries = Summarise(rows, runs);
  std::set<std::string> versions;
  for (const Run& r : runs) {
    if (!r.version.empty()) versions.insert(r.version);
  }
  PrintMarkdown(std::cout, rows, runs, summaries, cli, versions, data, jobs, listing.missing);
  std::cout << "\n" << runs.size() << " preprocess runs in " << Fixed(total_s, 1) << " s wall.\n";

  const auto failures = CheckFailures(rows, runs, summaries, thresholds);
  int failed_rows = 0;
  for (const Row& row : rows) failed_rows += RowError(row, runs).empty() || row.expect_fail ? 0 : 1;

  if (!out_dir.empty()) {
    nlohmann::json meta = {
        {"cli", cli},
        {"bundle_versions", versions},
        {"data_dir", data.string()},
        {"jobs", jobs},
        {"sets_flag", sets_flag},
        {"methods_flag", methods_flag},
        {"maps_flag", maps_flag},
        {"expect_fail_flag", expect_fail_flag},
        {"missing_data", listing.missing},
        {"total_wall_s", total_s},
        {"check", {{"enabled", check}, {"passed", failures.empty()}, {"failures", failures}}}};
    if (auto s = WriteOutputs(out_dir, rows, runs, summaries, meta); !s) {
      std::cerr << "error: " << s.error().message << "\n";
      return kExitUsage;
    }
  }
  if (check) {
    if (!failures.empty()) {
      std::cout << "\n## Check FAILED\n\n";
      for (const auto& f : failures) {
        std::cout << "- " << f << "\n";
        std::cerr << "check failed: " << f << "\n";
      }
      return kExitFailed;
    }
    int expected = 0;
    for (const Row& row : rows) expected += row.expect_fail ? 1 : 0;
    std::cout << "\nCheck passed: every map ran"
              << (expected > 0 ? " (but the " + std::to_string(expected) +
                                     " --expect-fail row(s), which failed as expected)"
                               : "")
              << ", every room has a node"
              << (thresholds.min_recall || thresholds.min_precision ||
                          thresholds.min_worst_precision
                      ? " and the thresholds hold"
                      : "")
              << ".\n";
  }
  if (failed_rows > 0) {
    std::cerr << failed_rows << " map row(s) failed\n";
    return kExitFailed;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {  // Filesystem errors while listing, cv::Exception, ...
    std::cerr << "error: " << e.what() << "\n";
    return kExitUsage;
  }
}
