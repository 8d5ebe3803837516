// The other processes of the review concurrency tests: a `reasonnavi reason` writer on the
// bundle, the audit as a process of its own reads it, and the page's reads; shared by
// concurrency_test.cpp and soak_test.cpp.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>

#include "running_server.hpp"

namespace reasonnavi::testing {

namespace fs = std::filesystem;

struct CommandRun {
  int exit_code = -1;
  std::string output;
};

// Runs a shell command to completion; its stdout (stderr joins it).
inline CommandRun RunCommand(const std::string& command) {
  CommandRun run;
  std::FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return run;
  std::array<char, 4096> buffer{};
  std::size_t got = 0;
  while ((got = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
    run.output.append(buffer.data(), got);
  }
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

inline std::string Quote(const fs::path& path) { return "'" + path.string() + "'"; }

// `reasonnavi reason` with builtin:prior: a real writer process (goals, calls, decisions).
inline CommandRun RunReasonWriter(const fs::path& bundle) {
  return RunCommand(std::string("'") + REASONNAVI_CLI_BINARY + "' reason " + Quote(bundle) +
                    " --map ground --goal bed --goal sofa --goal sink --goal tv --goal chair"
                    " --model builtin:prior --jobs 4 --refresh --quiet");
}

// The audit's new values as a process of its own reads them.
inline std::set<std::string> AuditFromAnotherProcess(const fs::path& bundle) {
  const CommandRun run =
      RunCommand(std::string("'") + REASONNAVI_REVIEW_FIXTURE + "' --audit " + Quote(bundle));
  EXPECT_EQ(run.exit_code, 0) << run.output;
  std::set<std::string> values;
  std::istringstream lines(run.output);
  for (std::string line; std::getline(lines, line);) values.insert(line);
  return values;
}

// The page's reads: each request opens and closes its own connection to the bundle.
inline void ReadThePage(const RunningServer& server) {
  auto client = server.Client();
  for (const char* path :
       {"/api/status", "/api/maps", "/api/maps/1", "/api/maps/1/goals", "/api/maps/1/audit"}) {
    auto r = client.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 200) << path << ": " << r->body;
  }
}

}  // namespace reasonnavi::testing
