// ObjectNav figures of the reasonnavi agent in the evaluation world (sim) on scenes built in
// code, until generated houses / furnished real maps are available to the CLI: the reference
// benchmark house and the two-room flat of tests/fakes, with seeded furniture and annotated
// rooms. Runs sim::RunEvaluation with the `reasonnavi` factory (oracle, noisy:P) and the
// oracle-path reference agent on the same episodes, and prints SR / SPL per configuration.
//
//   build-executor/bench/reasonnavi_bench_executor_eval [episodes] [miss fp] [out_dir]
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "grid_world.hpp"
#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/reference_agents.hpp"
#include "reasonnavi_agent.hpp"

namespace {

using namespace reasonnavi;

Polygon2 Rect(double x0, double y0, double x1, double y1) {
  return {.vertices = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}};
}

sim::Scene HouseScene(std::uint64_t seed) {
  sim::Scene s;
  s.name = "bench_house_" + std::to_string(seed);
  s.walls = testing::HouseGrid();
  const char* types[6] = {"living", "kitchen", "bathroom", "bedroom", "office", "bedroom"};
  const double xs[4] = {0.1, 6.65, 13.35, 19.9};
  const double ys[3] = {0.1, 7.5, 14.9};
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 3; ++i) {
      const int k = j * 3 + i;
      s.rooms.push_back({.name = std::string(types[k]) + " " + std::to_string(k + 1), .type = types[k],
                         .polygon = Rect(xs[i], ys[j], xs[i + 1], ys[j + 1])});
    }
  }
  // Per room type, the objects that belong there; placed at seeded spots away from doors.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<std::vector<std::pair<std::string, std::pair<double, double>>>> furniture = {
      {{"couch", {2.0, 0.9}}, {"tv", {1.2, 0.4}}, {"potted plant", {0.5, 0.5}}, {"chair", {0.6, 0.6}}},
      {{"chair", {0.6, 0.6}}, {"table", {1.4, 0.9}}},
      {{"toilet", {0.5, 0.7}}},
      {{"bed", {1.6, 2.0}}, {"chair", {0.6, 0.6}}},
      {{"chair", {0.6, 0.6}}, {"desk", {1.2, 0.7}}, {"potted plant", {0.5, 0.5}}},
      {{"bed", {1.6, 2.0}}, {"tv", {1.2, 0.4}}}};
  int id = 0;
  for (int k = 0; k < 6; ++k) {
    const Box2 room = BoundingBox(s.rooms[static_cast<std::size_t>(k)].polygon);
    int placed = 0;
    for (const auto& [cat, size] : furniture[static_cast<std::size_t>(k)]) {
      for (int attempt = 0; attempt < 50; ++attempt) {
        const double w = size.first, h = size.second;
        const double x0 = room.min.x + 0.6 + u(rng) * (room.max.x - room.min.x - 1.2 - w);
        const double y0 = room.min.y + 0.6 + u(rng) * (room.max.y - room.min.y - 1.2 - h);
        const Box2 b{{x0, y0}, {x0 + w, y0 + h}};
        bool clash = false;
        for (const sim::SceneObject& o : s.objects) {
          const Box2 ob = BoundingBox(o.polygon);
          if (b.min.x < ob.max.x + 0.8 && b.max.x > ob.min.x - 0.8 && b.min.y < ob.max.y + 0.8 &&
              b.max.y > ob.min.y - 0.8) clash = true;
        }
        if (clash) continue;
        const double height = cat == "bed" ? 0.6 : cat == "table" || cat == "desk" ? 0.75 : cat == "tv" ? 1.1 : 0.9;
        s.objects.push_back({.id = cat + "_" + std::to_string(id++), .category = cat,
                             .polygon = Rect(b.min.x, b.min.y, b.max.x, b.max.y), .height_m = height});
        ++placed;
        break;
      }
    }
    (void)placed;
  }
  return s;
}

void Print(const char* label, const sim::EvalResults& r) {
  std::printf("%-28s episodes %3d  SR %.3f  SPL %.3f  SoftSPL %.3f  DTG %.2f  steps %.0f  collisions %.1f\n",
              label, r.summary.episodes, r.summary.success_rate, r.summary.spl, r.summary.soft_spl,
              r.summary.dtg_m, r.summary.mean_steps, r.summary.mean_collisions);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const int episodes = argc > 1 ? std::atoi(argv[1]) : 40;
  const double miss = argc > 2 ? std::atof(argv[2]) : 0.0;
  const double fp = argc > 3 ? std::atof(argv[3]) : 0.0;
  const std::string out = argc > 4 ? argv[4] : "";
  std::vector<sim::Scene> scenes;
  for (std::uint64_t s = 1; s <= 4; ++s) scenes.push_back(HouseScene(s));
  sim::EvalConfig cfg;
  cfg.episodes = episodes;
  cfg.jobs = 2;
  cfg.episode.categories = {"bed", "chair", "couch", "toilet", "tv", "potted plant"};
  cfg.sim.detector.miss_rate = miss;
  cfg.sim.detector.false_positive_rate = fp;
  cfg.sim.detector.confusion_rate = 0.0;
  std::printf("detector miss %.2f fp %.2f\n", miss, fp);

  auto oracle_path = sim::RunEvaluation(scenes, cfg, [](const sim::EpisodeContext& c) -> Result<std::unique_ptr<Agent>> {
    return sim::MakeOraclePathAgent(c);
  });
  if (!oracle_path) {
    std::fprintf(stderr, "oracle-path: %s\n", ToString(oracle_path.error()).c_str());
    return 1;
  }
  Print("oracle-path", *oracle_path);
  const std::vector<std::string> specs = argc > 5 ? std::vector<std::string>(argv + 5, argv + argc)
                                                  : std::vector<std::string>{"oracle"};
  for (const std::string& spec : specs) {
    cli::ReasonnaviAgentOptions opts;
    opts.reasoner = *cli::ParseReasonerSpec(spec);
    auto factory = cli::MakeReasonnaviFactory(opts);
    if (!factory) return 1;
    auto res = sim::RunEvaluation(scenes, cfg, *factory);
    if (!res) {
      std::fprintf(stderr, "%s: %s\n", spec.c_str(), ToString(res.error()).c_str());
      return 1;
    }
    Print(("reasonnavi " + spec).c_str(), *res);
    if (spec == "oracle") {
      double ratio = oracle_path->summary.spl > 0 ? res->summary.spl / oracle_path->summary.spl : 0.0;
      std::printf("SPL ratio reasonnavi/oracle-path: %.3f\n", ratio);
      for (std::size_t i = 0; i < res->episodes.size(); ++i) {
        const auto& e = res->episodes[i];
        if (!e.success) {
          std::printf("  fail %-26s goal %-13s steps %3d dtg %.2f stop %d err '%s'\n", e.episode_id.c_str(),
                      e.goal_category.c_str(), e.steps, e.dtg_m, e.stop_called ? 1 : 0, e.agent_error.c_str());
        }
      }
      if (!out.empty() && out != "-") {
        (void)sim::WriteEvalOutputs(*res, scenes, cfg, out);
      }
    }
  }
  return 0;
}
