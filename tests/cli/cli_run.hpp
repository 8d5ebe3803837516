// Running the built `reasonnavi` binary from a test: exit code and combined output, small file
// helpers, and the generated house that the tests of eval, navigate and replay run on.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace reasonnavi::testing {

struct CliResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr.
};

// Runs `reasonnavi <args>` (args already shell-quoted) with `dir` holding the log.
inline CliResult RunReasonnavi(const std::string& args, const std::filesystem::path& dir) {
  const std::filesystem::path log = dir / "cli.log";
  const std::string command =
      std::string("'") + REASONNAVI_CLI_BINARY + "' " + args + " > '" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  CliResult run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  run.output = text.str();
  return run;
}

inline std::string Quote(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A CSV file as rows of fields (no quoting: the eval CSVs replace commas in text fields).
inline std::vector<std::vector<std::string>> ReadCsv(const std::filesystem::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream s(line);
    std::string f;
    while (std::getline(s, f, ',')) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  return rows;
}

// One row of eval's episodes.csv: the columns the CLI tests read.
struct EpisodeRow {
  std::string goal;
  bool success = false;
  std::string waypoint_x, waypoint_y;
  std::string error;
};

inline std::vector<EpisodeRow> ReadEpisodes(const std::filesystem::path& out) {
  const auto rows = ReadCsv(out / "episodes.csv");
  std::vector<EpisodeRow> episodes;
  if (rows.empty()) return episodes;
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < rows[0].size(); ++i) col[rows[0][i]] = i;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const auto& f = rows[r];
    auto at = [&](const char* name) { return col.at(name) < f.size() ? f[col.at(name)] : ""; };
    episodes.push_back({.goal = at("goal"),
                        .success = at("success") == "1",
                        .waypoint_x = at("waypoint_x"),
                        .waypoint_y = at("waypoint_y"),
                        .error = at("error")});
  }
  return episodes;
}

// A 3-room generated house in dir/house (scene name "house").
inline std::filesystem::path MakeHouse(const std::filesystem::path& dir) {
  std::filesystem::path scene = dir / "house";
  const CliResult run = RunReasonnavi("scene generate --seed 3 --rooms 3 -o " + Quote(scene), dir);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  return scene;
}

// preprocess of the house's plan.dxf into `db`, map named `map_name`.
inline void PreprocessHouse(const std::filesystem::path& scene, const std::filesystem::path& db,
                            const std::string& map_name) {
  const CliResult run = RunReasonnavi("preprocess " + Quote(scene / "plan.dxf") + " --map-name " +
                                          map_name + " -o " + Quote(db) + " -q",
                                      scene.parent_path());
  ASSERT_EQ(run.exit_code, 0) << run.output;
}

}  // namespace reasonnavi::testing
