// test_clock.hpp: a Clock whose SleepFor only advances its own time and records the sleeps,
// so retry and rate-limit tests never wait.
#pragma once

#include <chrono>
#include <mutex>
#include <vector>

#include "reasonnavi/reasoning/http.hpp"

namespace reasonnavi::testing {

class ManualClock final : public reasoning::Clock {
 public:
  std::chrono::steady_clock::time_point Now() override {
    std::lock_guard lock(mutex_);
    return std::chrono::steady_clock::time_point{} + offset_;
  }
  std::chrono::system_clock::time_point WallNow() override {
    std::lock_guard lock(mutex_);
    return std::chrono::system_clock::from_time_t(1'700'000'000) + offset_;
  }
  void SleepFor(std::chrono::milliseconds d) override {
    std::lock_guard lock(mutex_);
    sleeps_.push_back(d);
    offset_ += d;
  }
  std::vector<std::chrono::milliseconds> sleeps() const {
    std::lock_guard lock(mutex_);
    return sleeps_;
  }

 private:
  mutable std::mutex mutex_;
  std::chrono::milliseconds offset_{0};
  std::vector<std::chrono::milliseconds> sleeps_;
};

}  // namespace reasonnavi::testing
