// reasonnavi/core/result.hpp
//
// One failure shape for the whole project: `Result<T>` holds either a value or an `Error`
// {code, message}; `Status` is `Result<std::monostate>`. Member names follow `std::expected`
// so the type can become an alias once the project builds as C++23. Codes keep abseil's
// canonical meanings. Outcomes that are not failures (no path, abstained) are enums in values.
//
// Example:
//   Result<Config> LoadConfig(const std::filesystem::path& path);
//   Status Run() {
//     RN_ASSIGN_OR_RETURN(Config config, LoadConfig("site.yaml"));
//     RN_RETURN_IF_ERROR(Validate(config));
//     return OkStatus();
//   }
#pragma once

#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>

namespace reasonnavi {

enum class ErrorCode {
  kInvalidArgument,     // Malformed input: a file, field or value that cannot be accepted.
  kNotFound,            // A named thing (file, goal, room) does not exist.
  kFailedPrecondition,  // Valid input in the wrong state (e.g. nothing walkable after erosion).
  kUnavailable,         // Transient: retrying may succeed (network, busy database).
  kDeadlineExceeded,    // A time limit passed.
  kResourceExhausted,   // A quota, budget or size limit was hit; retrying will not help.
  kPermissionDenied,    // Not allowed (unwritable file, read-only bundle, bad credentials).
  kDataLoss,            // Stored data is corrupt or truncated.
  kInternal,            // A broken invariant inside reasonnavi or a library it calls.
};

// Stable lower-case name of a code, e.g. "invalid_argument" (used in logs and JSON).
std::string_view ErrorCodeName(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;  // Names the offending file, key, field, value or HTTP status.

  bool operator==(const Error&) const = default;
};

// "invalid_argument: <message>".
std::string ToString(const Error& error);

// Prefixes the message with `context`, e.g. WithContext(err, "loading map.yaml").
Error WithContext(Error error, std::string_view context);

template <typename T>
// NOLINTNEXTLINE(bugprone-exception-escape): its implicit assignments throw only where T's do.
class [[nodiscard]] Result {
  static_assert(!std::is_same_v<std::remove_cv_t<T>, Error>, "Result<Error> is not allowed");

 public:
  using value_type = T;

  Result() requires std::is_default_constructible_v<T> : state_(std::in_place_index<0>) {}
  Result(const T& value) : state_(std::in_place_index<0>, value) {}          // NOLINT
  Result(T&& value) : state_(std::in_place_index<0>, std::move(value)) {}    // NOLINT
  Result(Error error) : state_(std::in_place_index<1>, std::move(error)) {}  // NOLINT
  // The requires-clause keeps Result<T> (and T, Error) away from this overload, so the copy
  // and move constructors stay in charge; clang-tidy 14 does not read requires-clauses.
  // NOLINTBEGIN(bugprone-forwarding-reference-overload)
  template <typename U>
  requires(std::is_constructible_v<T, U&&> && !std::is_same_v<std::decay_t<U>, T> &&
           !std::is_same_v<std::decay_t<U>, Error> && !std::is_same_v<std::decay_t<U>, Result<T>>)
      Result(U&& value)
      : state_(std::in_place_index<0>, std::forward<U>(value)) {}  // NOLINT
  // NOLINTEND(bugprone-forwarding-reference-overload)

  bool has_value() const { return state_.index() == 0; }
  explicit operator bool() const { return has_value(); }

  // Precondition: has_value(). Otherwise std::bad_variant_access (a bug, never input).
  T& value() & { return std::get<0>(state_); }
  const T& value() const& { return std::get<0>(state_); }
  T&& value() && { return std::get<0>(std::move(state_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  // Precondition: !has_value().
  const Error& error() const& { return std::get<1>(state_); }
  Error&& error() && { return std::get<1>(std::move(state_)); }

  template <typename U>
  T value_or(U&& fallback) const& {
    return has_value() ? value() : static_cast<T>(std::forward<U>(fallback));
  }

 private:
  std::variant<T, Error> state_;
};

using Status = Result<std::monostate>;

inline Status OkStatus() { return Status(std::monostate{}); }

// Builds an Error; `MakeError(ErrorCode::kNotFound, "no room ", 3)` concatenates the parts.
template <typename... Parts>
Error MakeError(ErrorCode code, const Parts&... parts) {
  std::string message;
  auto append = [&message](const auto& part) {
    if constexpr (std::is_arithmetic_v<std::decay_t<decltype(part)>> &&
                  !std::is_same_v<std::decay_t<decltype(part)>, char>) {
      message += std::to_string(part);
    } else {
      message += part;
    }
  };
  (append(parts), ...);
  return Error{.code = code, .message = std::move(message)};
}

}  // namespace reasonnavi

#define RN_INTERNAL_CONCAT_IMPL(a, b) a##b
#define RN_INTERNAL_CONCAT(a, b) RN_INTERNAL_CONCAT_IMPL(a, b)

// Evaluates `expr` (a Status or Result) once; returns its Error from the enclosing function.
#define RN_RETURN_IF_ERROR(expr)                                       \
  do {                                                                 \
    auto&& rn_status_ = (expr);                                        \
    if (!rn_status_.has_value()) return std::move(rn_status_).error(); \
  } while (false)

// `RN_ASSIGN_OR_RETURN(T x, ResultExpr)`: declares/assigns from the value or returns the Error.
#define RN_ASSIGN_OR_RETURN(lhs, expr) \
  RN_INTERNAL_ASSIGN_OR_RETURN(RN_INTERNAL_CONCAT(rn_result_, __LINE__), lhs, expr)
// `tmp` is an identifier and `lhs` may be a declaration ("T x"), so neither can be parenthesised.
#define RN_INTERNAL_ASSIGN_OR_RETURN(tmp, lhs, expr)                                            \
  auto tmp = (expr);                                   /* NOLINT(bugprone-macro-parentheses) */ \
  if (!tmp.has_value()) return std::move(tmp).error(); /* NOLINT(bugprone-macro-parentheses) */ \
  lhs = std::move(tmp).value()                         /* NOLINT(bugprone-macro-parentheses) */
