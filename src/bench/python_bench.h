#pragma once
// python.* of the bench: an Env step from Python against the same step in C++ (built with the
// python module only: ROADSCHOOL_PYTHON_BENCH).

#include <nlohmann/json.hpp>

#include <iosfwd>
#include <string>

namespace roadschool::bench {

/// Runs python/roadschool/bench.py (Debian's python3, the build's module) on the bench suite and
/// returns its figures: env_steps_per_s, cpp_steps_per_s, overhead_ratio (docs/bench.md).
nlohmann::json MeasurePython(const std::string& bench_suite_file, std::ostream& log);

}  // namespace roadschool::bench
