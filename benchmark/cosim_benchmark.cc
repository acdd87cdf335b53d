// Google Benchmark view of the co-simulation step against bare SUMO, on the
// bench suite's grid route (the same figures `roadschool bench` prints as
// ratios). Run: build/benchmark/cosim_benchmark [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include "roadschool/agents/builtin.h"
#include "roadschool/io/suite.h"
#include "roadschool/sim/world.h"

namespace {

using namespace roadschool;

const io::Suite& BenchSuite() {
  static const io::Suite suite = io::LoadSuite(ROADSCHOOL_SOURCE_DIR "/scenarios/bench.yaml");
  return suite;
}

sim::WorldModel Model(int vehicles) {
  const auto& suite = BenchSuite();
  sim::RouteSpec r = *suite.FindRoute("grid_regular");
  if (vehicles >= 0) r.vehicles = vehicles;
  sim::WorldModel m = sim::BuildWorldModel(r, suite.NetworkOf(r));
  m.time_limit_s = 1e9;
  m.blocked_limit_s = 1e9;
  return m;
}

void BM_BareSumo(benchmark::State& state) {
  const sim::WorldModel m = Model(static_cast<int>(state.range(0)));
  traffic::TrafficSim traffic(m.traffic, *m.net);
  for (int i = 0; i < 200; ++i) traffic.Step();
  for (auto _ : state) traffic.Step();
  state.counters["vehicles"] = traffic.vehicle_count();
}

void BM_Cosim(benchmark::State& state) {
  const sim::WorldModel m = Model(static_cast<int>(state.range(0)));
  sim::Simulation sim(m);
  agents::IdleAgent idle_agent;
  agents::AgentDriver idle(&idle_agent, m);
  for (int i = 0; i < 200; ++i) sim.Step(idle);
  for (auto _ : state) sim.Step(idle);
  state.counters["vehicles"] = static_cast<double>(sim.state().actors.size());
}

BENCHMARK(BM_BareSumo)->Arg(-1)->Arg(60)->Arg(300)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Cosim)->Arg(-1)->Arg(60)->Arg(300)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
