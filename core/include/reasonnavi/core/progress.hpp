// reasonnavi/core/progress.hpp
//
// Progress for long work: a redrawn bar when stderr is a terminal, otherwise a quiet log line at
// most every 10% (or on Finish). Thread-safe: workers may call Advance() concurrently.
//
// Example:
//   Progress progress("reasoning", goals.size());
//   for (...) { ...; progress.Advance(); }
//   progress.Finish();
#pragma once

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace reasonnavi {

class Progress {
 public:
  // `total` may be 0 (unknown): then only counts are shown. `enabled = false` silences it.
  Progress(std::string label, std::size_t total, bool enabled = true);
  ~Progress();  // Calls Finish() if not yet finished.
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Advance(std::size_t n = 1);
  // Short text shown after the counts (e.g. "3 failed"); a terminal bar redraws with it (at most
  // every 100 ms), the log shows it at its next line.
  void SetDetail(std::string detail);
  void Finish();

 private:
  void DrawLocked(bool final_line);

  std::string label_;
  std::string detail_;
  std::size_t total_;
  std::size_t done_ = 0;
  bool enabled_;
  bool terminal_;
  bool finished_ = false;
  int last_logged_decile_ = -1;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  std::mutex mutex_;
};

}  // namespace reasonnavi
