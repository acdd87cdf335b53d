#pragma once
// Teacher planning cost and evaluation throughput, for `roadschool bench`.

#include <nlohmann/json.hpp>

#include <iosfwd>
#include <string>

#include "roadschool/io/suite.h"

namespace roadschool::bench {

/// teacher.*: median and 99th-percentile planning milliseconds per step at
/// regular and dense traffic on the grid town.
nlohmann::json MeasureTeacher(const io::Suite& bench_suite, std::ostream& log);

/// eval.*: routes per minute and simulated seconds per wall second for the
/// smoke and test suites with 1 and 2 worker processes (the teacher).
nlohmann::json MeasureEval(const std::string& exe, std::ostream& log);

}  // namespace roadschool::bench
