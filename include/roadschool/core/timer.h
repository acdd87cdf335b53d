#pragma once
// Wall-clock timing for phase profiles and benchmarks.

#include <chrono>

namespace roadschool {

/// Seconds since construction (or the last Reset), monotonic.
class Timer {
 public:
  Timer() : start_(std::chrono::steady_clock::now()) {}
  void Reset() { start_ = std::chrono::steady_clock::now(); }
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace roadschool
