// The leaderboard: ranking, markdown, and the HTML page as headless Chromium renders it.

#include "roadschool/eval/leaderboard.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "roadschool/eval/results.h"
#include "test_util.h"

namespace roadschool::eval {
namespace {

namespace fs = std::filesystem;

RouteRecord Record(int index, const std::string& name, double route, std::vector<EventType> events) {
  RouteRecord r;
  r.index = index;
  r.route_id = "RouteScenario_" + std::to_string(index) + "_rep0";
  r.route_name = name;
  r.town = "grid";
  r.weather = "clear_noon";
  r.route_length_m = 500.0;
  for (EventType t : events) {
    Event e;
    e.type = t;
    e.message = EventName(t);
    r.events.push_back(e);
  }
  r.scores = ScoreRoute(r.events, route);
  Finalize(&r);
  return r;
}

using roadschool::testing::ScratchDir;

std::string Write(const fs::path& dir, const std::string& agent, std::vector<RouteRecord> records) {
  Results res;
  res.suite = "smoke";
  res.agent = agent;
  res.track = "sensors";
  res.total = static_cast<int>(records.size());
  res.records = std::move(records);
  const std::string path = (dir / (agent + ".json")).string();
  WriteResults(path, res);
  return path;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// markdown's own characters backslashed, as the leaderboard writes names
std::string Md(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::string("\\`*_[]|~#!").find(c) != std::string::npos) out += '\\';
    out += c;
  }
  return out;
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// headless Chromium's flags, with a profile of the test's own
std::string ChromiumFlags(const fs::path& dir) {
  return " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
         "--disable-background-networking"
         " --disable-component-update --disable-sync --user-data-dir=" +
         (dir / "chromium-profile").string();
}

// the DOM headless Chromium builds from a page ("" if it failed)
std::string DumpDom(const fs::path& dir, const std::string& html) {
  const std::string dom_file = (dir / "dom.html").string();
  const std::string cmd =
      "chromium" + ChromiumFlags(dir) + " --dump-dom file://" + html + " > " + dom_file + " 2>/dev/null";
  if (std::system(cmd.c_str()) != 0) return "";
  return Slurp(dom_file);
}

// writes a results file whose records carry the scenario keys of events (docs/results.md): per record,
// its events' types into roadschool.scenarios and the first into scenario_name; a record without types
// gets neither key, as a file written before events had
std::string WriteWithScenarios(const fs::path& dir, const std::string& agent,
                               std::vector<RouteRecord> records,
                               const std::vector<std::vector<std::string>>& types) {
  const std::string path = Write(dir, agent, std::move(records));
  nlohmann::json j = nlohmann::json::parse(Slurp(path));
  nlohmann::json& recs = j["_checkpoint"]["records"];
  EXPECT_EQ(recs.size(), types.size());
  for (size_t i = 0; i < recs.size() && i < types.size(); ++i) {
    recs[i]["roadschool"].erase("scenarios");
    recs[i]["scenario_name"] = recs[i]["roadschool"]["route"];
    if (types[i].empty()) continue;
    recs[i]["scenario_name"] = types[i][0];
    for (const std::string& t : types[i])
      recs[i]["roadschool"]["scenarios"].push_back({{"type", t}, {"at_m", 50.0}});
  }
  std::ofstream(path) << j.dump(2);
  return path;
}

// the "DS [lo, hi]" of an agent's row in the markdown ranking
struct DsInterval {
  double ds = -1, lo = -1, hi = -1;
};
DsInterval IntervalOf(const std::string& md, const std::string& agent) {
  DsInterval d;
  const std::string key = " | " + agent + " | ";
  const size_t at = md.find(key);
  if (at == std::string::npos) return d;
  if (std::sscanf(md.c_str() + at + key.size(), "%lf [%lf, %lf]", &d.ds, &d.lo, &d.hi) != 3) d = {};
  return d;
}

TEST(Leaderboard, RanksByDrivingScoreAndRendersInChromium) {
  const roadschool::testing::ScratchDir dir("lb");
  const std::string careful =
      Write(dir, "careful", {Record(0, "a", 100, {}), Record(1, "b", 100, {EventType::kStopSign})});
  const std::string reckless = Write(dir, "reckless", {Record(0, "a", 100, {EventType::kCollisionVehicle}),
                                                       Record(1, "b", 60, {EventType::kRedLight})});
  const std::string idle = Write(dir, "idle", {Record(0, "a", 0, {EventType::kVehicleBlocked}),
                                               Record(1, "b", 0, {EventType::kVehicleBlocked})});
  std::string table;
  const LeaderboardFiles f = WriteLeaderboard({idle, reckless, careful}, (dir / "board").string(), &table);
  // careful: (100 + 80) / 2 = 90; reckless: (60 + 42) / 2 = 51; idle: 0. The 95% bootstrap interval
  // of two routes' mean: resamples give the lower score, the mean or the higher one with chances 1/4,
  // 1/2, 1/4, so its 2.5 and 97.5 percentiles are the two scores.
  const size_t c = table.find("| 1 | careful | 90.00 [80.00, 100.00] |"),
               r = table.find("| 2 | reckless | 51.00 [42.00, 60.00] |"),
               i = table.find("| 3 | idle | 0.00 [0.00, 0.00] |");
  EXPECT_NE(c, std::string::npos) << table;
  EXPECT_NE(r, std::string::npos) << table;
  EXPECT_NE(i, std::string::npos) << table;
  EXPECT_EQ(Slurp(f.markdown), table);

  // headless Chromium: the DOM it builds has the table and both charts; a screenshot is taken
  const std::string flags = ChromiumFlags(dir);
  const std::string shot = (dir / "shot.png").string();
  const std::string dom = DumpDom(dir, f.html);
  ASSERT_FALSE(dom.empty()) << "headless chromium failed (scripts/install-deps installs it)";
  // ranking and abilities: a header + 3 entries each; per entry a header + 2 routes; results without
  // scenario types have no per-type table
  EXPECT_EQ(Count(dom, "<tr>"), 4u + 4u + 3u * 3u);
  EXPECT_EQ(dom.find("id=\"scenario-types\""), std::string::npos);
  EXPECT_NE(dom.find("id=\"chart-ds\""), std::string::npos);
  EXPECT_NE(dom.find("id=\"chart-infractions\""), std::string::npos);
  EXPECT_EQ(Count(dom, "class=\"bar\""), 3u + 3u);  // 3 score bars; careful 1, reckless 2 infraction segments
  EXPECT_EQ(Count(dom, "class=\"ci\""), 3u);        // an interval whisker per score bar
  ASSERT_EQ(std::system(("chromium" + flags + " --window-size=1200,900 --screenshot=" + shot + " file://" + f.html +
                         " >/dev/null 2>&1").c_str()),
            0);
  ASSERT_TRUE(fs::exists(shot));
  EXPECT_GT(fs::file_size(shot), 10000u);  // a rendered page, not a blank one
}

// issue 22: Bench2Drive's success rate per ability (tools/ability_benchmark.py), from the records'
// scenario types, beside a file without them
TEST(Leaderboard, SuccessPerAbilityAsBench2DriveInMarkdownAndChromium) {
  const ScratchDir dir("lb_abilities");
  using T = EventType;
  const std::string alpha = WriteWithScenarios(
      dir, "alpha",
      {Record(0, "r0", 100, {}),                     // Overtaking: success
       Record(1, "r1", 100, {T::kCollisionStatic}),  // Overtaking: Completed with a collision, no success
       Record(2, "r2", 100, {T::kMinSpeed}),         // Emergency_Brake: only minimum speed, a success
       Record(3, "r3", 60, {T::kRedLight}),          // Emergency_Brake and Traffic_Signs: Failed
       Record(4, "r4", 100, {}),                     // Emergency_Brake and Give_Way: success
       Record(5, "r5", 100, {}),                     // no event: no ability
       Record(6, "r6", 100, {}),                     // scenario_name alone (below): Emergency_Brake, success
       Record(7, "r7", 100, {}),                     // an empty scenarios array: no ability
       Record(8, "r8", 50, {T::kVehicleBlocked})},   // two Overtaking events count once: no success
      {{"ParkedObstacle"},
       {"ParkedObstacle"},
       {"HardBreakRoute"},
       {"OppositeVehicleRunningRedLight"},
       {"StaticCutIn", "YieldToEmergencyVehicle"},
       {},
       {},
       {},
       {"ParkedObstacle", "Accident"}});
  {  // r6: a CARLA type in scenario_name without a scenarios array; r7: an empty array
    nlohmann::json j = nlohmann::json::parse(Slurp(alpha));
    j["_checkpoint"]["records"][6]["scenario_name"] = "DynamicObjectCrossing";
    j["_checkpoint"]["records"][7]["roadschool"]["scenarios"] = nlohmann::json::array();
    std::ofstream(alpha) << j.dump(2);
  }
  // a file as written before events: scenario_name is the route's id, no scenarios array
  const std::string old =
      WriteWithScenarios(dir, "old_one", {Record(0, "a", 100, {}), Record(1, "b", 100, {})}, {{}, {}});
  ASSERT_EQ(Slurp(old).find("\"scenarios\""), std::string::npos);

  const LeaderboardFiles f = WriteLeaderboard({alpha, old}, (dir / "board").string(), nullptr);
  const std::string md = Slurp(f.markdown);
  // Overtaking r0 r1 r8: 1/3; Merging none; Emergency_Brake r2 r3 r4 r6: 3/4; Give_Way r4: 1/1;
  // Traffic_Signs r3: 0/1; mean over the four with routes: (33.33 + 75 + 100 + 0) / 4 = 52.08
  EXPECT_NE(
      md.find("| agent | Overtaking | Merging | Emergency\\_Brake | Give\\_Way | Traffic\\_Signs | mean |"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("| alpha | 33.33% (1/3) | - | 75.00% (3/4) | 100.00% (1/1) | 0.00% (0/1) | 52.08% |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| old\\_one | - | - | - | - | - | - |"), std::string::npos) << md;
  // per scenario type: old_one (DS 100) ranks first, so its column comes first
  EXPECT_NE(md.find("| scenario type | abilities | old\\_one | alpha |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Accident | Overtaking | - | 0/1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| ParkedObstacle | Overtaking | - | 1/3 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| OppositeVehicleRunningRedLight | Emergency\\_Brake, Traffic\\_Signs | - | 0/1 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| DynamicObjectCrossing | Emergency\\_Brake | - | 1/1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| (no event) | - | 2/2 | 2/2 |"), std::string::npos) << md;  // r5, r7; a and b
  EXPECT_EQ(Count(md, "/1 |") + Count(md, "/3 |") + Count(md, "/2 |"), 7u + 2u)
      << md;  // alpha: 7 typed rows; both: (no event)

  // the page as headless Chromium builds it
  const std::string dom = DumpDom(dir, f.html);
  ASSERT_FALSE(dom.empty()) << "headless chromium failed (scripts/install-deps installs it)";
  EXPECT_NE(dom.find("<table id=\"abilities\">"), std::string::npos) << dom;
  EXPECT_NE(dom.find("<tr><td class=\"l\">alpha</td><td>33.33% (1/3)</td><td>-</td><td>75.00% (3/4)</td>"
                     "<td>100.00% (1/1)</td><td>0.00% (0/1)</td><td>52.08%</td></tr>"),
            std::string::npos)
      << dom;
  EXPECT_NE(
      dom.find("<tr><td "
               "class=\"l\">old_one</td><td>-</td><td>-</td><td>-</td><td>-</td><td>-</td><td>-</td></tr>"),
      std::string::npos)
      << dom;
  EXPECT_NE(dom.find("<table id=\"scenario-types\">"), std::string::npos) << dom;
  EXPECT_NE(dom.find("<tr><td class=\"l\">ParkedObstacle</td><td "
                     "class=\"l\">Overtaking</td><td>-</td><td>1/3</td></tr>"),
            std::string::npos)
      << dom;
}

// a record of route `name`, repetition `rep`, with these events (roadschool.scenarios)
RouteRecord WithEvents(int index, const std::string& name, int rep, std::vector<ScenarioRecord> events) {
  RouteRecord r = Record(index, name, 100, {});
  r.repetition = rep;
  r.route_id = "RouteScenario_" + std::to_string(index) + "_rep" + std::to_string(rep);
  r.scenarios = std::move(events);
  return r;
}

// an event of a record: its type, the way the ego took, whether it hit the event's actors, and
// whether it is a choice point (an obstacle with side: either)
ScenarioRecord Event(const std::string& type, const std::string& mode, bool collided = false,
                     bool choice = true) {
  ScenarioRecord e;
  e.type = type;
  e.at_m = 120;
  e.triggered = true;
  e.mode = mode;
  e.collided = collided;
  e.choice = choice;
  return e;
}

// an agent's four repetitions of the two choice points: fork_a's obstacle (event 0) and fork_b's
// accident (event 1, after a hard brake, no choice point), with a sided obstacle on side_c beside them
std::vector<RouteRecord> ChoiceRecords(const std::vector<std::pair<std::string, bool>>& a,
                                       const std::vector<std::pair<std::string, bool>>& b) {
  std::vector<RouteRecord> out;
  for (int rep = 0; rep < 4; ++rep) {
    out.push_back(WithEvents(0, "fork_a", rep, {Event("ParkedObstacle", a[rep].first, a[rep].second)}));
  }
  for (int rep = 0; rep < 4; ++rep) {
    out.push_back(WithEvents(
        1, "fork_b", rep,
        {Event("HardBreakRoute", "", false, false), Event("Accident", b[rep].first, b[rep].second)}));
  }
  out.push_back(WithEvents(2, "side_c", 0, {Event("ParkedObstacle", "left", false, false)}));
  return out;
}

// issue 22: at each choice point, per agent, the modes taken, the collisions there and the total-variation
// distance of its modes to the reference agent's (the teacher's), in markdown and in Chromium
TEST(Leaderboard, ChoicePointModesCollisionsAndDistanceToTheTeacher) {
  const ScratchDir dir("lb_modes");
  // teacher: fork_a 3 left / 1 right, fork_b 2 / 2
  const std::string teacher =
      Write(dir, "teacher",
            ChoiceRecords({{"left", false}, {"left", false}, {"right", false}, {"left", false}},
                          {{"left", false}, {"right", false}, {"left", false}, {"right", false}}));
  // student (averages the two ways): fork_a straight on into it 4 times, 2 of them hitting it; fork_b 2 right
  // (one hitting it) and 2 never passed
  const std::string student =
      Write(dir, "student",
            ChoiceRecords({{"through", true}, {"through", false}, {"through", true}, {"through", false}},
                          {{"right", false}, {"", false}, {"right", true}, {"", false}}));
  // gmm: fork_a 2 / 2, fork_b 1 left / 3 right
  const std::string gmm =
      Write(dir, "gmm",
            ChoiceRecords({{"left", false}, {"right", false}, {"right", false}, {"left", false}},
                          {{"right", false}, {"left", false}, {"right", false}, {"right", false}}));
  // by hand, over {left, right, other}: teacher fork_a (.75, .25, 0), fork_b (.5, .5, 0)
  //   student fork_a (0, 0, 1): TV = (.75 + .25 + 1) / 2 = 1.00; fork_b (0, .5, .5): (.5 + 0 + .5) / 2 = 0.50
  //   gmm     fork_a (.5, .5, 0): (.25 + .25) / 2 = 0.25;        fork_b (.25, .75, 0): (.25 + .25) / 2 = 0.25
  // means: student TV 0.75, collided (50% + 25%) / 2 = 37.5%; gmm 0.25, 0%
  const LeaderboardFiles f = WriteLeaderboard({student, gmm, teacher}, (dir / "board").string(), nullptr);
  const std::string md = Slurp(f.markdown);
  EXPECT_NE(md.find("### Choice points (multi-modal)"), std::string::npos) << md;
  // the reference's columns first, then the ranking's (all 100: by name)
  EXPECT_NE(
      md.find("| route | event | type | teacher left/right/through/none | teacher collided | gmm "
              "left/right/through/none | gmm collided | gmm TV | student left/right/through/none | student "
              "collided | student TV |"),
      std::string::npos)
      << md;
  EXPECT_NE(
      md.find("| fork\\_a | 0 | ParkedObstacle | 3/1/0/0 | 0.00% (0/4) | 2/2/0/0 | 0.00% (0/4) | 0.25 | "
              "0/0/4/0 | 50.00% (2/4) | 1.00 |"),
      std::string::npos)
      << md;
  EXPECT_NE(
      md.find("| fork\\_b | 1 | Accident | 2/2/0/0 | 0.00% (0/4) | 1/3/0/0 | 0.00% (0/4) | 0.25 | 0/2/0/2 | "
              "25.00% (1/4) | 0.50 |"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("| mean |  |  |  | 0.00% |  | 0.00% | 0.25 |  | 37.50% | 0.75 |"), std::string::npos)
      << md;
  const std::string choices = md.substr(md.find("### Choice points"));
  EXPECT_EQ(choices.find("side\\_c"), std::string::npos) << "a sided obstacle is no choice point\n" << md;
  EXPECT_EQ(choices.find("HardBreakRoute"), std::string::npos) << md;
  EXPECT_NE(md.find("reference: teacher (" + Md(teacher)), std::string::npos) << md;

  // the page as headless Chromium builds it
  const std::string dom = DumpDom(dir, f.html);
  ASSERT_FALSE(dom.empty()) << "headless chromium failed (scripts/install-deps installs it)";
  const size_t table = dom.find("<table id=\"choice-points\">");
  ASSERT_NE(table, std::string::npos) << dom;
  EXPECT_EQ(Count(dom.substr(table, dom.find("</table>", table) - table), "<tr>"),
            1u + 2u + 1u);  // header, points, mean
  EXPECT_NE(
      dom.find("<tr><td class=\"l\">fork_a</td><td class=\"l\">0</td><td class=\"l\">ParkedObstacle</td>"
               "<td>3/1/0/0</td><td>0.00% (0/4)</td><td>2/2/0/0</td><td>0.00% (0/4)</td><td>0.25</td>"
               "<td>0/0/4/0</td><td>50.00% (2/4)</td><td>1.00</td></tr>"),
      std::string::npos)
      << dom;
  EXPECT_NE(
      dom.find(
          "<tr><td class=\"l\">mean</td><td class=\"l\"></td><td class=\"l\"></td><td></td>"
          "<td>0.00%</td><td></td><td>0.00%</td><td>0.25</td><td></td><td>37.50%</td><td>0.75</td></tr>"),
      std::string::npos)
      << dom;

  // --reference: another agent's modes; the teacher is then compared with gmm's:
  //   fork_a (.75, .25, 0) vs (.5, .5, 0): 0.25; fork_b (.5, .5, 0) vs (.25, .75, 0): 0.25
  //   student fork_a 1.00; fork_b (0, .5, .5) vs (.25, .75, 0): (.25 + .25 + .5) / 2 = 0.50
  std::string by_gmm;
  WriteLeaderboard({student, gmm, teacher}, (dir / "by_gmm").string(), &by_gmm, gmm);
  EXPECT_NE(by_gmm.find("| fork\\_b | 1 | Accident | 1/3/0/0 | 0.00% (0/4) | 0/2/0/2 | 25.00% (1/4) | 0.50 | "
                        "2/2/0/0 | 0.00% (0/4) | 0.25 |"),
            std::string::npos)
      << by_gmm;
  EXPECT_NE(by_gmm.find("| mean |  |  |  | 0.00% |  | 37.50% | 0.75 |  | 0.00% | 0.25 |"), std::string::npos)
      << by_gmm;

  // without a teacher's file and --reference: the modes and collisions, no distance
  std::string none;
  WriteLeaderboard({student, gmm}, (dir / "none").string(), &none);
  EXPECT_NE(none.find("| fork\\_a | 0 | ParkedObstacle | 2/2/0/0 | 0.00% (0/4) | 0/0/4/0 | 50.00% (2/4) |\n"),
            std::string::npos)
      << none;
  EXPECT_EQ(none.find(" TV |"), std::string::npos) << none;
  EXPECT_NE(none.find("No reference agent"), std::string::npos) << none;

  // --reference must be one of the files: one line, exit 2, nothing written
  const std::string other = (dir / "other.json").string();
  EXPECT_THROW(WriteLeaderboard({student, gmm}, (dir / "bad").string(), nullptr, teacher), InputError);
  EXPECT_FALSE(fs::exists(dir / "bad"));
  const auto r = roadschool::testing::RunCli("leaderboard " + student + " " + gmm + " --reference " + other +
                                             " --out " + (dir / "bad").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "one line: " << r.out;
  EXPECT_NE(r.out.find("--reference " + other), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  // the CLI's option gives the same page as the library's
  const auto cli = roadschool::testing::RunCli("leaderboard " + student + " " + gmm + " " + teacher +
                                               " --reference " + gmm + " --out " + (dir / "cli").string());
  EXPECT_EQ(cli.code, 0) << cli.out;
  EXPECT_EQ(Slurp((dir / "cli" / "leaderboard.md").string()), by_gmm);
}

TEST(Leaderboard, ModeDistanceIsTotalVariationOverLeftRightOther) {
  ModeCounts teacher, student, gmm, same, none;
  teacher.left = 3, teacher.right = 1;
  student.through = 4;
  gmm.left = 2, gmm.right = 2;
  same.left = 6, same.right = 2;  // the teacher's distribution, twice the records
  EXPECT_DOUBLE_EQ(ModeDistance(student, teacher), 1.0);
  EXPECT_DOUBLE_EQ(ModeDistance(gmm, teacher), 0.25);
  EXPECT_DOUBLE_EQ(ModeDistance(teacher, gmm), 0.25);  // symmetric
  EXPECT_DOUBLE_EQ(ModeDistance(same, teacher), 0.0);
  ModeCounts mixed;  // through and never passed are one mode, other
  mixed.through = 1, mixed.none = 1;
  ModeCounts stopped;
  stopped.none = 2;
  EXPECT_DOUBLE_EQ(ModeDistance(mixed, stopped), 0.0);
  ModeCounts hit = teacher;  // collisions do not change the modes
  hit.collided = 4;
  EXPECT_DOUBLE_EQ(ModeDistance(hit, teacher), 0.0);
  EXPECT_LT(ModeDistance(none, teacher), 0.0);  // no record: no distance
  EXPECT_LT(ModeDistance(teacher, none), 0.0);
}

// the table behind it is Bench2Drive's
TEST(Leaderboard, AbilitiesAreBench2DrivesTable) {
  EXPECT_EQ(Abilities(), (std::vector<std::string>{"Overtaking", "Merging", "Emergency_Brake", "Give_Way",
                                                   "Traffic_Signs"}));
  EXPECT_EQ(AbilitiesOf("ParkedObstacle"), std::vector<std::string>{"Overtaking"});
  EXPECT_EQ(AbilitiesOf("HighwayCutIn"), std::vector<std::string>{"Merging"});
  EXPECT_EQ(AbilitiesOf("YieldToEmergencyVehicle"), std::vector<std::string>{"Give_Way"});
  EXPECT_EQ(AbilitiesOf("T_Junction"), std::vector<std::string>{"Traffic_Signs"});
  // listed twice in Bench2Drive's Traffic_Signs: still one ability each
  EXPECT_EQ(AbilitiesOf("OppositeVehicleRunningRedLight"),
            (std::vector<std::string>{"Emergency_Brake", "Traffic_Signs"}));
  EXPECT_EQ(AbilitiesOf("NonSignalizedJunctionLeftTurn"),
            (std::vector<std::string>{"Merging", "Traffic_Signs"}));
  EXPECT_TRUE(AbilitiesOf("grid_left").empty());
  EXPECT_TRUE(AbilitiesOf("parkedobstacle").empty());  // CARLA's names, case and all
  RouteRecord r = Record(0, "a", 100, {EventType::kMinSpeed});
  EXPECT_EQ(r.status, "Completed");
  EXPECT_TRUE(Bench2DriveSuccess(r));
  r.status = "Failed - Agent timed out";
  EXPECT_FALSE(Bench2DriveSuccess(r));
  EXPECT_FALSE(Bench2DriveSuccess(Record(0, "a", 100, {EventType::kOutsideRouteLanes})));
  EXPECT_TRUE(Bench2DriveSuccess(Record(0, "a", 100, {})));
}

// issue 23: each agent's mean DS with its 95% percentile-bootstrap interval over routes
TEST(Leaderboard, BootstrapIntervalOfTheMeanDrivingScore) {
  const ScratchDir dir("lb_bootstrap");
  auto records = [](std::vector<double> routes) {
    std::vector<RouteRecord> out;
    for (size_t i = 0; i < routes.size(); ++i)
      out.push_back(Record(static_cast<int>(i), "r" + std::to_string(i), routes[i], {}));
    return out;
  };
  std::vector<double> wild8, wild32, steady8;
  for (int i = 0; i < 8; ++i) wild8.push_back(i % 2 ? 100 : 60);    // mean 80, sd 20
  for (int i = 0; i < 32; ++i) wild32.push_back(i % 2 ? 100 : 60);  // the same, 4 times as many
  for (int i = 0; i < 8; ++i) steady8.push_back(80 + (i % 4 == 1) * 5 - (i % 4 == 3) * 5);  // mean 80, sd 3.5
  const std::vector<std::string> files = {
      Write(dir, "wild8", records(wild8)), Write(dir, "wild32", records(wild32)),
      Write(dir, "steady8", records(steady8)), Write(dir, "solo", records({42}))};
  std::string md;
  WriteLeaderboard(files, (dir / "a").string(), &md);
  const DsInterval w8 = IntervalOf(md, "wild8"), w32 = IntervalOf(md, "wild32"),
                   s8 = IntervalOf(md, "steady8"), solo = IntervalOf(md, "solo");
  for (const DsInterval& d : {w8, w32, s8, solo}) {
    EXPECT_LE(d.lo, d.ds) << md;
    EXPECT_GE(d.hi, d.ds) << md;
  }
  // wild8's resample mean is 60 + 40 K / 8, K ~ Binomial(8, 1/2): P(K <= 0) = 1/256, P(K <= 1) = 9/256, so
  // the 2.5% point is K = 1 (65) and, symmetrically, the 97.5% point K = 7 (95)
  EXPECT_EQ(w8.ds, 80.0);
  EXPECT_EQ(w8.lo, 65.0) << md;
  EXPECT_EQ(w8.hi, 95.0) << md;
  EXPECT_LT(w32.hi - w32.lo, 0.7 * (w8.hi - w8.lo)) << md;  // 4x the routes: about half as wide
  EXPECT_LT(s8.hi - s8.lo, 0.3 * (w8.hi - w8.lo)) << md;    // sd 3.5 against 20
  EXPECT_GT(s8.hi - s8.lo, 0.0) << md;
  EXPECT_EQ(solo.ds, 42.0);  // one route: the interval is the point
  EXPECT_EQ(solo.lo, 42.0);
  EXPECT_EQ(solo.hi, 42.0);
  // deterministic: the same page again, whatever the order of the files; an agent's interval does not
  // depend on the others on the page
  std::string again, alone;
  WriteLeaderboard({files[3], files[2], files[1], files[0]}, (dir / "b").string(), &again);
  EXPECT_EQ(again, md);
  WriteLeaderboard({files[0]}, (dir / "c").string(), &alone);
  const DsInterval w8_alone = IntervalOf(alone, "wild8");
  EXPECT_EQ(w8_alone.lo, w8.lo);
  EXPECT_EQ(w8_alone.hi, w8.hi);
  const std::string html = Slurp((dir / "a" / "index.html").string());
  EXPECT_NE(html.find("<td>80.00 [65.00, 95.00]</td>"), std::string::npos);
}

TEST(Leaderboard, RefusesNoFilesAndBadFiles) {
  EXPECT_THROW(WriteLeaderboard({}, "x", nullptr), InputError);
  const roadschool::testing::ScratchDir dir("lb_bad");
  const fs::path bad = dir / "bad.json";
  std::ofstream(bad) << "{\"not\": \"results\"}";
  EXPECT_THROW(WriteLeaderboard({bad.string()}, "x", nullptr), InputError);
}

// issue 27: a partial file (1 of 3 routes) was ranked as if complete; raw HTML from names reached leaderboard.md
TEST(Leaderboard, MarksPartialResultsAndEscapesNames) {
  const ScratchDir dir("lb_partial");
  Results partial;
  partial.suite = "smoke";
  partial.agent = "half<b>done</b>";
  partial.track = "sensors";
  partial.total = 3;  // 1 of 3 routes: entry_status Started
  partial.records = {Record(0, "a", 100, {})};
  const std::string partial_file = (dir / "partial.json").string();
  WriteResults(partial_file, partial);
  const std::string whole = Write(dir, "whole|*_x_*", {Record(0, "<script>a</script>", 100, {}),
                                                       Record(1, "b", 100, {}), Record(2, "c", 50, {})});
  std::string table;
  const LeaderboardFiles f = WriteLeaderboard({partial_file, whole}, (dir / "board").string(), &table);
  const std::string md = Slurp(f.markdown), html = Slurp(f.html);
  // marked in both pages, with a note naming the file and its progress
  EXPECT_NE(md.find("| 1 | whole\\|\\*\\_x\\_\\* | 83.33 ["), std::string::npos) << md;
  // its one record's 100 over 3 routes, whichever the resample
  EXPECT_NE(md.find("half&lt;b&gt;done&lt;/b&gt; (incomplete) | 33.33 [33.33, 33.33] |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("33.33\\* |"), std::string::npos) << md;
  EXPECT_NE(md.find("partial.json): 1 of 3 routes"), std::string::npos) << md;
  EXPECT_EQ(Count(md, "incomplete"), 3u)
      << md;  // the entry, the note, the ability row; the whole run is not marked
  EXPECT_EQ(md.find("<b>"), std::string::npos) << md;
  EXPECT_EQ(md.find("|*_x_*"), std::string::npos) << md;
  EXPECT_NE(html.find("<tr class=\"incomplete\">"), std::string::npos);
  EXPECT_EQ(Count(html, "class=\"incomplete\""), 1u);
  EXPECT_NE(html.find("(incomplete: 1 of 3 routes)"), std::string::npos);
  EXPECT_NE(html.find("id=\"incomplete\""), std::string::npos);
  EXPECT_EQ(html.find("<script>"), std::string::npos);
  EXPECT_EQ(html.find("<b>done"), std::string::npos);
}

// a scenarios key that is not a list of {"type": ...} is one line naming the file, the record and the key
TEST(Leaderboard, RefusesMalformedScenariosNamingFileRecordAndKey) {
  const ScratchDir dir("lb_bad_scenarios");
  const std::string file = Write(dir, "x", {Record(0, "a", 100, {}), Record(1, "b", 100, {})});
  const nlohmann::json good = nlohmann::json::parse(Slurp(file));
  const std::vector<std::pair<nlohmann::json, std::string>> cases = {
      {"ParkedObstacle", "roadschool.scenarios "},
      {nlohmann::json::array({{{"at_m", 3.0}}}), "roadschool.scenarios[].type "},
      {nlohmann::json::array({{{"type", 7}}}), "roadschool.scenarios[].type "}};
  for (const auto& [scenarios, key] : cases) {
    nlohmann::json j = good;
    j["_checkpoint"]["records"][1]["roadschool"]["scenarios"] = scenarios;
    std::ofstream(file) << j.dump(2);
    try {
      WriteLeaderboard({file}, (dir / "board").string(), nullptr);
      ADD_FAILURE() << scenarios.dump() << " was accepted";
    } catch (const InputError& e) {
      const std::string err = e.what();
      EXPECT_NE(err.find(file + ": record 1: " + key), std::string::npos) << err;
      EXPECT_EQ(err.find('\n'), std::string::npos) << err;
    }
  }
  EXPECT_FALSE(fs::exists(dir / "board" / "index.html"));
}

// issue 27: a score of 1e308 gave width="inf" in the SVG; now the file is refused when it loads
TEST(Leaderboard, RefusesAScoreOutOfRangeNamingFileAndKey) {
  const ScratchDir dir("lb_inf");
  const std::string file = Write(dir, "inf", {Record(0, "a", 100, {})});
  std::string text = Slurp(file);
  const std::string key = "\"score_composed\": 100.0";
  const size_t at = text.rfind(key);  // the record's (the global record comes first)
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, key.size(), "\"score_composed\": 1e308");
  std::ofstream(file) << text;
  try {
    WriteLeaderboard({file}, (dir / "board").string(), nullptr);
    FAIL() << "1e308 was accepted";
  } catch (const InputError& e) {
    const std::string err = e.what();
    EXPECT_NE(err.find(file), std::string::npos) << err;
    EXPECT_NE(err.find("score_composed"), std::string::npos) << err;
  }
  EXPECT_FALSE(fs::exists(dir / "board" / "index.html"));
}

}  // namespace
}  // namespace roadschool::eval
