#pragma once
// Child processes: the workers of eval and collect (libsumo holds one
// simulation per process, so parallel work is processes).

#include <sys/types.h>

#include <string>
#include <vector>

namespace roadschool {

/// Starts `args[0]` with `args` (the current environment); returns its pid, or
/// -1 if it could not be started.
pid_t SpawnProcess(const std::vector<std::string>& args);

}  // namespace roadschool
