#include "roadschool/io/suite.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "roadschool/traffic/traffic.h"

#include "test_util.h"

namespace roadschool::io {
namespace {

namespace fs = std::filesystem;

// writes a suite into a temporary folder (removed when the tests end) and returns its path
std::string Write(const std::string& name, const std::string& text) {
  static const roadschool::testing::ScratchDir dir("suite_test");
  const fs::path file = dir / name;
  std::ofstream(file) << text;
  return file.string();
}

// comma lists (--conditions, --cameras, student:A,B): every field, empty ones too
TEST(SplitCommas, GivesEveryFieldEmptyOnesToo) {
  EXPECT_EQ(SplitCommas("a,b"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(SplitCommas("a"), (std::vector<std::string>{"a"}));
  EXPECT_EQ(SplitCommas(""), (std::vector<std::string>{""}));
  EXPECT_EQ(SplitCommas("a,,b,"), (std::vector<std::string>{"a", "", "b", ""}));
}

// the error of loading `text`, or "" if it loads
std::string ErrorOf(const std::string& text) {
  const std::string file = Write("s.yaml", text);
  try {
    LoadSuite(file);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kGood = R"(suite: t
routes:
  - id: a
    map: grid
    start: {edge: A0B0}
    end: {edge: B1C1}
)";

TEST(LoadSuite, LoadsAGoodSuiteWithDefaults) {
  const Suite s = LoadSuite(Write("good.yaml", kGood));
  ASSERT_EQ(s.routes.size(), 1u);
  const auto& r = s.routes[0];
  EXPECT_EQ(r.traffic, "regular");
  EXPECT_EQ(r.pedestrians, "low");
  EXPECT_EQ(r.condition, "clear_noon");
  EXPECT_EQ(r.time_limit.policy, "leaderboard");
  EXPECT_NE(s.NetworkOf(r), nullptr);
}

TEST(LoadSuite, DefaultsAndExplicitTraffic) {
  const Suite s = LoadSuite(Write("d.yaml", R"(suite: t
defaults: {map: grid, traffic: dense, pedestrians: high, condition: night, seed: 4}
routes:
  - {id: a, start: {edge: A0B0}, end: {edge: B1C1}}
  - id: b
    start: {x: 50, y: -3}
    end: {edge: B1C1, pos: 20}
    traffic: {vehicles: 7, flows: [{from: A0B0, to: B1C1, per_hour: 300}]}
    pedestrians: 3
    time_limit: {policy: fixed, seconds: 60}
)"));
  ASSERT_EQ(s.routes.size(), 2u);
  EXPECT_EQ(s.routes[0].traffic, "dense");
  EXPECT_EQ(s.routes[0].condition, "night");
  EXPECT_EQ(s.routes[0].seed, 4u);
  EXPECT_EQ(s.routes[1].vehicles, 7);
  ASSERT_EQ(s.routes[1].flows.size(), 1u);
  EXPECT_EQ(s.routes[1].pedestrian_count, 3);
  EXPECT_TRUE(s.routes[1].start.has_xy);
  EXPECT_EQ(s.routes[1].time_limit.fixed_s, 60.0);
}

// one route on grid (lines: 3 id, 4 map, then the extra lines, then start and end)
std::string R(const std::string& extra, const std::string& start = "{edge: A0B0}",
              const std::string& end = "{edge: B1C1}") {
  return "suite: t\nroutes:\n  - id: a\n    map: grid\n" + extra + "    start: " + start + "\n    end: " + end + "\n";
}
// the same route with another id (line 3)
std::string Id(const std::string& id) {
  return "suite: t\nroutes:\n  - id: " + id + "\n    map: grid\n    start: {edge: A0B0}\n    end: {edge: B1C1}\n";
}

struct BadCase {
  const char* name;
  std::string text;
  const char* line;     // "file:LINE" expected in the message
  const char* mention;  // a word the message must name (the key or value)
};

class LoadSuiteErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(LoadSuiteErrors, NamesFileLineAndKey) {
  const BadCase& c = GetParam();
  const std::string err = ErrorOf(c.text);
  ASSERT_FALSE(err.empty()) << c.name << " was accepted";
  EXPECT_NE(err.find(std::string("s.yaml:") + c.line + ":"), std::string::npos) << err;
  EXPECT_NE(err.find(c.mention), std::string::npos) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos) << "one line: " << err;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, LoadSuiteErrors,
    ::testing::Values(
        BadCase{"unknown_key", "suite: t\nroutes:\n  - id: a\n    map: grid\n    trafic: dense\n"
                               "    start: {edge: A0B0}\n    end: {edge: B1C1}\n", "5", "trafic"},
        BadCase{"bad_signals", "suite: t\nroutes:\n  - id: a\n    map: grid\n    signals: rebuild\n"
                               "    start: {edge: A0B0}\n    end: {edge: B1C1}\n", "5", "signals: unknown value 'rebuild'"},
        BadCase{"unknown_top_key", "suite: t\nrootes: []\n", "2", "rootes"},
        BadCase{"wrong_type", "suite: t\nroutes:\n  - id: a\n    map: grid\n    seed: many\n"
                              "    start: {edge: A0B0}\n    end: {edge: B1C1}\n", "5", "seed"},
        BadCase{"bad_density", "suite: t\nroutes:\n  - id: a\n    map: grid\n    traffic: jammed\n"
                               "    start: {edge: A0B0}\n    end: {edge: B1C1}\n", "5", "jammed"},
        BadCase{"unknown_map", "suite: t\nroutes:\n  - id: a\n    map: atlantis\n"
                               "    start: {edge: A0B0}\n    end: {edge: B1C1}\n", "4", "atlantis"},
        BadCase{"unknown_edge", "suite: t\nroutes:\n  - id: a\n    map: grid\n"
                                "    start: {edge: NOPE}\n    end: {edge: B1C1}\n", "5", "NOPE"},
        BadCase{"unreachable", "suite: t\nroutes:\n  - id: a\n    map: grid\n"
                               "    start: {edge: A0B0}\n    end: {edge: A0B0, pos: 1}\n", "3", "behind"},
        BadCase{"condition", "suite: t\nroutes:\n  - id: a\n    map: grid\n    condition: disco\n"
                             "    start: {edge: A0B0}\n    end: {edge: B1C1}\n", "5", "disco"},
        BadCase{"duplicate_id", "suite: t\nroutes:\n  - {id: a, map: grid, start: {edge: A0B0}, end: {edge: B1C1}}\n"
                                "  - {id: a, map: grid, start: {edge: A0B0}, end: {edge: B1C1}}\n", "4", "twice"},
        BadCase{"bad_place", "suite: t\nroutes:\n  - id: a\n    map: grid\n    start: {pos: 3}\n"
                             "    end: {edge: B1C1}\n", "5", "start"},
        // route ids name files: plain file names only (issue 27: ../../escaped wrote outside --out)
        BadCase{"id_traversal", Id("../../escaped"), "3", "not a plain file name"},
        BadCase{"id_slash", Id("a/b"), "3", "letters, digits"},
        BadCase{"id_backslash", Id("'a\\\\b'"), "3", "not a plain file name"},
        BadCase{"id_empty", Id("\"\""), "3", "empty"},
        BadCase{"id_leading_dot", Id(".hidden"), "3", "not starting with '.'"},
        BadCase{"id_control", Id("\"a\\tb\""), "3", "control character"},
        BadCase{"id_space", Id("'a b'"), "3", "not a plain file name"},
        // every number finite and in range (issue 27: pos .nan crashed SUMO, seconds .nan every route)
        BadCase{"pos_nan", R("", "{edge: A0B0, pos: .nan}"), "5", "start.pos"},
        BadCase{"pos_inf", R("", "{edge: A0B0}", "{edge: B1C1, pos: .inf}"), "6", "end.pos"},
        BadCase{"pos_negative", R("", "{edge: A0B0, pos: -1}"), "5", "start.pos"},
        BadCase{"pos_beyond_edge", R("", "{edge: A0B0}", "{edge: B1C1, pos: 5000}"), "6", "beyond the end"},
        BadCase{"x_nan", R("", "{x: .nan, y: 0}"), "5", "start.x"},
        BadCase{"y_huge", R("", "{edge: A0B0}", "{x: 0, y: 1e300}"), "6", "end.y"},
        BadCase{"seconds_nan", R("    time_limit: {policy: fixed, seconds: .nan}\n"), "5", "time_limit.seconds"},
        BadCase{"seconds_huge", R("    time_limit: {policy: fixed, seconds: 1e308}\n"), "5", "86400"},
        BadCase{"seconds_per_m_inf", R("    time_limit: {seconds_per_m: .inf}\n"), "5", "seconds_per_m"},
        BadCase{"seconds_per_m_total", R("    time_limit: {seconds_per_m: 99, initial_s: 86000}\n"), "3", "time limit"},
        BadCase{"initial_nan", R("    time_limit: {initial_s: .nan}\n"), "5", "initial_s"},
        BadCase{"per_hour_nan", R("    traffic: {flows: [{from: A0B0, to: B1C1, per_hour: .nan}]}\n"), "5", "per_hour"},
        BadCase{"vehicles_huge", R("    traffic: {vehicles: 100000000}\n"), "5", "traffic.vehicles"},
        BadCase{"pedestrians_huge", R("    pedestrians: 99999999999\n"), "5", "pedestrians"},
        BadCase{"seed_negative", R("    seed: -3\n"), "5", "seed"},
        BadCase{"seed_too_big", R("    seed: 99999999999999999999999\n"), "5", "seed"},
        // odd suites (issue 27: the last of two keys won; a 1 m route scored Perfect)
        BadCase{"duplicate_key", R("    map: suburb\n"), "5", "'map' is given twice in route"},
        BadCase{"duplicate_top_key", "suite: t\nsuite: u\nroutes: []\n", "2", "'suite' is given twice"},
        BadCase{"duplicate_place_key", R("", "{edge: A0B0, edge: B1C1}"), "5", "'edge' is given twice in start"},
        BadCase{"duplicate_flow_key", R("    traffic: {flows: [{from: A0B0, to: B1C1, to: A0B0, per_hour: 60}]}\n"), "5", "'to' is given twice"},
        BadCase{"short_route", R("", "{edge: A0B0, pos: 10}", "{edge: A0B0, pos: 15}"), "3", "route a: start and end are 5.0 m apart"},
        BadCase{"key_not_a_word", "suite: t\n? [a, b]\n: c\nroutes: []\n", "2", "plain word"},
        BadCase{"map_control", "suite: t\nroutes:\n  - id: a\n    map: \"gr\\nid\"\n    start: {edge: A0B0}\n    end: {edge: B1C1}\n", "4", "control character"},
        BadCase{"flow_in_defaults", "suite: t\ndefaults: {traffic: {flows: [{from: A0B0, to: NOPE, per_hour: 60}]}}\n"
                                    "routes:\n  - {id: a, map: grid, start: {edge: A0B0}, end: {edge: B1C1}}\n",
                "2", "no car route from 'A0B0' to 'NOPE'"},
        // scenario events (issue 22): a type, keys, a trigger and a place the route has
        BadCase{"event_unknown_type", R("    events: [{type: Teleport, at: 10}]\n"), "5", "unknown event type 'Teleport'"},
        BadCase{"event_key_not_taken", R("    events: [{type: ParkedObstacle, at: 30, decel: 3}]\n"), "5", "takes no 'decel'"},
        BadCase{"event_unknown_key", R("    events: [{type: ParkedObstacle, at: 30, colour: red}]\n"), "5", "unknown key 'colour'"},
        BadCase{"event_no_type", R("    events: [{at: 30}]\n"), "5", "missing key 'type'"},
        BadCase{"event_no_at", R("    events: [{type: StaticCutIn}]\n"), "5", "missing key 'at'"},
        BadCase{"event_two_triggers", R("    events: [{type: StaticCutIn, at: 30, trigger: {route_m: 1, time_s: 2}}]\n"), "5",
                "not both"},
        BadCase{"event_trigger_empty", R("    events: [{type: StaticCutIn, at: 30, trigger: {}}]\n"), "5", "route_m"},
        BadCase{"event_not_list", R("    events: {type: StaticCutIn}\n"), "5", "list of events"},
        BadCase{"event_off_route", R("    events: [{type: ParkedObstacle, at: 5000}]\n"), "5", "off the route"},
        BadCase{"event_speed_nan", R("    events: [{type: HighwayCutIn, at: 30, speed: .nan}]\n"), "5", "events[0].speed"},
        BadCase{"event_second_bad", R("    events:\n      - {type: StaticCutIn, at: 60}\n      - {type: Flood, at: 60}\n"), "7",
                "events[1].type"},
        BadCase{"event_cannot_place", R("    events: [{type: YieldToEmergencyVehicle, at: 30, distance: 400}]\n"), "5",
                "behind the route's start"},
        BadCase{"bad_yaml", "suite: t\nroutes: [\n", "3", "YAML"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(LoadSuite, ReadsEventsWithTheirKeysAndTriggers) {
  const Suite s = LoadSuite(Write("events.yaml", R("    events:\n"
                                                   "      - {type: StaticCutIn, at: 60, side: right, distance: 12}\n"
                                                   "      - {type: HardBreakRoute, at: 80, decel: 5.5, trigger: {time_s: 9}}\n")));
  ASSERT_EQ(s.routes[0].events.size(), 2u);
  const sim::ScenarioEvent& a = s.routes[0].events[0];
  EXPECT_EQ(a.type, "StaticCutIn");
  EXPECT_EQ(a.at_m, 60.0);
  EXPECT_EQ(a.side, "right");
  EXPECT_EQ(a.distance_m, 12.0);
  EXPECT_NE(a.source.find("events.yaml:6: events[0]"), std::string::npos) << a.source;
  const sim::ScenarioEvent& b = s.routes[0].events[1];
  EXPECT_EQ(b.decel_mps2, 5.5);
  EXPECT_EQ(b.trigger_time_s, 9.0);
  EXPECT_LT(b.trigger_route_m, 0.0);
}

// a network whose signal never switches: a warning naming the signal and its phase, and the key
// that gives it SUMO's default timing, which then switches within a cycle
std::string FrozenSuite(const std::string& signals) {
  static const roadschool::testing::ScratchDir dir("suite_test_frozen");
  roadschool::testing::FrozenGrid(dir / "frozen.net.xml", 10000);
  const std::string file = (dir / "frozen.yaml").string();
  std::ofstream(file) << "suite: f\nroutes:\n  - id: a\n    map: frozen.net.xml\n" << signals
                      << "    start: {edge: A0B0}\n    end: {edge: B1C1}\n";
  return file;
}

// the distinct states signal `id` shows over `seconds` of simulated time
int StatesShown(const sim::WorldModel& m, const std::string& id, double seconds) {
  traffic::TrafficSim sumo(m.traffic, *m.net);
  std::set<std::vector<Light>> seen;
  std::vector<LightState> lights;
  for (int i = 0; i * m.dt_s < seconds; ++i) {
    sumo.Step();
    sumo.ReadLights(&lights);
    for (const LightState& l : lights) {
      if (l.id == id) seen.insert(l.state);
    }
  }
  return static_cast<int>(seen.size());
}

TEST(LoadSuite, WarnsOfASignalThatNeverSwitches) {
  const Suite s = LoadSuite(FrozenSuite(""));
  ASSERT_EQ(s.warnings.size(), 1u);
  const std::string& w = s.warnings[0];
  EXPECT_NE(w.find("frozen.yaml:4: map 'frozen.net.xml': signal 'A0' (program '0') stays in phase 0"), std::string::npos) << w;
  EXPECT_NE(w.find("for 10000 s"), std::string::npos) << w;
  EXPECT_NE(w.find("signals: default_timing"), std::string::npos) << w;
  EXPECT_TRUE(LoadSuite(Write("g.yaml", kGood)).warnings.empty());
  const sim::WorldModel m = sim::BuildWorldModel(s.routes[0], s.NetworkOf(s.routes[0]));
  EXPECT_TRUE(m.traffic.signal_programs.empty());
  EXPECT_EQ(StatesShown(m, "A0", 120.0), 1);  // frozen: one state for two minutes
}

TEST(LoadSuite, DefaultTimingGivesAFrozenSignalSumosDefaultProgram) {
  const Suite s = LoadSuite(FrozenSuite("    signals: default_timing\n"));
  EXPECT_TRUE(s.warnings.empty());
  const sim::WorldModel m = sim::BuildWorldModel(s.routes[0], s.NetworkOf(s.routes[0]));
  EXPECT_EQ(m.traffic.signal_programs, std::vector<std::string>{"A0"});
  EXPECT_TRUE(fs::is_regular_file(m.traffic.signal_programs_file));
  EXPECT_EQ(StatesShown(m, "A0", 120.0), 10);  // netconvert's program: 10 phases in a 90 s cycle
}

TEST(LoadSuite, MissingFileNamesIt) {
  try {
    LoadSuite("no/such/suite.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/suite.yaml"), std::string::npos);
  }
}

TEST(LoadSuite, EveryShippedSuiteLoads) {
  int suites = 0;
  for (const auto& entry : fs::directory_iterator(roadschool::testing::Source("scenarios"))) {
    if (entry.path().extension() != ".yaml") continue;
    const Suite s = LoadSuite(entry.path().string());
    EXPECT_FALSE(s.routes.empty()) << entry.path();
    ++suites;
  }
  EXPECT_GE(suites, 4);  // smoke, train, val, test (and bench)
}

// issue 23: the held-out test to report: >= 60 routes on >= 3 towns outside train, >= 2 of them
// OpenStreetMap-derived networks shipped with SUMO, events on most routes, held-out conditions
TEST(LoadSuite, HeldoutTestIsLargeOnUnseenRealTowns) {
  const Suite train = LoadSuite(roadschool::testing::Source("scenarios/train.yaml"));
  const Suite held = LoadSuite(roadschool::testing::Source("scenarios/heldout.yaml"));
  std::set<std::string> train_towns, towns, sumo_towns;
  for (const auto& r : train.routes) train_towns.insert(r.net_file);
  size_t with_events = 0;
  for (const auto& r : held.routes) {
    EXPECT_EQ(train_towns.count(r.net_file), 0u) << r.id;
    EXPECT_EQ(r.map.find("A10KW"), std::string::npos) << "kept unseen for a blind check";
    EXPECT_EQ(r.map.find("bs3d"), std::string::npos) << "kept unseen for a blind check";
    EXPECT_NE(r.condition, "clear_noon") << r.id;
    towns.insert(r.net_file);
    if (r.map.rfind("sumo:", 0) == 0) sumo_towns.insert(r.map);
    with_events += !r.events.empty();
  }
  EXPECT_GE(held.routes.size(), 60u);
  EXPECT_GE(towns.size(), 3u);
  EXPECT_GE(sumo_towns.size(), 2u);
  EXPECT_GT(2 * with_events, held.routes.size());
}

TEST(LoadSuite, TestTownIsNotInTrain) {
  const Suite train = LoadSuite(roadschool::testing::Source("scenarios/train.yaml"));
  const Suite test = LoadSuite(roadschool::testing::Source("scenarios/test.yaml"));
  for (const auto& t : test.routes) {
    for (const auto& r : train.routes) EXPECT_NE(t.map, r.map) << t.id << " shares its town with " << r.id;
  }
}

TEST(LoadSuite, WarnsOfARouteThatTurnsAround) {
  // SUMO's router turns around at the end of 142575704#14 on DRT's network, where it is fastest
  const std::string head =
      "suite: u\nroutes:\n"
      "  - {id: u, map: \"sumo:tools/game/DRT/osm.net.xml\", start: {edge: \"143308552#1\"}, end: {edge: ";
  const Suite turns = LoadSuite(Write("turns.yaml", head + "\"-142575704#14\"}}\n"));
  ASSERT_EQ(turns.warnings.size(), 1u);
  const std::string& w = turns.warnings[0];
  EXPECT_NE(w.find("turns.yaml:3: route u turns around at junction '1560223464' (edge '142575704#14' to "
                   "'-142575704#14')"), std::string::npos) << w;
  EXPECT_NE(w.find("give the route a waypoint or another end"), std::string::npos) << w;
  EXPECT_TRUE(LoadSuite(Write("ahead.yaml", head + "\"142575704#14\"}}\n")).warnings.empty());
}

TEST(LoadSuite, WarnsOfARouteOverAnEdgeShorterThanAStep) {
  // DRT's Rudower Chaussee has a 0.20 m edge between two junctions (SUMO aborted a run there)
  const Suite s = LoadSuite(Write("tiny.yaml",
                                  "suite: t\nroutes:\n"
                                  "  - {id: t, map: \"sumo:tools/game/DRT/osm.net.xml\", start: {edge: \"-142575688#0\"}, "
                                  "end: {edge: \"143308552#1\"}}\n"));
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("tiny.yaml:3: route t crosses edge '143308542#13' of 0.20 m"), std::string::npos)
      << s.warnings[0];
}

}  // namespace
}  // namespace roadschool::io
