#include "roadschool/sim/world.h"

#include <gtest/gtest.h>

#include <type_traits>

#include "roadschool/agents/builtin.h"
#include "roadschool/core/timer.h"
#include "test_util.h"

namespace roadschool::sim {
namespace {

using roadschool::testing::Net;
using roadschool::testing::Route;

// a Simulation keeps a reference to its model: a temporary does not compile
static_assert(std::is_constructible_v<Simulation, const WorldModel&>);
static_assert(!std::is_constructible_v<Simulation, WorldModel&&>);
static_assert(!std::is_constructible_v<Simulation, WorldModel>);

RouteSpec Busy(uint64_t seed) {
  RouteSpec r = Route("grid", "A0B0", "B1C1", seed);
  r.traffic = "regular";
  r.pedestrians = "low";
  return r;
}

uint64_t HashAfter(const RouteSpec& r, int steps, const std::string& agent) {
  const WorldModel model = BuildWorldModel(r, Net(r.map));
  Simulation sim(model);
  auto a = agents::MakeAgent(agent);
  agents::AgentDriver driver(a.get(), model);
  for (int i = 0; i < steps; ++i) sim.Step(driver);
  return sim.StateHash();
}

// The same suite route and seed give the same state, bit for bit. The pinned
// value changes only when the maps, SUMO or the step change: update it then.
constexpr uint64_t kExpectedHash = 0x7d97ba56a6621daULL;

TEST(Simulation, SameSeedSameHash) {
  const std::string agent = "scripted:0,0.4,0@6;0.2,0.2,0@3";
  const uint64_t a = HashAfter(Busy(7), 300, agent);
  const uint64_t b = HashAfter(Busy(7), 300, agent);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, HashAfter(Busy(8), 300, agent));
  EXPECT_EQ(a, kExpectedHash) << "pinned hash changed: 0x" << std::hex << a;
}

TEST(Simulation, ModelHasRouteLimitsAndDensity) {
  const WorldModel m = BuildWorldModel(Busy(1), Net("grid"));
  EXPECT_GT(m.path.length_m(), 100.0);
  EXPECT_NEAR(m.time_limit_s, 0.8 * m.path.length_m() + 8.0, 1e-9);  // CARLA's route timeout
  EXPECT_EQ(m.traffic.vehicles, static_cast<int>(std::lround(5.0 * Net("grid")->CarLaneLength_m() / 1000)));
  EXPECT_GT(m.traffic.pedestrians, 0);
  EXPECT_EQ(m.route_edges.front(), "A0B0");
  EXPECT_EQ(m.route_edges.back(), "B1C1");
}

TEST(Simulation, IdleEgoStaysAndTimesOutOrBlocks) {
  RouteSpec r = Route("grid", "A0B0", "B1C1");
  r.time_limit.policy = "fixed";
  r.time_limit.fixed_s = 5.0;
  const WorldModel model = BuildWorldModel(r, Net("grid"));
  Simulation sim(model);
  agents::IdleAgent idle_agent;
  agents::AgentDriver idle(&idle_agent, model);
  sim.Run(idle);
  EXPECT_EQ(sim.state().end, EndReason::kTimeout);
  EXPECT_EQ(sim.state().step, 100);
  EXPECT_NEAR(sim.state().time_s, 5.0, 1e-9);
  EXPECT_NEAR(sim.state().distance_m, 0.0, 1e-6);
}

TEST(Simulation, DrivingStraightMakesProgressAlongTheRoute) {
  RouteSpec r = Route("grid", "A0B0", "B0C0");
  const WorldModel model = BuildWorldModel(r, Net("grid"));
  Simulation sim(model);
  auto agent = agents::MakeAgent("scripted:0,0.6,0@4;0,0,0@4");
  agents::AgentDriver driver(agent.get(), model);
  Timer wall;
  sim.Run(driver, 160);
  const double wall_s = wall.Seconds();
  const WorldState& s = sim.state();
  EXPECT_GT(s.progress_m, 30.0);
  EXPECT_NEAR(s.progress_m, s.distance_m, 2.0);
  EXPECT_LT(std::abs(s.route_lateral_m), 1.0);
  EXPECT_EQ(s.collisions, 0);
  // every phase ran 160 times and is timed: each took some time, together no more than the run
  double phases_s = 0.0;
  for (double t : s.phase_s) {
    EXPECT_GT(t, 0.0);
    phases_s += t;
  }
  EXPECT_LE(phases_s, wall_s);
  EXPECT_GT(phases_s, 0.5 * wall_s) << "the phases leave most of the step untimed";
}

TEST(Simulation, DrivingThroughParkedCarsCountsEachOnce) {
  RouteSpec r = Route("suburb", "J2K2", "K2C");
  r.start.pos_m = 20.0;
  const WorldModel model = BuildWorldModel(r, Net("suburb"));
  Simulation sim(model);
  sim.traffic().AddStoppedVehicle("J2K2", 1, 80.0, 1000.0);
  sim.traffic().AddStoppedVehicle("J2K2", 1, 110.0, 1000.0);
  auto agent = agents::MakeAgent("scripted:0,0.5,0@20");
  agents::AgentDriver driver(agent.get(), model);
  std::vector<ActorHandle> hit;
  for (int i = 0; i < 400 && !sim.done(); ++i) {
    sim.Step(driver);
    for (const auto& c : sim.state().contacts) {
      EXPECT_EQ(c.kind, ActorKind::kVehicle);
      hit.push_back(c.actor);
    }
  }
  // the ego passes through both (mirrored actors are sensors), one event each
  ASSERT_EQ(hit.size(), 2u);
  EXPECT_NE(hit[0], hit[1]);
  EXPECT_EQ(sim.state().collisions, 2);
  EXPECT_GT(sim.state().route_s_m, 110.0);
}

}  // namespace
}  // namespace roadschool::sim
