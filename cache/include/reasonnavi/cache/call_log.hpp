// reasonnavi/cache/call_log.hpp
//
// The call log in a site bundle: every MLLM request/response, keyed by a cache key (a SHA-256
// hex over canonical JSON that the reasoning module computes). Secrets are scrubbed on the way
// in (RedactSecrets over the endpoint, request, response and error, with the values of the
// usual API-key environment variables). FindCall returns only answered calls: errors are never
// served from cache.
//
// Example:
//   CallLog calls(bundle);
//   RN_ASSIGN_OR_RETURN(std::optional<CallRecord> hit, calls.FindCall(key));
//   if (!hit) { /* call the MLLM, then */ calls.RecordCall(call); }
#pragma once

#include <optional>
#include <string_view>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/call_record.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::cache {

// Borrows the Bundle (which must outlive it); not thread-safe. Common errors:
// kPermissionDenied (read-only bundle), kUnavailable (busy past the timeout).
class CallLog {
 public:
  explicit CallLog(Bundle& bundle);

  // Stores one call (failed ones too, for the record); `id` and `created_utc` are ignored.
  // Errors: kInvalidArgument (empty key).
  Result<CallId> RecordCall(const CallRecord& call);
  // The latest answered call with this key, or nullopt. One indexed lookup on a prepared
  // statement. Errors: kDataLoss (a stored finish or outcome name this code does not know).
  Result<std::optional<CallRecord>> FindCall(std::string_view cache_key) const;
  // Errors: kNotFound, kDataLoss (as FindCall).
  Result<CallRecord> GetCall(CallId id) const;

 private:
  detail::BundleState* state_;
};

}  // namespace reasonnavi::cache
