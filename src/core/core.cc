#include <spawn.h>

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

}  // namespace roadschool
