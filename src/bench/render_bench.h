#pragma once
// Rendering throughput for `roadschool bench` (render.* keys, docs/bench.md).

#include <iosfwd>
#include <nlohmann/json.hpp>

#include "roadschool/io/suite.h"

namespace roadschool::bench {

/// Frames per second of the BEV, the front camera and the pair at their
/// default sizes on the route's town, and the cost per step of both at 60
/// and 300 vehicles. Prints a line per figure to `log`.
nlohmann::json MeasureRender(const io::Suite& suite, const sim::RouteSpec& route, std::ostream& log);

}  // namespace roadschool::bench
