#include "reasonnavi/core/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace reasonnavi {
namespace {

// A terminal bar is redrawn at most this often.
constexpr std::chrono::milliseconds kRedrawInterval{100};

}  // namespace

Progress::Progress(std::string label, std::size_t total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled),
      terminal_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() { Finish(); }

void Progress::Advance(std::size_t n) {
  std::lock_guard lock(mutex_);
  done_ += n;
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (terminal_) {
    if (now - last_draw_ >= kRedrawInterval || done_ == total_) {
      last_draw_ = now;
      DrawLocked(false);
    }
  } else if (total_ > 0) {
    const int decile = static_cast<int>(10 * done_ / total_);
    if (decile > last_logged_decile_ && decile < 10) {
      last_logged_decile_ = decile;
      DrawLocked(false);
    }
  }
}

void Progress::SetDetail(std::string detail) {
  std::lock_guard lock(mutex_);
  detail_ = std::move(detail);
  // A bar shows a changing detail (e.g. "renders 12/37") even between advances; the log does not.
  if (!enabled_ || finished_ || !terminal_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ >= kRedrawInterval) {
    last_draw_ = now;
    DrawLocked(false);
  }
}

void Progress::Finish() {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (enabled_) DrawLocked(true);
}

void Progress::DrawLocked(bool final_line) {
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::string counts =
      total_ > 0 ? std::to_string(done_) + "/" + std::to_string(total_) : std::to_string(done_);
  std::string line = label_ + " " + counts;
  if (terminal_ && total_ > 0) {
    constexpr int kWidth = 28;
    const auto filled =
        static_cast<int>(kWidth * static_cast<double>(done_) / static_cast<double>(total_));
    line = label_ + " [" + std::string(static_cast<std::size_t>(filled), '#') +
           std::string(static_cast<std::size_t>(kWidth - filled), '.') + "] " + counts;
  }
  char timing[48];
  std::snprintf(timing, sizeof timing, " %.1fs", elapsed_s);
  line += timing;
  if (!detail_.empty()) line += " " + detail_;
  if (terminal_) {
    std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), final_line ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

}  // namespace reasonnavi
