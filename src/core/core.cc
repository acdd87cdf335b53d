#include <spawn.h>

#include <algorithm>

#include "roadschool/core/process.h"
#include "roadschool/core/rng.h"
#include "roadschool/core/timer.h"
#include "roadschool/core/types.h"

extern char** environ;

namespace roadschool {

pid_t SpawnProcess(const std::vector<std::string>& args) {
  if (args.empty()) return -1;
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  return posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) == 0 ? pid : -1;
}

bool RectsOverlap(const std::array<Vec2, 4>& a, const std::array<Vec2, 4>& b, double gap_m) {
  for (const auto* r : {&a, &b}) {
    for (int i = 0; i < 2; ++i) {
      Vec2 axis = (*r)[i + 1] - (*r)[i];
      axis = (1.0 / std::max(Norm(axis), 1e-9)) * axis;
      double amin = 1e18, amax = -1e18, bmin = 1e18, bmax = -1e18;
      for (Vec2 p : a) amin = std::min(amin, Dot(p, axis)), amax = std::max(amax, Dot(p, axis));
      for (Vec2 p : b) bmin = std::min(bmin, Dot(p, axis)), bmax = std::max(bmax, Dot(p, axis));
      if (amax + gap_m < bmin || bmax + gap_m < amin) return false;  // a separating axis
    }
  }
  return true;
}

}  // namespace roadschool
