// reasonnavi/cache/goal_store.hpp
//
// Goals in a site bundle: what was asked on a map (an object category, free text, or an image
// identified by its SHA-256). The kind is core's GoalKind, stored as its GoalKindName text.
// Decisions and overrides hang off goals.
//
// Example:
//   GoalStore goals(bundle);
//   RN_ASSIGN_OR_RETURN(GoalId goal, goals.PutGoal({.map = map, .kind = GoalKind::kObject,
//                                                   .text = "bed"}));
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/core/goal_kind.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/image.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::cache {

struct Goal {
  GoalId id;  // Set by the store.
  MapId map;
  GoalKind kind = GoalKind::kObject;
  std::string text;          // Category ("bed") or description; may be empty for image goals.
  std::string image_sha256;  // Image goals: hex SHA-256 of `image` (filled in if empty).
  EncodedImage image;        // Image goals: the goal image as sent.
  std::string created_utc;   // Set by the store (ISO 8601 UTC).

  bool operator==(const Goal&) const = default;
};

// The goals of one Bundle, which it borrows: the Bundle must outlive it (moving the Bundle is
// fine). Not thread-safe. Writes are BEGIN IMMEDIATE transactions with the bundle's busy
// timeout. Common errors: kPermissionDenied (read-only bundle), kUnavailable (busy past the
// timeout), kNotFound (an id that does not exist, named in the message).
class GoalStore {
 public:
  explicit GoalStore(Bundle& bundle);

  // Idempotent: the same (map, kind, text, image sha256) returns the existing id.
  // Errors: kInvalidArgument (image goal without image, sha256 mismatch, empty text),
  // kNotFound (map).
  Result<GoalId> PutGoal(const Goal& goal);
  Result<Goal> GetGoal(GoalId id) const;  // Errors: kNotFound, kDataLoss (unknown kind).
  // The goal with exactly these key fields (an image goal's `text` is its category hint).
  // Errors: store errors.
  Result<std::optional<GoalId>> FindGoal(MapId map, GoalKind kind, std::string_view text,
                                         std::string_view image_sha256 = "") const;
  // The image goals of `map` whose image has this hex SHA-256, whatever their category hint,
  // newest first: an image goal is identified by its image. Errors: store errors.
  Result<std::vector<GoalId>> FindImageGoals(MapId map, std::string_view image_sha256) const;
  Result<std::vector<Goal>> ListGoals(MapId map) const;  // Ordered by id; images included.

 private:
  detail::BundleState* state_;
};

}  // namespace reasonnavi::cache
