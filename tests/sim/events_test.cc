// Scenario events happen where and when the suite says, the same way on every run: each type's
// actors are placed at its place on the route, start at its trigger (the ego's front passing it,
// or a simulated time), and do what the type says (stand, brake, swerve in, step out, run the red,
// come up from behind).

#include "roadschool/sim/events.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <set>

#include "roadschool/agents/builtin.h"
#include "roadschool/sim/world.h"
#include "test_util.h"

namespace roadschool::sim {
namespace {

using roadschool::testing::Net;
using roadschool::testing::Route;

ScenarioEvent Event(const std::string& type, double at_m) {
  ScenarioEvent e;
  e.type = type;
  e.at_m = at_m;
  e.source = "test.yaml:7: events[0]";
  return e;
}

RouteSpec With(RouteSpec r, const ScenarioEvent& e) {
  r.events = {e};
  return r;
}

// one run with the teacher: a callback sees every step's state; returns the final state's hash
struct Trace {
  std::vector<EventStatus> status;
  uint64_t hash = 0;
  int64_t steps = 0;
};
Trace Drive(const WorldModel& model, int64_t max_steps,
            const std::function<void(const WorldState&)>& each = nullptr, const std::string& agent = "teacher") {
  Simulation sim(model);
  auto a = agents::MakeAgent(agent);
  agents::AgentDriver driver(a.get(), model);
  for (int64_t i = 0; i < max_steps && !sim.done(); ++i) {
    sim.Step(driver);
    if (each) each(sim.state());
  }
  return {sim.state().events, sim.StateHash(), sim.state().step};
}

const Actor* Find(const WorldState& s, ActorHandle h) {
  for (const Actor& a : s.actors) {
    if (a.handle == h) return &a;
  }
  return nullptr;
}

// where an actor is along the route and across it
double AlongRoute(const WorldModel& m, const Actor& a, double* lat) {
  double dist;
  return m.path.ProjectWindow(a.pose.Position(), 0.0, m.path.length_m(), lat, &dist);
}

// the ego's front passed the trigger on the step the event started (it moves < 2 m a step)
void ExpectTriggeredAt(const PlannedEvent& e, const EventStatus& st) {
  ASSERT_TRUE(st.triggered) << e.spec.type;
  EXPECT_GE(st.triggered_route_m, e.trigger_m) << e.spec.type;
  EXPECT_LT(st.triggered_route_m, e.trigger_m + 2.0) << e.spec.type;
}

TEST(Events, ObstaclesStandOnTheRoutesLaneWhereTheSuiteSays) {
  struct Case {
    const char* type;
    RouteSpec route;
    size_t vehicles;
  };
  const std::vector<Case> cases = {
      {"ParkedObstacle", Route("grid", "W1A1", "D1E1"), 1},
      {"Accident", Route("grid", "W1A1", "D1E1"), 3},
      {"ConstructionObstacle", Route("grid", "W1A1", "D1E1"), 2},
      {"ParkedObstacleTwoWays", Route("suburb_overtaking", "K2K3", "K3J3"), 1},
      {"AccidentTwoWays", Route("suburb_overtaking", "K2K3", "K3J3"), 3},
      {"ConstructionObstacleTwoWays", Route("suburb_overtaking", "K2K3", "K3J3"), 2},
  };
  for (const Case& c : cases) {
    const double at = c.route.start.edge == "W1A1" ? 130.0 : 100.0;
    const WorldModel m = BuildWorldModel(With(c.route, Event(c.type, at)), Net(c.route.map));
    ASSERT_EQ(m.events.size(), 1u);
    const PlannedEvent& e = m.events[0];
    EXPECT_EQ(e.two_ways, std::string(c.type).find("TwoWays") != std::string::npos) << c.type;
    EXPECT_GE(e.side_lane, 0) << c.type;
    int stood = 0;
    const Trace t = Drive(m, 400, [&](const WorldState& s) {
      if (s.events[0].actors.size() != c.vehicles) return;
      for (ActorHandle h : s.events[0].actors) {
        const Actor* a = Find(s, h);
        if (!a) return;
        double lat;
        const double along = AlongRoute(m, *a, &lat);
        EXPECT_EQ(a->role, ActorRole::kObstacle) << c.type;
        EXPECT_GE(along, at - 0.5) << c.type;
        EXPECT_LE(along, e.end_m) << c.type;
        EXPECT_LT(std::abs(lat), 0.3) << c.type << ": on the route's lane";
        EXPECT_LT(a->speed_mps, 0.1) << c.type << ": standing";
      }
      ++stood;
    });
    EXPECT_GT(stood, 350) << c.type << ": in place from the start";
    EXPECT_TRUE(t.status[0].placed) << c.type;
  }
}

TEST(Events, BackgroundCarsDoNotQueueForGoodBehindAnObstacle) {
  // on SUMO's DRT town (held-out test drt_09), SUMO's cars cannot pass the accident by the
  // oncoming lane: without a remedy they queue before it for good, and the ego behind them never
  // reaches it. Those standing before it in its lane are taken out; the ego here stands (idle).
  RouteSpec r = With(Route("grid", "W1A1", "D1E1"), Event("AccidentTwoWays", 169.0));
  r.map = "sumo:tools/game/DRT/osm.net.xml";
  r.net_file = roadschool::testing::SumoFile("tools/game/DRT/osm.net.xml");
  r.start.edge = "-38915290#1";
  r.end.edge = "-142575710#0";
  r.traffic = "dense";
  r.seed = 2309;
  const WorldModel m = BuildWorldModel(r, std::make_shared<const map::RoadNetwork>(map::RoadNetwork::Load(r.net_file)));
  const PlannedEvent& e = m.events[0];
  std::map<ActorHandle, int> standing_steps;  // background cars' steps standing before it
  std::set<ActorHandle> came;                 // background cars that came within 60 m before it
  const Trace t = Drive(m, 1200, [&](const WorldState& s) {
    for (const Actor& a : s.actors) {
      if (a.role != ActorRole::kTraffic || a.kind != ActorKind::kVehicle) continue;
      double lat;
      const double along = AlongRoute(m, a, &lat);
      if (along < e.at_m - 60.0 || along > e.at_m || std::abs(lat) > 1.0) continue;
      came.insert(a.handle);
      if (a.speed_mps < 0.5) ++standing_steps[a.handle];
    }
  }, "idle");
  EXPECT_EQ(t.steps, 1200);
  EXPECT_GE(came.size(), 3u) << "traffic comes to the obstacle";
  for (const auto& [h, n] : standing_steps) EXPECT_LE(n, 2) << "car " << h << " stood before the obstacle";
}

TEST(Events, TheLeaderBrakesHardWhenTheEgoPassesAt) {
  ScenarioEvent ev = Event("HardBreakRoute", 120.0);
  ev.decel_mps2 = 6.0;
  const WorldModel m = BuildWorldModel(With(Route("grid", "W1A1", "D1E1"), ev), Net("grid"));
  const PlannedEvent& e = m.events[0];
  EXPECT_DOUBLE_EQ(e.trigger_m, 120.0);
  double prev = -1.0, hardest = 0.0, speed_at_trigger = -1.0;
  bool stood = false;
  const Trace t = Drive(m, 1200, [&](const WorldState& s) {
    const Actor* a = s.events[0].actors.empty() ? nullptr : Find(s, s.events[0].actors[0]);
    if (!a) return;
    if (s.events[0].triggered) {
      if (speed_at_trigger < 0) speed_at_trigger = a->speed_mps;
      if (prev >= 0) hardest = std::max(hardest, (prev - a->speed_mps) / m.dt_s);
      stood |= a->speed_mps < 0.05;
    }
    prev = a->speed_mps;
  });
  ExpectTriggeredAt(e, t.status[0]);
  EXPECT_EQ(t.status[0].outcome, "the leader braked");
  EXPECT_GT(speed_at_trigger, 5.0) << "the leader was driving when it braked";
  EXPECT_NEAR(hardest, 6.0, 0.3) << "at the deceleration the suite gives";
  EXPECT_TRUE(stood);
}

// a cut-in's car starts beside the route and ends on the ego's lane, ahead of it
void ExpectCutIn(double lat_start, double lat_nearest, double min_ahead) {
  EXPECT_GT(std::abs(lat_start), 2.5) << "it started on the lane beside";
  EXPECT_LT(lat_nearest, 0.3) << "it came onto the ego's lane";
  EXPECT_GT(min_ahead, 0.0) << "ahead of the ego's front";
}

TEST(Events, StaticCutInPullsIntoTheEgosLaneWhenTheEgoIsNear) {
  const WorldModel m = BuildWorldModel(With(Route("grid", "W1A1", "D1E1"), Event("StaticCutIn", 130.0)), Net("grid"));
  const PlannedEvent& e = m.events[0];
  EXPECT_DOUBLE_EQ(e.trigger_m, 130.0 - 15.0);
  double lat_start = 0, lat_end = 99, min_ahead = 1e9;
  bool moved_before = false;
  const Trace t = Drive(m, 4000, [&](const WorldState& s) {
    const Actor* a = s.events[0].actors.empty() ? nullptr : Find(s, s.events[0].actors[0]);
    if (!a) return;
    double lat;
    const double along = AlongRoute(m, *a, &lat);
    if (!s.events[0].triggered) {
      lat_start = lat;
      moved_before |= a->speed_mps > 0.05;
      return;
    }
    if (!s.events[0].done) {
      lat_end = std::min(lat_end, std::abs(lat));
      min_ahead = std::min(min_ahead, along - 0.5 * a->length_m - (s.route_s_m + 0.5 * m.vehicle.length_m));
    }
  });
  ExpectTriggeredAt(e, t.status[0]);
  EXPECT_FALSE(moved_before) << "it stood until the trigger";
  ExpectCutIn(lat_start, lat_end, min_ahead);
}

TEST(Events, HighwayCutInSwervesInAtTheGap) {
  ScenarioEvent ev = Event("HighwayCutIn", 700.0);
  ev.gap_m = 8.0;
  const WorldModel m = BuildWorldModel(With(Route("highway", "ASfAS", "EB2"), ev), Net("highway"));
  const PlannedEvent& e = m.events[0];
  double lat_first = 0, lat_end = 99, gap_first = -1, min_ahead = 1e9;
  const Trace t = Drive(m, 3000, [&](const WorldState& s) {
    if (s.events[0].actors.empty()) return;
    const Actor* a = Find(s, s.events[0].actors[0]);
    if (!a) return;
    double lat;
    const double ahead = AlongRoute(m, *a, &lat) - 0.5 * a->length_m - (s.route_s_m + 0.5 * m.vehicle.length_m);
    if (gap_first < 0) lat_first = lat, gap_first = ahead;
    lat_end = std::min(lat_end, std::abs(lat));
    min_ahead = std::min(min_ahead, ahead);
  });
  ExpectTriggeredAt(e, t.status[0]);
  EXPECT_TRUE(t.status[0].placed);
  EXPECT_NEAR(gap_first, 8.0, 3.0) << "it appears beside, its rear the gap ahead of the ego's front";
  ExpectCutIn(lat_first, lat_end, min_ahead);
}

TEST(Events, APedestrianStepsOutFromBehindParkedCarsAcrossTheEgosLane) {
  for (const char* type : {"DynamicObjectCrossing", "ParkingCrossingPedestrian"}) {
    const WorldModel m = BuildWorldModel(With(Route("grid", "W1A1", "D1E1"), Event(type, 130.0)), Net("grid"));
    const PlannedEvent& e = m.events[0];
    EXPECT_DOUBLE_EQ(e.trigger_m, 130.0 - 25.0);
    double lat_before = 0, lat_max = -99, speed = 0;
    size_t parked = 0;
    bool hidden = false;
    const Trace t = Drive(m, 1200, [&](const WorldState& s) {
      parked = 0;
      for (const Actor& a : s.actors) parked += a.role == ActorRole::kObstacle;
      const Actor* p = s.events[0].actors.empty() ? nullptr : Find(s, s.events[0].actors[0]);
      if (!p) return;
      EXPECT_EQ(p->kind, ActorKind::kPedestrian);
      double lat;
      const double along = AlongRoute(m, *p, &lat);
      if (!s.events[0].triggered) {
        lat_before = lat;
        // on the kerb, just past the parked car's front, by the route at `at`
        hidden = std::abs(along - 130.0) < 1.5;
        return;
      }
      lat_max = std::max(lat_max, lat);
      if (lat > -1.0 && lat < 1.0) speed = p->speed_mps;
    });
    ExpectTriggeredAt(e, t.status[0]);
    EXPECT_TRUE(hidden) << type;
    EXPECT_LT(lat_before, -2.0) << type << ": it waited off the ego's lane, on the right";
    EXPECT_GT(lat_max, 2.0) << type << ": it crossed the ego's lane";
    EXPECT_NEAR(speed, 1.8, 1e-6) << type << ": at the walking speed";
    EXPECT_EQ(parked, std::string(type) == "DynamicObjectCrossing" ? 1u : 2u) << type;
  }
}

TEST(Events, ACrossingCarRunsItsRedAsTheEgoArrivesOnGreen) {
  const WorldModel m = BuildWorldModel(With(Route("grid", "W1A1", "D1E1"), Event("OppositeVehicleRunningRedLight", 200.0)),
                                       Net("grid"));
  const PlannedEvent& e = m.events[0];
  ASSERT_GE(e.junction, 0);
  const map::JunctionEntry& j = m.path.junctions()[e.junction];
  const map::Connection& link = m.net->connections()[e.foe_connection];
  EXPECT_EQ(m.net->lanes()[link.from_lane].edge >= 0, true);
  bool ran_red = false, ego_green = false;
  const Trace t = Drive(m, 1500, [&](const WorldState& s) {
    if (!s.events[0].triggered || s.events[0].done) return;
    ego_green |= MustStop(LinkState(s.lights, j.tl, j.link_index)) == false;
    const Actor* a = s.events[0].actors.empty() ? nullptr : Find(s, s.events[0].actors[0]);
    if (!a || a->lane < 0) return;
    const bool inside = std::find(link.via.begin(), link.via.end(), a->lane) != link.via.end();
    if (inside && MustStop(LinkState(s.lights, link.tl, link.link_index))) ran_red = true;
  });
  ExpectTriggeredAt(e, t.status[0]);
  EXPECT_TRUE(t.status[0].placed);
  EXPECT_TRUE(ego_green) << "the ego's link shows green while it comes";
  EXPECT_TRUE(ran_red) << "the crossing car drove into the junction on its red";
}

TEST(Events, ACrossingCarIgnoresItsStopAsTheEgoArrivesWithTheRightOfWay) {
  // suburb's Main Street has the right of way at J2; Elm Street stops there
  const WorldModel m = BuildWorldModel(With(Route("suburb", "WJ1", "J3E"), Event("OppositeVehicleTakingPriority", 400.0)),
                                       Net("suburb"));
  const PlannedEvent& e = m.events[0];
  ASSERT_GE(e.junction, 0);
  EXPECT_EQ(m.path.junctions()[e.junction].junction, "J2");
  const map::Connection& link = m.net->connections()[e.foe_connection];
  double slowest_before = 1e9;
  bool entered = false;
  const Trace t = Drive(m, 3000, [&](const WorldState& s) {
    const Actor* a = s.events[0].actors.empty() ? nullptr : Find(s, s.events[0].actors[0]);
    if (!a || a->lane < 0 || entered) return;
    entered = std::find(link.via.begin(), link.via.end(), a->lane) != link.via.end();
    if (!entered) slowest_before = std::min(slowest_before, a->speed_mps);
  });
  ExpectTriggeredAt(e, t.status[0]);
  EXPECT_TRUE(entered) << "it drove into the junction";
  EXPECT_GT(slowest_before, 5.0) << "without stopping at its line (link state " << link.state << ")";
  EXPECT_NE(link.state, 'M') << "its link is a minor one: it had to give way";
}

TEST(Events, TheAmbulanceComesUpFromBehindOnTheEgosLane) {
  ScenarioEvent ev = Event("YieldToEmergencyVehicle", 290.0);
  ev.distance_m = 60.0;
  const WorldModel m = BuildWorldModel(With(Route("grid", "W1A1", "D1E1"), ev), Net("grid"));
  const PlannedEvent& e = m.events[0];
  double first_behind = -1, first_lat = 99, closest = 1e9;
  const Trace t = Drive(m, 2000, [&](const WorldState& s) {
    const Actor* a = s.events[0].actors.empty() ? nullptr : Find(s, s.events[0].actors[0]);
    if (!a) return;
    EXPECT_EQ(a->role, ActorRole::kEmergency);
    double lat;
    const double behind = (s.route_s_m + 0.5 * m.vehicle.length_m) - (AlongRoute(m, *a, &lat) + 0.5 * a->length_m);
    if (first_behind < 0) first_behind = behind, first_lat = lat;
    closest = std::min(closest, behind);
  });
  ExpectTriggeredAt(e, t.status[0]);
  EXPECT_NEAR(first_behind, 60.0, 3.0) << "it starts `distance` behind the ego's front";
  EXPECT_LT(std::abs(first_lat), 0.3) << "on the ego's lane";
  EXPECT_LT(closest, 15.0) << "it came up behind the ego";
  EXPECT_TRUE(t.status[0].outcome == "made room" || t.status[0].outcome == "failed to yield") << t.status[0].outcome;
}

TEST(Events, ATimeTriggerStartsTheEventAtThatSimulatedTime) {
  ScenarioEvent ev = Event("YieldToEmergencyVehicle", 200.0);
  ev.trigger_time_s = 4.0;
  ev.distance_m = 30.0;
  const WorldModel m = BuildWorldModel(With(Route("grid", "W1A1", "D1E1"), ev), Net("grid"));
  const Trace t = Drive(m, 200);
  ASSERT_TRUE(t.status[0].triggered);
  EXPECT_NEAR(t.status[0].triggered_s, 4.0, 1e-9);
}

TEST(Events, TwoRunsOfAnEventRouteAreIdentical) {
  RouteSpec r = Route("grid", "W1A1", "D1E1", 5);
  r.traffic = "regular";
  r.pedestrians = "low";
  r.events = {Event("StaticCutIn", 130.0), Event("DynamicObjectCrossing", 300.0)};
  const WorldModel m = BuildWorldModel(r, Net("grid"));
  const Trace a = Drive(m, 5000), b = Drive(m, 5000);
  EXPECT_EQ(a.hash, b.hash);
  ASSERT_EQ(a.status.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(a.status[i].triggered_s, b.status[i].triggered_s);
    EXPECT_EQ(a.status[i].outcome, b.status[i].outcome);
    EXPECT_TRUE(a.status[i].triggered) << i;
  }
}

TEST(Events, BadPlacesAreOneLineErrorsNamingTheEvent) {
  const auto fails = [](const RouteSpec& r, const std::string& part) {
    try {
      BuildWorldModel(r, Net(r.map));
      ADD_FAILURE() << "accepted: " << part;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("test.yaml:7: events[0]"), std::string::npos) << msg;
      EXPECT_NE(msg.find(part), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  };
  const RouteSpec grid = Route("grid", "W1A1", "D1E1");
  fails(With(grid, Event("ParkedObstacle", 5000.0)), "off the route");
  fails(With(grid, Event("Teleport", 50.0)), "unknown event type");
  // a one-lane street has no lane beside to go round by, nor to make room on
  const RouteSpec street = Route("suburb", "K2K3", "K3J3");
  fails(With(street, Event("ParkedObstacle", 100.0)), "no lane beside");
  fails(With(street, Event("YieldToEmergencyVehicle", 150.0)), "no lane beside");
  // a two-lane road one way has no oncoming lane beside the ego's
  fails(With(Route("highway", "ASfAS", "EB2"), Event("ParkedObstacleTwoWays", 700.0)), "no oncoming lane");
  // the runner needs a signalled junction after `at`; Taking Priority an unsignalled one
  fails(With(Route("suburb", "K2K3", "K3J3"), Event("OppositeVehicleRunningRedLight", 200.0)), "");
  fails(With(grid, Event("OppositeVehicleTakingPriority", 100.0)), "");
  // an obstacle needs room to go round it: the lane to go round by beside the route before it
  fails(With(grid, Event("ParkedObstacle", 10.0)), "stands 10.0 m after the route's start");
  RouteSpec acosta = Route("grid", "W1A1", "D1E1");  // Bologna's Acosta: one lane on 21b, two after it
  acosta.map = "sumo:tools/sumolib/scenario/scenarios/RealWorld/acosta/acosta_buslanes.net.xml";
  acosta.net_file = roadschool::testing::SumoFile(acosta.map.substr(5));
  acosta.start.edge = "21b";
  acosta.end.edge = "49";
  const auto acosta_net = std::make_shared<const map::RoadNetwork>(map::RoadNetwork::Load(acosta.net_file));
  try {
    BuildWorldModel(With(acosta, Event("ParkedObstacle", 134.0)), acosta_net);
    ADD_FAILURE() << "accepted an obstacle with no room to go round it";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the lane to go round by begins 16.0 m before the obstacle (on '21b' there "
                                         "is none; at least 25 m needed); move `at` on"), std::string::npos) << e.what();
  }
  EXPECT_EQ(BuildWorldModel(With(acosta, Event("ParkedObstacle", 150.0)), acosta_net).events.size(), 1u);
  ScenarioEvent late = Event("StaticCutIn", 130.0);
  late.trigger_route_m = 4000.0;
  fails(With(grid, late), "past the route's end");
}

}  // namespace
}  // namespace roadschool::sim
