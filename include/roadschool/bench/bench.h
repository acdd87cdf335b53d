#pragma once
// Throughput measurements shared by `roadschool bench` and benchmark/.

#include <array>
#include <iosfwd>
#include <string>
#include <vector>

#include "roadschool/io/suite.h"
#include "roadschool/sim/world.h"

namespace roadschool::bench {

struct CosimFigures {
  std::string map;
  int vehicles = 0;                 // background vehicles in the network, mean over the run
  double sumo_steps_per_s = 0.0;    // bare SUMO (libsumo step + demand), no ego
  double steps_per_s = 0.0;         // the full co-simulation step, idle agent
  double ratio = 0.0;               // steps_per_s / sumo_steps_per_s
  std::array<double, sim::kPhaseCount> phase_us{};  // [us] mean per step, by phase
};

/// Measures bare SUMO and the co-simulation on the same network, demand and
/// dt, one after the other in this process. `vehicles` < 0 keeps the route's density.
CosimFigures MeasureCosim(const io::Suite& suite, const sim::RouteSpec& route, int vehicles,
                          int warmup_steps, int steps);

struct BenchOptions {
  std::string suite_file;  // the bench suite (scenarios/bench.yaml)
  std::string exe;         // this program, to measure a drive process
  int warmup_steps = 200;  // steps before timing (the initial fill inserts)
  int steps = 2000;        // timed steps per figure
};

/// Runs every measurement, printing a line per figure to `log`, and returns
/// the figures as one JSON object (see docs/bench.md for its keys).
std::string RunBench(const BenchOptions& options, std::ostream& log);

/// Peak resident memory [MB] of a child `roadschool drive` process.
double MeasureDrivePeakRssMb(const std::string& exe, const std::string& suite_file,
                             const std::string& route_id, int max_steps);

}  // namespace roadschool::bench
