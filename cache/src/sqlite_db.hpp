// sqlite_db.hpp (private): a small RAII layer over the SQLite C API. A `Connection` owns one
// sqlite3 handle and a cache of prepared statements keyed by SQL text; a `Statement` binds,
// steps and reads columns; a `Transaction` is BEGIN IMMEDIATE ... COMMIT, rolled back unless
// committed. SQLite result codes become reasonnavi errors naming the file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "reasonnavi/core/result.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace reasonnavi::cache::sql {

// Maps an SQLite (extended) result code to an ErrorCode.
ErrorCode CodeFor(int sqlite_code);

class Connection;

class Statement {
 public:
  Statement() = default;
  Statement(Connection* connection, sqlite3_stmt* stmt) : connection_(connection), stmt_(stmt) {}
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  // Bind by 1-based index. Text and blobs are copied (SQLITE_TRANSIENT).
  Statement& Bind(int index, std::int64_t value);
  Statement& Bind(int index, int value) { return Bind(index, static_cast<std::int64_t>(value)); }
  Statement& Bind(int index, double value);
  Statement& Bind(int index, std::string_view text);
  Statement& Bind(int index, const char* text) { return Bind(index, std::string_view(text)); }
  Statement& Bind(int index, const std::string& text) {
    return Bind(index, std::string_view(text));
  }
  Statement& BindBlob(int index, std::span<const std::uint8_t> bytes);
  // Not copied (SQLITE_STATIC): `bytes` must stay valid until Run(), Reset() or a new binding
  // of `index`. For the large blobs of a map, which would otherwise be copied once more.
  Statement& BindBlobNoCopy(int index, std::span<const std::uint8_t> bytes);
  Statement& BindNull(int index);
  template <typename T>
  Statement& Bind(int index, const std::optional<T>& value) {
    return value.has_value() ? Bind(index, *value) : BindNull(index);
  }

  // true: a row is available; false: done. Errors carry the SQLite message.
  Result<bool> Step();
  // Steps to completion (for statements without rows) and resets.
  Status Run();
  void Reset();  // Resets and clears bindings.

  bool IsNull(int column) const;
  std::int64_t Int(int column) const;
  double Real(int column) const;
  std::string Text(int column) const;
  std::vector<std::uint8_t> Blob(int column) const;
  std::optional<std::int64_t> OptInt(int column) const;
  std::optional<double> OptReal(int column) const;

 private:
  Connection* connection_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  int bind_error_ = 0;
};

// A statement borrowed from the connection's cache; resets itself when the scope ends.
class CachedStatement {
 public:
  explicit CachedStatement(Statement* stmt) : stmt_(stmt) {}
  CachedStatement(CachedStatement&& other) noexcept : stmt_(other.stmt_) { other.stmt_ = nullptr; }
  CachedStatement(const CachedStatement&) = delete;
  CachedStatement& operator=(const CachedStatement&) = delete;
  CachedStatement& operator=(CachedStatement&&) = delete;
  ~CachedStatement() {
    if (stmt_ != nullptr) stmt_->Reset();
  }
  Statement* operator->() const { return stmt_; }
  Statement& operator*() const { return *stmt_; }

 private:
  Statement* stmt_;
};

class Connection {
 public:
  // flags: SQLITE_OPEN_* flags. `uri` when the name is a file: URI.
  static Result<std::unique_ptr<Connection>> Open(const std::filesystem::path& path,
                                                  const std::string& name, int flags);
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  ~Connection();

  const std::filesystem::path& path() const { return path_; }
  sqlite3* handle() const { return db_; }

  Status Exec(std::string_view sql);
  Result<Statement> Prepare(std::string_view sql);
  // Prepared once per connection, then reused (the lookup fast path).
  Result<CachedStatement> Cached(const std::string& sql);

  // An error for the last failure on this connection: "<file>: <what>: <sqlite message>".
  Error LastError(int code, std::string_view what) const;
  Error MakeErrorFor(int code, std::string_view what) const;

 private:
  Connection(sqlite3* db, std::filesystem::path path) : db_(db), path_(std::move(path)) {}
  sqlite3* db_ = nullptr;
  std::filesystem::path path_;
  std::unordered_map<std::string, std::unique_ptr<Statement>> cache_;
};

// BEGIN IMMEDIATE on construction (via Begin); ROLLBACK in the destructor unless committed.
class Transaction {
 public:
  static Result<Transaction> Begin(Connection& connection);
  Transaction(Transaction&& other) noexcept : connection_(other.connection_), open_(other.open_) {
    other.open_ = false;
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  Transaction& operator=(Transaction&&) = delete;
  ~Transaction();
  Status Commit();

 private:
  explicit Transaction(Connection* connection) : connection_(connection), open_(true) {}
  Connection* connection_;
  bool open_;
};

}  // namespace reasonnavi::cache::sql
