#pragma once
/// \file stopwatch.h
/// Wall-clock stopwatch; ScopedTimer adds the elapsed seconds of a scope to a double.

#include <chrono>

namespace rfeps {

class Stopwatch {
 public:
  Stopwatch() : start_(Clock::now()) {}
  void restart() { start_ = Clock::now(); }
  double seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
};

/// RAII: on destruction adds the scope's wall time (seconds) to `*out`.
class ScopedTimer {
 public:
  explicit ScopedTimer(double& out) : out_(out) {}
  ~ScopedTimer() { out_ += sw_.seconds(); }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  double& out_;
  Stopwatch sw_;
};

}  // namespace rfeps
