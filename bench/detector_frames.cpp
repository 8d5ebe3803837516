// Training frames for a detector of the simulator's own rendered objects (issue 15): RGB views
// of procedural houses with their ground-truth boxes, for scripts/train_detector.py.
//
//   build/bench/reasonnavi_detector_frames --out DIR [--houses 24] [--frames 60] [--seed 1000]
//
// Houses use seeds seed+1 .. seed+K (5..8 rooms), disjoint from the eval benches' seeds (1..K).
// Per house, `frames` poses on navigable cells: half look at a random object from 0.6-4 m
// (yaw towards it, +-25 degrees), half are random. Each frame is the default camera's colour
// image (640x480, what Simulator::Observe gives), written as DIR/images/NNNNNN.png;
// DIR/labels.jsonl has one line per frame: {"image": ..., "boxes": [[x0, y0, x1, y1, class index,
// pixels], ...]} with the objects a perfect sim detector reports (>= 20 pixels, nearest pixel
// within 5 m); DIR/classes.txt the class names (sorted categories of all houses).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "reasonnavi/sim/episodes.hpp"
#include "reasonnavi/sim/scene_generation.hpp"
#include "reasonnavi/sim/world.hpp"

namespace fs = std::filesystem;
namespace rs = reasonnavi::sim;
using reasonnavi::Pose2;

namespace {

struct Options {
  std::string out;
  int houses = 24;
  int frames = 60;
  std::uint64_t seed = 1000;
};

// A pose looking at object `index` from a navigable cell 0.6-4 m away, or nullopt.
std::optional<Pose2> LookAt(const rs::World& world, int index, std::mt19937_64& rng) {
  const std::vector<reasonnavi::Cell> cells = world.CellsNearObject(index, 4.0, true);
  if (cells.empty()) return std::nullopt;
  const auto& poly = world.scene().objects[static_cast<std::size_t>(index)].polygon;
  double cx = 0, cy = 0;
  for (const auto& p : poly.vertices) {
    cx += p.x;
    cy += p.y;
  }
  cx /= static_cast<double>(poly.vertices.size());
  cy /= static_cast<double>(poly.vertices.size());
  for (int attempt = 0; attempt < 20; ++attempt) {
    const auto& c = cells[std::uniform_int_distribution<std::size_t>(0, cells.size() - 1)(rng)];
    const reasonnavi::Point2 p = world.frame().CellCenter(c);
    if (world.DistanceToObject(p, index) < 0.6) continue;
    const double jitter = std::uniform_real_distribution<double>(-25.0, 25.0)(rng);
    return Pose2{.x = p.x,
                 .y = p.y,
                 .yaw = std::atan2(cy - p.y, cx - p.x) + jitter * std::numbers::pi / 180.0};
  }
  return std::nullopt;
}

Pose2 RandomPose(const rs::World& world, std::mt19937_64& rng) {
  const auto& f = world.frame();
  for (;;) {
    const reasonnavi::Cell c{std::uniform_int_distribution<int>(0, f.rows - 1)(rng),
                             std::uniform_int_distribution<int>(0, f.cols - 1)(rng)};
    const reasonnavi::Point2 p = f.CellCenter(c);
    if (!world.IsNavigable(p)) continue;
    return {p.x, p.y,
            std::uniform_real_distribution<double>(-std::numbers::pi, std::numbers::pi)(rng)};
  }
}

}  // namespace

// CLI11 and the standard library may throw; an exception that escapes ends the run.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  Options o;
  CLI::App app{"Training frames of the simulator's rendered objects (scripts/train_detector.py)"};
  app.add_option("--out", o.out, "Output folder")->required();
  app.add_option("--houses", o.houses, "Procedural houses")->check(CLI::PositiveNumber);
  app.add_option("--frames", o.frames, "Frames per house")->check(CLI::PositiveNumber);
  app.add_option("--seed", o.seed, "House seeds are seed+1 .. seed+houses");
  CLI11_PARSE(app, argc, argv);
  rs::SimConfig config;
  config.detector = {.miss_rate = 0, .false_positive_rate = 0, .confusion_rate = 0};
  std::vector<rs::World> worlds;
  std::set<std::string> names;
  for (int h = 0; h < o.houses; ++h) {
    const std::uint64_t seed = o.seed + 1 + static_cast<std::uint64_t>(h);
    auto house = rs::GenerateHouse({.random_seed = seed, .rooms = 5 + static_cast<int>(seed % 4)});
    if (!house)
      return std::fprintf(stderr, "house %llu: %s\n", static_cast<unsigned long long>(seed),
                          house.error().message.c_str()),
             1;
    auto world = rs::World::Build(house->scene, config);
    if (!world) return std::fprintf(stderr, "%s\n", world.error().message.c_str()), 1;
    for (const auto& obj : house->scene.objects) names.insert(obj.category);
    worlds.push_back(std::move(*world));
  }
  const std::vector<std::string> classes(names.begin(), names.end());
  fs::create_directories(fs::path(o.out) / "images");
  std::ofstream(fs::path(o.out) / "classes.txt") << [&] {
    std::string s;
    for (const auto& c : classes) s += c + "\n";
    return s;
  }();
  std::ofstream labels(fs::path(o.out) / "labels.jsonl");
  std::mt19937_64 rng(o.seed);
  int written = 0;
  for (const rs::World& world : worlds) {
    const int objects = static_cast<int>(world.scene().objects.size());
    for (int i = 0; i < o.frames; ++i) {
      std::optional<Pose2> pose;
      if (i % 2 == 0 && objects > 0) {
        pose = LookAt(world, std::uniform_int_distribution<int>(0, objects - 1)(rng), rng);
      }
      if (!pose) pose = RandomPose(world, rng);
      const rs::RenderedFrame f = world.Render(*pose, world.config().camera, true);
      nlohmann::json boxes = nlohmann::json::array();
      for (const reasonnavi::Detection& d : world.Detect(f, 0)) {
        const auto k =
            std::lower_bound(classes.begin(), classes.end(), d.category) - classes.begin();
        const auto pixels = std::count(d.mask.begin(), d.mask.end(), 1);
        boxes.push_back({d.x0, d.y0, d.x1, d.y1, k, pixels});
      }
      char name[32];
      std::snprintf(name, sizeof name, "%06d.png", written++);
      cv::Mat rgb(f.rgb.height, f.rgb.width, CV_8UC3,
                  const_cast<std::uint8_t*>(f.rgb.pixels.data()));
      cv::Mat bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      cv::imwrite((fs::path(o.out) / "images" / name).string(), bgr);
      labels << nlohmann::json{{"image", std::string("images/") + name}, {"boxes", boxes}}.dump()
             << "\n";
    }
  }
  std::printf("%d frames, %zu classes in %s\n", written, classes.size(), o.out.c_str());
  return 0;
}
