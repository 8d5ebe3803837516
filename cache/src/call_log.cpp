#include "reasonnavi/cache/call_log.hpp"

#include <sqlite3.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "bundle_state.hpp"
#include "reasonnavi/cache/redact.hpp"
#include "sqlite_db.hpp"
#include "store_common.hpp"

namespace reasonnavi::cache {
namespace {

using sql::CachedStatement;
using sql::Connection;
using sql::Statement;
using sql::Transaction;

constexpr FinishReason kFinishReasons[] = {FinishReason::kStop, FinishReason::kLength,
                                           FinishReason::kContentFilter, FinishReason::kRefusal,
                                           FinishReason::kOther};
constexpr CallOutcome kCallOutcomes[] = {CallOutcome::kAnswered, CallOutcome::kBudgetExhausted,
                                         CallOutcome::kRefused, CallOutcome::kEmpty,
                                         CallOutcome::kError};

// Values of API-key environment variables, scrubbed from every stored call as a safety net.
std::vector<std::string> EnvironmentSecrets() {
  std::vector<std::string> secrets;
  for (const char* name : {"OPENAI_API_KEY", "ANTHROPIC_API_KEY", "GEMINI_API_KEY",
                           "GOOGLE_API_KEY", "OLLAMA_API_KEY", "REASONNAVI_API_KEY"}) {
    const char* value = std::getenv(name);
    if (value != nullptr && std::string_view(value).size() >= 8) secrets.emplace_back(value);
  }
  return secrets;
}

constexpr const char* kCallColumns =
    "id, cache_key, provider, api, endpoint, model_requested, model_reported, request_json, "
    "response_body, http_status, latency_ms, attempts, tokens_in, tokens_out, tokens_reasoning, "
    "finish_reason, finish_raw, request_id, answer_text, reasoning_text, outcome, error, "
    "from_cache, created_utc";

Result<CallRecord> ReadCall(const Statement& stmt) {
  CallRecord call;
  call.id = CallId{stmt.Int(0)};
  call.cache_key = stmt.Text(1);
  call.provider = stmt.Text(2);
  call.api = stmt.Text(3);
  call.endpoint = stmt.Text(4);
  call.model_requested = stmt.Text(5);
  call.model_reported = stmt.Text(6);
  call.request_json = stmt.Text(7);
  call.response_body = stmt.Text(8);
  call.http_status = static_cast<int>(stmt.Int(9));
  call.latency_ms = stmt.Int(10);
  call.attempts = static_cast<int>(stmt.Int(11));
  call.tokens_in = stmt.Int(12);
  call.tokens_out = stmt.Int(13);
  call.tokens_reasoning = stmt.Int(14);
  const std::optional<FinishReason> finish = ParseFinishReason(stmt.Text(15));
  if (!finish) {
    return MakeError(ErrorCode::kDataLoss, "calls.finish_reason of call ", call.id.value,
                     ": unknown value '", stmt.Text(15), "'");
  }
  call.finish = *finish;
  call.finish_raw = stmt.Text(16);
  call.request_id = stmt.Text(17);
  call.text = stmt.Text(18);
  call.reasoning_text = stmt.Text(19);
  const std::optional<CallOutcome> outcome = ParseCallOutcome(stmt.Text(20));
  if (!outcome) {
    return MakeError(ErrorCode::kDataLoss, "calls.outcome of call ", call.id.value,
                     ": unknown value '", stmt.Text(20), "'");
  }
  call.outcome = *outcome;
  call.error = stmt.Text(21);
  call.from_cache = stmt.Int(22) != 0;
  call.created_utc = stmt.Text(23);
  return call;
}

}  // namespace

std::string_view FinishReasonName(FinishReason finish) {
  switch (finish) {
    case FinishReason::kStop:
      return "stop";
    case FinishReason::kLength:
      return "length";
    case FinishReason::kContentFilter:
      return "content_filter";
    case FinishReason::kRefusal:
      return "refusal";
    case FinishReason::kOther:
      return "other";
  }
  return "other";
}

std::optional<FinishReason> ParseFinishReason(std::string_view name) {
  for (FinishReason finish : kFinishReasons) {
    if (FinishReasonName(finish) == name) return finish;
  }
  return std::nullopt;
}

std::string_view CallOutcomeName(CallOutcome outcome) {
  switch (outcome) {
    case CallOutcome::kAnswered:
      return "answered";
    case CallOutcome::kBudgetExhausted:
      return "budget_exhausted";
    case CallOutcome::kRefused:
      return "refused";
    case CallOutcome::kEmpty:
      return "empty";
    case CallOutcome::kError:
      return "error";
  }
  return "error";
}

std::optional<CallOutcome> ParseCallOutcome(std::string_view name) {
  for (CallOutcome outcome : kCallOutcomes) {
    if (CallOutcomeName(outcome) == name) return outcome;
  }
  return std::nullopt;
}

namespace detail {

Result<CallId> InsertCall(Connection& db, const CallRecord& record) {
  if (record.cache_key.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "call.cache_key is empty");
  }
  const CallRecord call = RedactCall(record, EnvironmentSecrets());
  RN_ASSIGN_OR_RETURN(
      CachedStatement stmt,
      db.Cached("INSERT INTO calls(cache_key, ok, provider, api, endpoint, model_requested, "
                "model_reported, request_json, response_body, http_status, latency_ms, attempts, "
                "tokens_in, tokens_out, tokens_reasoning, finish_reason, finish_raw, request_id, "
                "answer_text, reasoning_text, outcome, error, from_cache) VALUES(?1, ?2, ?3, ?4, "
                "?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, "
                "?22, ?23)"));
  stmt->Bind(1, call.cache_key)
      .Bind(2, call.ok() ? 1 : 0)
      .Bind(3, call.provider)
      .Bind(4, call.api)
      .Bind(5, call.endpoint)
      .Bind(6, call.model_requested)
      .Bind(7, call.model_reported)
      .Bind(8, call.request_json)
      .Bind(9, call.response_body)
      .Bind(10, call.http_status)
      .Bind(11, call.latency_ms)
      .Bind(12, call.attempts)
      .Bind(13, call.tokens_in)
      .Bind(14, call.tokens_out)
      .Bind(15, call.tokens_reasoning)
      .Bind(16, FinishReasonName(call.finish))
      .Bind(17, call.finish_raw)
      .Bind(18, call.request_id)
      .Bind(19, call.text)
      .Bind(20, call.reasoning_text)
      .Bind(21, CallOutcomeName(call.outcome))
      .Bind(22, call.error)
      .Bind(23, call.from_cache ? 1 : 0);
  RN_RETURN_IF_ERROR(stmt->Run());
  return CallId{sqlite3_last_insert_rowid(db.handle())};
}

}  // namespace detail

CallLog::CallLog(Bundle& bundle) : state_(&bundle.state()) {}

Result<CallId> CallLog::RecordCall(const CallRecord& call) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("record a call"));
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(*state_->db));
  RN_ASSIGN_OR_RETURN(CallId id, detail::InsertCall(*state_->db, call));
  RN_RETURN_IF_ERROR(txn.Commit());
  return id;
}

Result<std::optional<CallRecord>> CallLog::FindCall(std::string_view cache_key) const {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      state_->db->Cached(std::string("SELECT ") + kCallColumns +
                                         " FROM calls WHERE cache_key = ?1 AND ok = 1 "
                                         "ORDER BY id DESC LIMIT 1"));
  stmt->Bind(1, cache_key);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return std::optional<CallRecord>();
  RN_ASSIGN_OR_RETURN(CallRecord call, ReadCall(*stmt));
  return std::optional<CallRecord>(std::move(call));
}

Result<CallRecord> CallLog::GetCall(CallId id) const {
  RN_ASSIGN_OR_RETURN(
      CachedStatement stmt,
      state_->db->Cached(std::string("SELECT ") + kCallColumns + " FROM calls WHERE id = ?1"));
  stmt->Bind(1, id.value);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return MakeError(ErrorCode::kNotFound, state_->path.string(), ": no call ", id.value);
  return ReadCall(*stmt);
}

}  // namespace reasonnavi::cache
