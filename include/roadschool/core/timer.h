#pragma once
// Wall-clock timing for phase profiles and benchmarks.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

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

/// A duration for a progress line: "42 s" below 100 s, else "H:MM:SS".
inline std::string DurationText(double s) {
  char buf[32];
  const long t = std::lround(std::max(0.0, s));
  if (t < 100) {
    std::snprintf(buf, sizeof buf, "%ld s", t);
  } else {
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  }
  return buf;
}

}  // namespace roadschool
