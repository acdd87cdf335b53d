#include "roadschool/traffic/traffic.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "roadschool/agents/builtin.h"
#include "roadschool/sim/world.h"
#include "test_util.h"

namespace roadschool::traffic {
namespace {

using roadschool::testing::Net;
using roadschool::testing::Route;

TrafficConfig Config(const std::string& map_name, int vehicles, int pedestrians = 0, uint64_t seed = 1) {
  TrafficConfig c;
  c.net_file = Net(map_name)->path();
  c.vehicles = vehicles;
  c.pedestrians = pedestrians;
  c.seed = seed;
  return c;
}

// SUMO's router and ours agree: SUMO finds no faster route than ours (where
// several routes tie, as on a grid, either may pick any of them)
TEST(TrafficSim, SumoRouterAgreesWithTheMapRouter) {
  const auto net = Net("grid");
  TrafficSim sumo(Config("grid", 0), *net);
  const char* pairs[][2] = {{"A0B0", "B1C1"}, {"A0B0", "D3E3"}, {"E3D3", "A0B0"}, {"B2C2", "A1B1"}};
  for (const auto& p : pairs) {
    const auto ours = net->FastestCarRoute(net->FindEdge(p[0]), net->FindEdge(p[1]));
    std::vector<int> theirs;
    for (const std::string& id : sumo.FindRoute(p[0], p[1])) theirs.push_back(net->FindEdge(id));
    ASSERT_FALSE(ours.empty());
    ASSERT_FALSE(theirs.empty());
    EXPECT_EQ(theirs.front(), ours.front());
    EXPECT_EQ(theirs.back(), ours.back());
    EXPECT_NEAR(net->CarRouteTime_s(theirs), net->CarRouteTime_s(ours), 0.01 * net->CarRouteTime_s(ours))
        << p[0] << " -> " << p[1];
  }
}

TEST(TrafficSim, ActorsAreCentredOnTheirLanesFacingAlong) {
  const auto net = Net("grid");
  TrafficSim sumo(Config("grid", 60), *net);
  for (int i = 0; i < 200; ++i) sumo.Step();
  std::vector<Actor> actors;
  sumo.ReadActors(&actors);
  ASSERT_GT(actors.size(), 30u);
  int checked = 0;
  std::set<double> lengths;
  for (const Actor& a : actors) {
    EXPECT_GT(a.length_m, 3.0);
    EXPECT_GT(a.width_m, 1.5);
    lengths.insert(a.length_m);
    if (a.lane < 0 || net->edges()[net->lanes()[a.lane].edge].function != map::EdgeFunction::kNormal) continue;
    const map::Lane& lane = net->lanes()[a.lane];
    double d;
    const double s = lane.Project(a.pose.Position(), &d);
    if (s < a.length_m || s > lane.length_m - a.length_m) continue;  // near lane ends
    double heading;
    lane.PointAt(s, &heading);
    EXPECT_LT(d, 0.5) << "centre off its lane";
    EXPECT_LT(std::abs(WrapAngle(a.pose.yaw_rad - heading)), 0.15) << "yaw from compass angle";
    ++checked;
  }
  EXPECT_GT(checked, 10);
  EXPECT_GE(lengths.size(), 3u);  // a fleet of several vehicle sizes
}

// a standing event vehicle's stop is where SUMO departs it: its position as written (6 digits, here
// rounded up) once lay past the stop, and SUMO refused the stop ("not downstream the current route")
TEST(TrafficSim, AnEventVehicleStandsWhereItIsPlacedWhateverItsPositionsDigits) {
  const auto net = Net("suburb");
  TrafficSim sumo(Config("suburb", 0), *net);
  EventVehicle v;
  v.edges = {"LJ2"};
  v.lane_index = 1;
  v.front_s_m = 71.234567;  // written "71.2346"
  v.stand_s = 100.0;
  v.role = ActorRole::kObstacle;
  const ActorHandle h = sumo.AddEventVehicle(v);
  for (int i = 0; i < 40; ++i) sumo.Step();
  ASSERT_TRUE(sumo.is_present(h));
  std::vector<Actor> actors;
  sumo.ReadActors(&actors);
  ASSERT_EQ(actors.size(), 1u);
  EXPECT_EQ(actors[0].role, ActorRole::kObstacle);
  EXPECT_LT(actors[0].speed_mps, 0.01);
  const map::Lane& lane = net->lanes()[net->FindLane("LJ2_1")];
  EXPECT_NEAR(lane.Project(actors[0].pose.Position()) + 0.5 * actors[0].length_m, 71.2346, 0.05);
}

TEST(TrafficSim, LightsReportStatesAndSwitch) {
  const auto net = Net("grid");
  TrafficSim sumo(Config("grid", 0), *net);
  std::vector<LightState> lights;
  sumo.Step();
  sumo.ReadLights(&lights);
  ASSERT_GE(lights.size(), 9u);
  const auto first = lights;
  std::vector<int> changes(lights.size(), 0);
  for (int i = 0; i < 2400; ++i) {  // two minutes
    sumo.Step();
    const auto before = lights;
    sumo.ReadLights(&lights);
    for (size_t k = 0; k < lights.size(); ++k) {
      changes[k] += lights[k].state != before[k].state;
      EXPECT_GE(lights[k].next_switch_s, sumo.time_s() - 1e-9);
    }
  }
  for (size_t k = 0; k < lights.size(); ++k) {
    EXPECT_GE(changes[k], 2) << lights[k].id;
  }
}

// Every signal letter SUMO 1.15 defines (its LinkState: SUMOXMLDefinitions.h; the docs' "Signal state
// definitions") decodes to one Light with one meaning; anything else is refused.
TEST(SignalLetters, EveryLetterSumoDefinesHasOneMeaning) {
  struct Row {
    char letter;
    Light light;
    bool must_stop, amber, yield;
    LightColour colour;
  };
  const Row rows[] = {
      {'r', Light::kRed, true, false, false, LightColour::kRed},
      {'u', Light::kRedAmber, true, false, false, LightColour::kRed},
      {'y', Light::kAmber, false, true, false, LightColour::kAmber},
      {'Y', Light::kAmberPriority, false, true, false, LightColour::kAmber},
      {'g', Light::kGreenMinor, false, false, true, LightColour::kGreen},
      {'G', Light::kGreenPriority, false, false, false, LightColour::kGreen},
      {'s', Light::kGreenStop, false, false, true, LightColour::kGreen},
      {'o', Light::kOffBlinking, false, false, true, LightColour::kAmber},
      {'O', Light::kOff, false, false, false, LightColour::kDark},
  };
  for (const Row& r : rows) {
    Light l = Light::kOff;
    ASSERT_TRUE(DecodeSignalLetter(r.letter, &l)) << r.letter;
    EXPECT_EQ(l, r.light) << r.letter;
    EXPECT_EQ(SignalLetter(l), r.letter);
    EXPECT_EQ(MustStop(l), r.must_stop) << r.letter;
    EXPECT_EQ(IsAmber(l), r.amber) << r.letter;
    EXPECT_EQ(MustYield(l), r.yield) << r.letter;
    EXPECT_EQ(ShowsColour(l), r.colour) << r.letter;
  }
  // not signal letters: junction link states (M m = w Z -), lower/upper case mix-ups, others
  for (char c : std::string("RMm=wZ-xS ")) {
    Light l = Light::kOff;
    EXPECT_FALSE(DecodeSignalLetter(c, &l)) << c;
  }
}

TEST(TrafficSim, PedestriansWalkOnSidewalks) {
  const auto net = Net("grid");
  TrafficSim sumo(Config("grid", 0, 20), *net);
  for (int i = 0; i < 100; ++i) sumo.Step();
  std::vector<Actor> actors;
  sumo.ReadActors(&actors);
  int walkers = 0;
  for (const Actor& a : actors) {
    ASSERT_EQ(a.kind, ActorKind::kPedestrian);
    ++walkers;
    if (a.lane >= 0) {
      EXPECT_TRUE(net->lanes()[a.lane].allows_pedestrian);
    }
  }
  EXPECT_GE(walkers, 15);
  EXPECT_EQ(sumo.pedestrian_count(), 20);
}

// The ego stands still in a one-lane street; a flow comes up behind it.
struct QueueResult {
  int behind_stopped = 0;  // vehicles stopped within 40 m behind the ego's position
  int past = 0;            // vehicles beyond the ego's position or downstream
};

QueueResult RunQueue(bool with_ego) {
  const auto net = Net("suburb");
  sim::RouteSpec r = Route("suburb", "J2K2", "K2C");
  r.start.pos_m = 100.0;
  r.traffic = "custom";
  r.vehicles = 0;
  r.flows = {{"J2K2", "K2C", 600.0}};
  const sim::WorldModel model = sim::BuildWorldModel(r, net);
  const int lane = net->FindLane("J2K2_1");
  const double ego_s = net->lanes()[lane].Project(model.start_pose.Position());
  std::vector<Actor> actors;
  const auto tally = [&](const std::vector<Actor>& actors) {
    QueueResult q;
    for (const Actor& a : actors) {
      if (a.lane < 0) continue;
      const int edge = net->lanes()[a.lane].edge;
      if (a.lane == lane) {
        const double s = net->lanes()[lane].Project(a.pose.Position());
        if (s > ego_s) ++q.past;
        if (s < ego_s && s > ego_s - 40.0 && a.speed_mps < 0.1) ++q.behind_stopped;
      } else if (net->edges()[edge].id == "K2C" || net->edges()[edge].function == map::EdgeFunction::kInternal) {
        ++q.past;
      }
    }
    return q;
  };
  if (with_ego) {
    sim::Simulation sim(model);
    agents::IdleAgent idle_agent;
    agents::AgentDriver idle(&idle_agent, model);
    for (int i = 0; i < 800; ++i) sim.Step(idle);  // 40 s
    return tally(sim.state().actors);
  }
  TrafficSim bare(model.traffic, *net);
  for (int i = 0; i < 800; ++i) bare.Step();
  bare.ReadActors(&actors);
  return tally(actors);
}

TEST(TrafficReactsToEgo, QueuesBehindAStoppedEgo) {
  const QueueResult with_ego = RunQueue(true);
  const QueueResult without = RunQueue(false);
  // without the ego, the flow drives on past its spot
  EXPECT_GE(without.past, 2);
  // with it, nobody gets past and a queue forms behind it
  EXPECT_EQ(with_ego.past, 0);
  EXPECT_GE(with_ego.behind_stopped, 2);
}

// A grid street of two lanes (A0B0), empty but for a flow of `vehicles_per_h` along it; the ego
// starts 60 m in.
sim::WorldModel TwoLaneStreetWithAFlow(const std::shared_ptr<const map::RoadNetwork>& net, double vehicles_per_h) {
  sim::RouteSpec r = Route("grid", "A0B0", "B0C0");
  r.start.pos_m = 60.0;
  r.traffic = "custom";
  r.vehicles = 0;
  r.flows = {{"A0B0", "B0C0", vehicles_per_h}};
  return sim::BuildWorldModel(r, net);
}

TEST(TrafficReactsToEgo, ChangesLanesAroundAStoppedEgo) {
  const auto net = Net("grid");
  const sim::WorldModel model = TwoLaneStreetWithAFlow(net, 900.0);
  sim::Simulation sim(model);
  agents::IdleAgent idle_agent;
  agents::AgentDriver idle(&idle_agent, model);
  const int ego_lane = model.path.segments().front().lane;
  const double ego_s = net->lanes()[ego_lane].Project(model.start_pose.Position());
  std::set<ActorHandle> overtook;
  std::set<ActorHandle> seen_behind_in_ego_lane;
  for (int i = 0; i < 1200; ++i) {
    sim.Step(idle);
    for (const Actor& a : sim.state().actors) {
      if (a.lane < 0 || net->lanes()[a.lane].edge != net->lanes()[ego_lane].edge) continue;
      const double s = net->lanes()[a.lane].Project(a.pose.Position());
      if (a.lane == ego_lane && s < ego_s) seen_behind_in_ego_lane.insert(a.handle);
      // passing the ego: beside it, on the other lane
      if (a.lane != ego_lane && std::abs(s - ego_s) < 3.0 && seen_behind_in_ego_lane.count(a.handle)) {
        overtook.insert(a.handle);
      }
      // nobody shares the ego's spot in its lane (centres 3 m apart at least)
      if (a.lane == ego_lane) {
        EXPECT_GT(std::abs(s - ego_s), 3.0) << "drove through the ego";
      }
    }
  }
  EXPECT_GE(overtook.size(), 1u) << "no vehicle changed lanes around the ego";
}

// The ego stands astride the two lanes of its street, half in each: SUMO maps it onto one of them,
// so its car-following sees it only there. The cars coming up on the other lane brake for it too
// (sim/ego_in_the_way.h), and none drives into it.
TEST(TrafficReactsToEgo, CarsOnEitherLaneStopForAnEgoAstrideThem) {
  const auto net = Net("grid");
  sim::WorldModel model = TwoLaneStreetWithAFlow(net, 1200.0);
  const int ego_lane = model.path.segments().front().lane;
  const int left = net->CarLaneBeside(ego_lane, true);
  ASSERT_GE(left, 0);
  // the ego's centre on the line between the two lanes
  const map::Lane& l0 = net->lanes()[ego_lane];
  const map::Lane& l1 = net->lanes()[left];
  const Vec2 between = 0.5 * (l0.PointAt(l0.Project(model.start_pose.Position())) +
                              l1.PointAt(l1.Project(model.start_pose.Position())));
  model.start_pose.x = between.x, model.start_pose.y = between.y;
  sim::Simulation sim(model);
  agents::IdleAgent idle_agent;
  agents::AgentDriver idle(&idle_agent, model);
  std::set<ActorHandle> stood_behind;
  for (int i = 0; i < 1200 && !sim.done(); ++i) {  // 60 s
    sim.Step(idle);
    for (const Actor& a : sim.state().actors) {
      const Vec2 b = sim.state().ego.pose.ToBody(a.pose.Position());
      if (a.speed_mps < 0.1 && b.x < -4.0 && b.x > -12.0) stood_behind.insert(a.handle);
    }
  }
  ASSERT_FALSE(sim.done()) << "ended at step " << sim.state().step << ", reason " << static_cast<int>(sim.state().end);
  EXPECT_EQ(sim.state().collisions, 0) << "a car drove into the ego";
  EXPECT_GE(stood_behind.size(), 2u) << "no queue behind the ego";
}

}  // namespace
}  // namespace roadschool::traffic
