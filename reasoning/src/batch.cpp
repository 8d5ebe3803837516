// The batch runner: a pool of workers over goals, stored decision by decision.
#include "reasonnavi/reasoning/batch.hpp"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "reasonnavi/preprocess/image_io.hpp"

namespace reasonnavi::reasoning {

Status Validate(const BatchConfig& config) {
  if (config.jobs < 1 || config.jobs > 64) {
    return MakeError(ErrorCode::kInvalidArgument, "jobs must be in 1..64, got ", config.jobs);
  }
  return Validate(config.reason);
}

namespace {

// One batch: workers take the next goal until none is left or one hits an Error.
class BatchRun {
 public:
  BatchRun(const std::vector<GoalSpec>& goals, const SiteMap& site, std::string_view map_hash,
           const BatchConfig& config, MllmClient& client, DecisionStore& store, Progress* progress)
      : goals_(goals),
        site_(site),
        map_hash_(map_hash),
        config_(config),
        client_(client),
        store_(store),
        progress_(progress) {
    report_.goals = static_cast<int>(goals.size());
  }

  Result<BatchReport> Run() {
    const int jobs = std::min<int>(config_.jobs, std::max<int>(1, static_cast<int>(goals_.size())));
    std::vector<std::thread> threads;
    threads.reserve(static_cast<std::size_t>(jobs));
    for (int j = 0; j < jobs; ++j) threads.emplace_back([this] { Work(); });
    for (auto& t : threads) t.join();
    if (progress_) progress_->Finish();
    if (fatal_) return *fatal_;
    return report_;
  }

 private:
  void Work() {
    for (;;) {
      {
        std::lock_guard lock(mutex_);
        if (fatal_) return;
      }
      const std::size_t i = next_.fetch_add(1);
      if (i >= goals_.size()) return;
      if (Status done = Process(goals_[i]); !done) {
        std::lock_guard lock(mutex_);
        fatal_ = done.error();
        return;
      }
    }
  }

  // Skips a goal with an ok decision (unless refresh), else decides and stores it.
  Status Process(const GoalSpec& goal) {
    if (!config_.reason.refresh) {
      RN_ASSIGN_OR_RETURN(const bool has,
                          store_.HasDecision(DecisionKey(goal, config_.reason, map_hash_)));
      if (has) {
        std::lock_guard lock(mutex_);
        ++report_.cached;
        if (progress_) progress_->Advance();
        return OkStatus();
      }
    }
    auto decision = Decide(goal, site_, map_hash_, config_.reason, client_, &store_);
    if (!decision) return WithContext(decision.error(), "goal '" + GoalLabel(goal) + "'");
    Status saved = store_.SaveDecision(*decision);
    std::lock_guard lock(mutex_);
    RN_RETURN_IF_ERROR(saved);
    Count(*decision);
    return OkStatus();
  }

  // Under mutex_.
  void Count(const Decision& decision) {
    if (decision.outcome == ReasonOutcome::kAnswered) {
      ++report_.decided;
    } else {
      ++report_.failed;
      report_.failures.push_back(decision.goal_label + ": " + decision.failure);
    }
    if (decision.agreed) ++report_.agreed;
    if (decision.discriminator_used) ++report_.discriminator_used;
    for (const CallRecord& c : decision.calls) {
      ++report_.calls;
      if (c.from_cache) ++report_.cached_calls;
      report_.tokens_in += c.tokens_in;
      report_.tokens_out += c.tokens_out;
    }
    if (progress_) {
      progress_->SetDetail(std::to_string(report_.failed) + " failed, " +
                           std::to_string(report_.cached) + " cached");
      progress_->Advance();
    }
  }

  const std::vector<GoalSpec>& goals_;
  const SiteMap& site_;
  std::string_view map_hash_;
  const BatchConfig& config_;
  MllmClient& client_;
  DecisionStore& store_;
  Progress* progress_;
  std::mutex mutex_;
  std::optional<Error> fatal_;  // The first Error; the other workers then stop.
  std::atomic<std::size_t> next_{0};
  BatchReport report_;
};

}  // namespace

Result<BatchReport> ReasonBatch(const std::vector<GoalSpec>& goals, const SiteMap& site,
                                std::string_view map_hash, const BatchConfig& config,
                                MllmClient& client, DecisionStore& store, Progress* progress) {
  RN_RETURN_IF_ERROR(Validate(config));
  return BatchRun(goals, site, map_hash, config, client, store, progress).Run();
}

namespace {

// A regular file of at most `max_bytes`, read whole; `what` names it in errors. A device, FIFO
// or directory (e.g. /dev/zero) is refused before any byte is read.
Result<std::string> ReadBoundedFile(const std::filesystem::path& path, std::uintmax_t max_bytes,
                                    const std::string& what) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    return MakeError(ErrorCode::kNotFound, what, " ", path.string(), " cannot be read");
  }
  if (!std::filesystem::is_regular_file(status)) {
    return MakeError(ErrorCode::kInvalidArgument, what, " ", path.string(),
                     " is not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return MakeError(ErrorCode::kNotFound, what, " ", path.string(), " cannot be read");
  std::string bytes(static_cast<std::size_t>(max_bytes) + 1, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  if (bytes.size() > max_bytes) {
    return MakeError(ErrorCode::kResourceExhausted, what, " ", path.string(), " is larger than ",
                     max_bytes, " bytes");
  }
  return bytes;
}

std::string Trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return std::string();
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

}  // namespace

Result<EncodedImage> LoadGoalImage(const std::filesystem::path& path) {
  const std::string what = "goal image";
  RN_ASSIGN_OR_RETURN(const std::string raw, ReadBoundedFile(path, kMaxGoalImageBytes, what));
  EncodedImage bytes(raw.begin(), raw.end());
  auto header = preprocess::ProbeImageHeader(bytes);
  if (!header || header->format == "other") {
    return MakeError(ErrorCode::kInvalidArgument, what, " ", path.string(),
                     " is not a PNG, JPEG, PNM or BMP image",
                     header ? std::string() : ": " + header.error().message);
  }
  if (header->width * header->height > kMaxGoalImagePixels) {
    return MakeError(ErrorCode::kResourceExhausted, what, " ", path.string(), " is ", header->width,
                     "x", header->height, " pixels, more than ", kMaxGoalImagePixels);
  }
  auto image = preprocess::DecodeImage(bytes, kMaxGoalImagePixels);
  if (!image) return WithContext(image.error(), what + " " + path.string());
  if (header->format == "png" || header->format == "jpeg") return bytes;
  // The providers take PNG or JPEG: other formats go as PNG.
  auto png = preprocess::EncodePng(*image);
  if (!png) return WithContext(png.error(), what + " " + path.string());
  return std::move(*png);
}

Result<std::vector<GoalSpec>> LoadGoalsFile(const std::string& path) {
  RN_ASSIGN_OR_RETURN(const std::string text,
                      ReadBoundedFile(path, kMaxGoalsFileBytes, "goals file"));
  std::istringstream in(text);
  std::vector<GoalSpec> goals;
  std::string line;
  int number = 0;
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  while (std::getline(in, line)) {
    ++number;
    line = Trim(line);
    if (line.empty() || line[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(number);
    if (line.rfind("text:", 0) == 0) {
      GoalSpec g{.kind = GoalKind::kText, .text = Trim(line.substr(5))};
      if (g.text.empty()) return MakeError(ErrorCode::kInvalidArgument, where, ": empty text goal");
      goals.push_back(std::move(g));
    } else if (line.rfind("image:", 0) == 0) {
      std::string rest = Trim(line.substr(6));
      std::string category;
      if (auto space = rest.find(' '); space != std::string::npos) {
        category = Trim(rest.substr(space + 1));
        rest = rest.substr(0, space);
      }
      std::filesystem::path image = rest;
      if (image.is_relative()) image = dir / image;
      GoalSpec g{.kind = GoalKind::kImage, .category = category};
      auto png = LoadGoalImage(image);
      if (!png) return WithContext(png.error(), where);
      g.image_png = std::move(*png);
      goals.push_back(std::move(g));
    } else {
      goals.push_back(GoalSpec{.kind = GoalKind::kObject, .category = line});
    }
  }
  return goals;
}

}  // namespace reasonnavi::reasoning
