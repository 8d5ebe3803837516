// Exactness of the grid shortest path against every Moving AI map and scenario in
// ../shared/data/movingai (both scenario generations), plus small hand-made grids.
#include "reasonnavi/sim/shortest_path.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "test_data.hpp"

namespace reasonnavi::sim {
namespace {

GridGraph FromStrings(const std::vector<std::string>& rows) {
  std::vector<std::uint8_t> cells;
  for (const auto& r : rows) {
    for (char ch : r) cells.push_back(ch == '.' ? 1 : 0);
  }
  return GridGraph(static_cast<int>(rows.size()), static_cast<int>(rows[0].size()), cells);
}

TEST(ShortestPath, DiagonalCostsSqrt2AndCornersCannotBeCut) {
  const GridGraph open = FromStrings({"...", "...", "..."});
  ShortestPathSolver solver(open);
  EXPECT_NEAR(*solver.Distance({0, 0}, {2, 2}), 2 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(*solver.Distance({0, 0}, {0, 2}), 2.0, 1e-12);
  // A wall cell at (0,1): the diagonal (0,0)->(1,1) would cut its corner.
  const GridGraph corner = FromStrings({".@.", "...", "..."});
  ShortestPathSolver s2(corner);
  EXPECT_NEAR(*s2.Distance({0, 0}, {1, 1}), 2.0, 1e-12);
  EXPECT_NEAR(*s2.Distance({0, 0}, {0, 2}), 4.0, 1e-12);
}

TEST(ShortestPath, UnreachableAndBlockedReturnNullopt) {
  const GridGraph g = FromStrings({".@.", ".@.", ".@."});
  ShortestPathSolver solver(g);
  EXPECT_FALSE(solver.Distance({0, 0}, {0, 2}).has_value());
  EXPECT_FALSE(solver.Distance({0, 1}, {0, 0}).has_value());
  EXPECT_EQ(*solver.Distance({1, 0}, {1, 0}), 0.0);
}

TEST(ShortestPath, FieldAgreesWithAStarAndPathIsConnected) {
  const GridGraph g = FromStrings({"........", ".@@@@@..", ".....@..", "@@@..@..", "........"});
  ShortestPathSolver solver(g);
  const DistanceField field = solver.Field({Cell{4, 0}});
  for (int r = 0; r < g.rows(); ++r) {
    for (int c = 0; c < g.cols(); ++c) {
      const auto d = solver.Distance({r, c}, {4, 0});
      if (!g.passable(Cell{r, c})) continue;
      ASSERT_TRUE(d.has_value());
      EXPECT_NEAR(field.at({r, c}), *d, 1e-9) << r << "," << c;
    }
  }
  const auto path = solver.Path({0, 7}, {4, 0});
  ASSERT_FALSE(path.empty());
  double len = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const int dr = std::abs(path[i].row - path[i - 1].row);
    const int dc = std::abs(path[i].col - path[i - 1].col);
    ASSERT_LE(dr, 1);
    ASSERT_LE(dc, 1);
    len += (dr + dc == 2) ? std::sqrt(2.0) : 1.0;
  }
  EXPECT_NEAR(len, *solver.Distance({0, 7}, {4, 0}), 1e-9);
  const auto down = DescendField(g, field, {0, 7});
  EXPECT_EQ(down.back(), (Cell{4, 0}));
}

TEST(MovingAi, LoaderRejectsTruncatedMap) {
  const auto dir = testing::ScratchDir("map");
  {
    std::ofstream f(dir / "bad.map");
    f << "type octile\nheight 3\nwidth 3\nmap\n...\n..\n";
  }
  const auto r = LoadMovingAiMap(dir / "bad.map");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("bad.map"), std::string::npos);
  EXPECT_EQ(LoadMovingAiMap(dir / "missing.map").error().code, ErrorCode::kNotFound);
}

// Every problem of every .scen file (hog2 and current-release generations), one test per file
// so that ctest can run them in parallel; A* per problem on 2 threads.
std::vector<std::string> ScenarioFiles() {
  std::vector<std::string> out;
  const auto root = testing::SharedDataDir() / "movingai";
  std::error_code ec;
  if (!std::filesystem::is_directory(root, ec)) return {"(missing)"};
  for (const auto& e : std::filesystem::recursive_directory_iterator(root, ec)) {
    if (e.path().string().ends_with(".map.scen")) {
      out.push_back(std::filesystem::relative(e.path(), root).generic_string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

class MovingAiScenario : public ::testing::TestWithParam<std::string> {};

TEST(MovingAi, AllFifteenScenarioFilesArePresent) {
  RN_REQUIRE_SHARED_DATA("movingai");
  EXPECT_EQ(ScenarioFiles().size(), 15u);
}

TEST_P(MovingAiScenario, ReproducesEveryOptimalLength) {
  RN_REQUIRE_SHARED_DATA("movingai");
  const auto root = testing::SharedDataDir() / "movingai";
  const auto scen = root / GetParam();
  // x.map.scen -> x.map; current_release/ ships only the maps that differ from hog2's
  // (the others are byte-identical copies, README.md), so fall back to the same name.
  auto map_path = scen.parent_path() / scen.stem();
  if (!std::filesystem::exists(map_path)) {
    for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
      if (e.path().filename() == scen.stem()) map_path = e.path();
    }
  }
  const auto map = LoadMovingAiMap(map_path);
  ASSERT_TRUE(map.has_value()) << map.error().message;
  const auto problems = LoadMovingAiScenario(scen);
  ASSERT_TRUE(problems.has_value()) << problems.error().message;
  ASSERT_FALSE(problems->empty());
  std::atomic<std::size_t> next{0};
  std::atomic<int> mismatches{0};
  std::mutex log_mutex;
  std::string first_mismatch;
  auto work = [&] {
    ShortestPathSolver solver(map->graph);
    for (std::size_t i = next++; i < problems->size(); i = next++) {
      const auto& p = (*problems)[i];
      const auto d = solver.Distance({p.start_y, p.start_x}, {p.goal_y, p.goal_x});
      const double got = d.value_or(-1.0);
      if (std::abs(got - p.optimal_length) > 1e-5 * std::max(1.0, p.optimal_length)) {
        if (mismatches++ == 0) {
          std::lock_guard lock(log_mutex);
          first_mismatch = "problem " + std::to_string(i) + ": got " + std::to_string(got) +
                           " expected " + std::to_string(p.optimal_length);
        }
      }
    }
  };
  std::thread t1(work), t2(work);
  t1.join();
  t2.join();
  EXPECT_EQ(mismatches.load(), 0) << scen << ": " << first_mismatch;
}

INSTANTIATE_TEST_SUITE_P(AllFiles, MovingAiScenario, ::testing::ValuesIn(ScenarioFiles()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string n = info.param;
                           for (char& ch : n) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return n;
                         });

}  // namespace
}  // namespace reasonnavi::sim
