// Reading results files: every value is checked finite and in range when it loads, so a
// hand-edited or corrupt file is refused naming the file, the record and the key.

#include "roadschool/eval/results.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <functional>
#include <sstream>

#include "test_util.h"

namespace roadschool::eval {
namespace {

using nlohmann::json;
using roadschool::testing::ScratchDir;

RouteRecord Record(int index) {
  RouteRecord r;
  r.index = index;
  r.route_id = "RouteScenario_" + std::to_string(index) + "_rep0";
  r.route_name = "r" + std::to_string(index);
  r.town = "grid";
  r.weather = "clear_noon";
  r.route_length_m = 400.0;
  Event e;
  e.type = EventType::kCollisionVehicle;
  e.time_s = 3.0;
  e.message = "collision";
  r.events.push_back(e);
  r.scores = ScoreRoute(r.events, 80.0);
  Finalize(&r);
  return r;
}

// a good results file of two records, as JSON to edit
json GoodJson() {
  Results res;
  res.suite = "smoke";
  res.agent = "a";
  res.track = "sensors";
  res.total = 2;
  res.records = {Record(0), Record(1)};
  return json::parse(ToJson(res));
}

std::string ErrorOf(const ScratchDir& dir, const json& j, const std::string& raw = "") {
  const std::string path = (dir / "r.json").string();
  std::ofstream(path) << (raw.empty() ? j.dump() : raw);
  try {
    ReadResults(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ReadResults, ReadsBackWhatItWrote) {
  const ScratchDir dir("results_good");
  EXPECT_EQ(ErrorOf(dir, GoodJson()), "");
  const std::string path = (dir / "r.json").string();
  const Results r = ReadResults(path);
  EXPECT_EQ(r.records.size(), 2u);
  EXPECT_EQ(r.entry_status, "Finished");
  EXPECT_DOUBLE_EQ(r.records[1].scores.composed, 80.0 * 0.6);
}

// issue 22: a record says which of its events are choice points (an obstacle with side: either), from the
// model's plan, and the flag reads back; a file written before the key reads it as false
TEST(ReadResults, ScenariosKeepTheirChoiceFlag) {
  sim::RouteSpec route = roadschool::testing::Route("highway", "EB1", "EB3");
  route.events.resize(2);
  route.events[0].type = "ParkedObstacle", route.events[0].at_m = 520, route.events[0].side = "either";
  route.events[1].type = "ParkedObstacle", route.events[1].at_m = 900, route.events[1].side = "left";
  const sim::WorldModel model = sim::BuildWorldModel(route, roadschool::testing::Net("highway"));
  std::vector<sim::EventStatus> status(2);
  status[0].mode = "right";
  status[1].mode = "left", status[1].collided = true;
  RouteRecord rec = Record(0);
  rec.scenarios = ScenarioRecords(model, status);
  ASSERT_EQ(rec.scenarios.size(), 2u);
  EXPECT_TRUE(rec.scenarios[0].choice);
  EXPECT_FALSE(rec.scenarios[1].choice);
  Results res;
  res.suite = "s", res.agent = "a", res.track = "sensors", res.total = 1;
  res.records = {rec};
  const ScratchDir dir("results_choice");
  const std::string path = (dir / "r.json").string();
  WriteResults(path, res);
  const Results back = ReadResults(path);
  ASSERT_EQ(back.records.at(0).scenarios.size(), 2u);
  const ScenarioRecord &a = back.records[0].scenarios[0], &b = back.records[0].scenarios[1];
  EXPECT_TRUE(a.choice);
  EXPECT_EQ(a.mode, "right");
  EXPECT_FALSE(b.choice);
  EXPECT_EQ(b.mode, "left");
  EXPECT_TRUE(b.collided);
  json j = json::parse(ToJson(res));
  j["_checkpoint"]["records"][0]["roadschool"]["scenarios"][0].erase("choice");
  std::ofstream(path) << j.dump();
  EXPECT_FALSE(ReadResults(path).records.at(0).scenarios.at(0).choice);
}

// issue 27: a score of 1e308 reached the leaderboard as width="inf"
TEST(ReadResults, RefusesValuesOutOfRangeNamingTheKey) {
  const ScratchDir dir("results_bad");
  struct Case {
    const char* key;  // what the message names
    std::function<void(json&)> edit;
  };
  const std::vector<Case> cases = {
      {"scores.score_composed", [](json& j) { j["_checkpoint"]["records"][1]["scores"]["score_composed"] = 1e308; }},
      {"scores.score_route", [](json& j) { j["_checkpoint"]["records"][0]["scores"]["score_route"] = 100.5; }},
      {"scores.score_penalty", [](json& j) { j["_checkpoint"]["records"][0]["scores"]["score_penalty"] = -0.1; }},
      {"scores.score_penalty", [](json& j) { j["_checkpoint"]["records"][0]["scores"]["score_penalty"] = "1"; }},
      {"meta.route_length", [](json& j) { j["_checkpoint"]["records"][0]["meta"]["route_length"] = -3; }},
      {"roadschool.distance_m", [](json& j) { j["_checkpoint"]["records"][0]["roadschool"]["distance_m"] = 1e300; }},
      {"comfortable_fraction",
       [](json& j) { j["_checkpoint"]["records"][0]["roadschool"]["comfort"]["comfortable_fraction"] = 2; }},
      {"events[].t", [](json& j) { j["_checkpoint"]["records"][0]["roadschool"]["events"][0]["t"] = -1; }},
      {"index", [](json& j) { j["_checkpoint"]["records"][0]["index"] = 1.5; }},
      {"index", [](json& j) { j["_checkpoint"]["records"][0]["index"] = -1; }},
      {"repetition", [](json& j) { j["_checkpoint"]["records"][0]["roadschool"]["repetition"] = 1e12; }},
      {"progress", [](json& j) { j["_checkpoint"]["progress"][1] = -2; }},
      {"progress", [](json& j) { j["_checkpoint"]["progress"][1] = 1; }},  // fewer than its 2 records
  };
  for (const Case& c : cases) {
    json j = GoodJson();
    c.edit(j);
    const std::string err = ErrorOf(dir, j);
    ASSERT_FALSE(err.empty()) << c.key << " was accepted";
    EXPECT_NE(err.find((dir / "r.json").string()), std::string::npos) << err;
    EXPECT_NE(err.find(c.key), std::string::npos) << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << "one line: " << err;
  }
  // the record is named by its index
  json j = GoodJson();
  j["_checkpoint"]["records"][1]["scores"]["score_composed"] = 1e308;
  EXPECT_NE(ErrorOf(dir, j).find("record 1: scores.score_composed is 1e+308, out of range [0, 100]"),
            std::string::npos)
      << ErrorOf(dir, j);
  // JSON has no inf: a number too big for a double is refused by the parser
  std::string raw = GoodJson().dump();
  raw.replace(raw.find("\"score_composed\":"), 17, "\"score_composed\":1e999,\"x\":");
  EXPECT_NE(ErrorOf(dir, json(), raw), "");
}

}  // namespace
}  // namespace roadschool::eval
