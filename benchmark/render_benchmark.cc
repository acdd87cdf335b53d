// Google Benchmark view of the renderer: the BEV, the front camera and the
// pair at their default sizes on the bench suite's grid route with regular
// traffic (the figures `roadschool bench` prints as render.*), and the cost of
// building the static scene. Run: build/benchmark/render_benchmark
// (LP_NUM_THREADS=0, set by the renderer if unset, is the one-core figure).

#include <benchmark/benchmark.h>

#include "roadschool/agents/builtin.h"
#include "roadschool/io/suite.h"
#include "roadschool/render/renderer.h"
#include "roadschool/sim/world.h"

namespace {

using namespace roadschool;

const io::Suite& BenchSuite() {
  static const io::Suite suite = io::LoadSuite(ROADSCHOOL_SOURCE_DIR "/scenarios/bench.yaml");
  return suite;
}

// one simulation per process (libsumo): shared by every benchmark, stepped 200 times
struct World {
  sim::WorldModel model;
  std::unique_ptr<sim::Simulation> sim;
  agents::IdleAgent idle_agent;
  std::unique_ptr<agents::AgentDriver> idle;
  std::unique_ptr<render::Renderer> renderer;

  World() {
    const auto& suite = BenchSuite();
    const sim::RouteSpec& r = *suite.FindRoute("grid_regular");
    model = sim::BuildWorldModel(r, suite.NetworkOf(r));
    model.time_limit_s = 1e9;
    model.blocked_limit_s = 1e9;
    sim = std::make_unique<sim::Simulation>(model);
    idle = std::make_unique<agents::AgentDriver>(&idle_agent, model);
    for (int i = 0; i < 200; ++i) sim->Step(*idle);
    renderer = std::make_unique<render::Renderer>(model);
  }
};

World& TheWorld() {
  static World world;
  return world;
}

void BM_Bev(benchmark::State& state) {
  World& w = TheWorld();
  render::BevImage bev;
  for (auto _ : state) w.renderer->RenderBev(w.sim->state(), &bev);
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_FrontCamera(benchmark::State& state) {
  World& w = TheWorld();
  render::Image cam;
  for (auto _ : state) w.renderer->RenderCamera(w.sim->state(), 0, &cam);
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Pair(benchmark::State& state) {
  World& w = TheWorld();
  render::BevImage bev;
  render::Image cam;
  for (auto _ : state) {
    w.renderer->RenderBev(w.sim->state(), &bev);
    w.renderer->RenderCamera(w.sim->state(), 0, &cam);
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_BevToRgb(benchmark::State& state) {
  World& w = TheWorld();
  render::BevImage bev;
  w.renderer->RenderBev(w.sim->state(), &bev);
  render::Image rgb;
  for (auto _ : state) render::BevToRgb(bev, &rgb);
}

void BM_BuildScene(benchmark::State& state) {
  World& w = TheWorld();
  for (auto _ : state) render::Renderer renderer(w.model);
}

BENCHMARK(BM_Bev)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FrontCamera)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Pair)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BevToRgb)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BuildScene)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
