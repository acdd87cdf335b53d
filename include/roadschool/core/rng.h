#pragma once
// A seeded random generator whose stream is the same on every platform
// (std::mt19937_64 is specified exactly; we avoid std distributions, which are not).

#include <cstdint>
#include <random>

namespace roadschool {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Uniform integer in [0, n), n > 0.
  uint64_t Index(uint64_t n) { return engine_() % n; }
  uint64_t Next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace roadschool
