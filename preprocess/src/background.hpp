// background.hpp: a task run on another thread while the caller does other work.
#pragma once

#include <functional>
#include <future>
#include <system_error>
#include <utility>

namespace reasonnavi::preprocess::internal {

// `task` started on another thread; Get() waits for its result. If no thread can be started the
// task runs in Get() on the caller's thread, so the result never depends on threads. Exceptions
// of the task are rethrown by Get(); the destructor waits for a started task. Not movable: the
// thread refers to the stored task.
template <class T>
class Background {
 public:
  explicit Background(std::function<T()> task) : task_(std::move(task)) {
    try {
      future_ = std::async(std::launch::async, std::ref(task_));
    } catch (const std::system_error&) {
      // No thread: run in Get().
    }
  }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;
  ~Background() = default;

  T Get() { return future_.valid() ? future_.get() : task_(); }

 private:
  std::function<T()> task_;
  std::future<T> future_;  // Destroyed first: waits for the task before task_ goes.
};

}  // namespace reasonnavi::preprocess::internal
