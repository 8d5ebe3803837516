// reasonnavi/reasoning/bundle_store.hpp
//
// The decision cache in the site bundle: reasoning's DecisionStore over cache's GoalStore,
// CallLog and DecisionLog.
// One SQLite connection guarded by a mutex (batch workers share it); each decision is written
// with its goal and every call in one transaction, so a killed batch leaves no half decision.
//
// Example:
//   RN_ASSIGN_OR_RETURN(auto store, BundleDecisionStore::Open("site.db", "ground"));
//   RN_ASSIGN_OR_RETURN(BatchReport r, ReasonBatch(goals, store->site(), store->map_hash(), ...));
#pragma once

#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/site.hpp"
#include "reasonnavi/reasoning/batch.hpp"

namespace reasonnavi::reasoning {

class BundleDecisionStore final : public DecisionStore {
 public:
  // Opens `path` read-write and loads the map named `map_name` (empty: the only map, or an
  // error listing the names when there are several).
  // Errors: those of cache::Bundle::Open and FindMap (kNotFound, kDataLoss, ...), and
  // kInvalidArgument when `map_name` is empty but the bundle holds several maps.
  static Result<std::unique_ptr<BundleDecisionStore>> Open(const std::filesystem::path& path,
                                                           std::string_view map_name,
                                                           bool read_only = false);
  ~BundleDecisionStore() override;

  const SiteMap& site() const;
  MapId map_id() const;
  const std::string& map_hash() const;  // cache::MapSummary::content_sha256.

  // Secrets that must never be stored (api keys in use); RedactSecrets removes them.
  void AddKnownSecret(std::string secret);

  Result<std::optional<CallRecord>> FindCall(const std::string& cache_key) override;
  Result<bool> HasDecision(const std::string& decision_key) override;
  Status SaveDecision(const Decision& decision) override;

  // The integrity check of the bundle (tests, after a kill -9).
  Status IntegrityCheck();

 private:
  struct Impl;
  explicit BundleDecisionStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// One row of `reasonnavi decisions`: the latest decision per goal, human verdicts first.
struct DecisionRow {
  std::string goal;
  std::string kind;     // object, text, image
  std::string status;   // ok, failed, override, approved, rejected, stale
  int room_number = 0;  // 0: none
  std::string room_name;
  int node_number = 0;  // Number within its room; 0: none
  std::int64_t node_id = -1;
  double x = 0.0;
  double y = 0.0;
  bool has_position = false;
  std::string models;  // Reasoners joined by '+', then " judge=<judge>".
  std::string strategy;
  bool agreed = false;
  int calls = 0;
  std::int64_t tokens_in = 0;
  std::int64_t tokens_out = 0;
  std::string source;  // "override", "approved", "decision", "failed".
  std::string error;
};

// Every goal of the map with its waypoint: a human override or approval first, then the latest
// ok decision; goals with only failed decisions show the latest failure.
// Errors: as Bundle::Open, FindMap.
Result<std::vector<DecisionRow>> ListDecisionRows(const std::filesystem::path& path,
                                                  std::string_view map_name);

}  // namespace reasonnavi::reasoning
