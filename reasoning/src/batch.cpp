// The batch runner: a pool of workers over goals, stored decision by decision.
#include "reasonnavi/reasoning/batch.hpp"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

namespace reasonnavi::reasoning {

Status Validate(const BatchConfig& config) {
  if (config.jobs < 1 || config.jobs > 64) {
    return MakeError(ErrorCode::kInvalidArgument, "jobs must be in 1..64, got ", config.jobs);
  }
  return Validate(config.reason);
}

Result<BatchReport> ReasonBatch(const std::vector<GoalSpec>& goals, const SiteMap& site,
                                std::string_view map_hash, const BatchConfig& config,
                                MllmClient& client, DecisionStore& store, Progress* progress) {
  RN_RETURN_IF_ERROR(Validate(config));
  BatchReport report;
  report.goals = static_cast<int>(goals.size());
  std::mutex mutex;
  std::optional<Error> fatal;
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (;;) {
      {
        std::lock_guard lock(mutex);
        if (fatal) return;
      }
      const std::size_t i = next.fetch_add(1);
      if (i >= goals.size()) return;
      const GoalSpec& goal = goals[i];
      const std::string key = DecisionKey(goal, config.reason, map_hash);
      if (!config.reason.refresh) {
        auto has = store.HasDecision(key);
        if (!has) {
          std::lock_guard lock(mutex);
          fatal = has.error();
          return;
        }
        if (*has) {
          std::lock_guard lock(mutex);
          ++report.cached;
          if (progress) progress->Advance();
          continue;
        }
      }
      auto decision = Decide(goal, site, map_hash, config.reason, client, &store);
      if (!decision) {
        std::lock_guard lock(mutex);
        fatal = WithContext(decision.error(), "goal '" + GoalLabel(goal) + "'");
        return;
      }
      Status saved = store.SaveDecision(*decision);
      std::lock_guard lock(mutex);
      if (!saved) {
        fatal = saved.error();
        return;
      }
      if (decision->ok)
        ++report.decided;
      else {
        ++report.failed;
        report.failures.push_back(decision->goal_label + ": " + decision->failure);
      }
      if (decision->agreed) ++report.agreed;
      if (decision->discriminator_used) ++report.discriminator_used;
      for (const CallRecord& c : decision->calls) {
        ++report.calls;
        if (c.from_cache) ++report.cached_calls;
        report.tokens_in += c.tokens_in;
        report.tokens_out += c.tokens_out;
      }
      if (progress) {
        progress->SetDetail(std::to_string(report.failed) + " failed, " +
                            std::to_string(report.cached) + " cached");
        progress->Advance();
      }
    }
  };
  const int jobs = std::min<int>(config.jobs, std::max<int>(1, static_cast<int>(goals.size())));
  std::vector<std::thread> threads;
  for (int j = 0; j < jobs; ++j) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (progress) progress->Finish();
  if (fatal) return *fatal;
  return report;
}

Result<std::vector<GoalSpec>> LoadGoalsFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return MakeError(ErrorCode::kNotFound, "goals file ", path, " cannot be read");
  std::vector<GoalSpec> goals;
  std::string line;
  int number = 0;
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  auto trim = [](std::string s) {
    const auto a = s.find_first_not_of(" \t\r");
    if (a == std::string::npos) return std::string();
    const auto b = s.find_last_not_of(" \t\r");
    return s.substr(a, b - a + 1);
  };
  while (std::getline(in, line)) {
    ++number;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(number);
    if (line.rfind("text:", 0) == 0) {
      GoalSpec g{.kind = GoalKind::kText, .text = trim(line.substr(5))};
      if (g.text.empty()) return MakeError(ErrorCode::kInvalidArgument, where, ": empty text goal");
      goals.push_back(std::move(g));
    } else if (line.rfind("image:", 0) == 0) {
      std::string rest = trim(line.substr(6));
      std::string category;
      if (auto space = rest.find(' '); space != std::string::npos) {
        category = trim(rest.substr(space + 1));
        rest = rest.substr(0, space);
      }
      std::filesystem::path image = rest;
      if (image.is_relative()) image = dir / image;
      std::ifstream file(image, std::ios::binary);
      if (!file) {
        return MakeError(ErrorCode::kNotFound, where, ": goal image ", image.string(),
                         " cannot be read");
      }
      GoalSpec g{.kind = GoalKind::kImage, .category = category};
      g.image_png.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
      if (g.image_png.size() < 8) {
        return MakeError(ErrorCode::kInvalidArgument, where, ": goal image ", image.string(),
                         " is empty or truncated");
      }
      goals.push_back(std::move(g));
    } else {
      goals.push_back(GoalSpec{.kind = GoalKind::kObject, .category = line});
    }
  }
  return goals;
}

}  // namespace reasonnavi::reasoning
