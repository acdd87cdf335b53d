#pragma once
// Student training and inference speed, for `roadschool bench`.

#include <nlohmann/json.hpp>

#include <iosfwd>

#include "roadschool/io/suite.h"

namespace roadschool::bench {

/// learn.*: training images per second (both cores), student inference
/// milliseconds per step (one core, median), closed-loop steps per second of a
/// student driving with its camera rendered (one core), on the grid town.
nlohmann::json MeasureLearn(const io::Suite& bench_suite, std::ostream& log);

}  // namespace roadschool::bench
