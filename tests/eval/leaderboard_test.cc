// The leaderboard: ranking, markdown, and the HTML page as headless Chromium renders it.

#include "roadschool/eval/leaderboard.h"

#include <gtest/gtest.h>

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

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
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
  // careful: (100 + 80) / 2 = 90; reckless: (60 + 42) / 2 = 51; idle: 0
  const size_t c = table.find("| 1 | careful | 90.00"), r = table.find("| 2 | reckless | 51.00"),
               i = table.find("| 3 | idle | 0.00");
  EXPECT_NE(c, std::string::npos) << table;
  EXPECT_NE(r, std::string::npos) << table;
  EXPECT_NE(i, std::string::npos) << table;
  EXPECT_EQ(Slurp(f.markdown), table);

  // headless Chromium: the DOM it builds has the table and both charts; a screenshot is taken
  const fs::path profile = dir / "chromium-profile";
  const std::string flags =
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking"
      " --disable-component-update --disable-sync --user-data-dir=" + profile.string();
  const std::string dom_file = (dir / "dom.html").string();
  const std::string shot = (dir / "shot.png").string();
  ASSERT_EQ(std::system(("chromium" + flags + " --dump-dom file://" + f.html + " > " + dom_file + " 2>/dev/null").c_str()), 0)
      << "headless chromium failed (scripts/install-deps installs it)";
  const std::string dom = Slurp(dom_file);
  EXPECT_EQ(Count(dom, "<tr>"), 4u + 3u * 3u);  // ranking header + 3 entries; per entry a header + 2 routes
  EXPECT_NE(dom.find("id=\"chart-ds\""), std::string::npos);
  EXPECT_NE(dom.find("id=\"chart-infractions\""), std::string::npos);
  EXPECT_EQ(Count(dom, "class=\"bar\""), 3u + 3u);  // 3 score bars; careful 1, reckless 2 infraction segments
  ASSERT_EQ(std::system(("chromium" + flags + " --window-size=1200,900 --screenshot=" + shot + " file://" + f.html +
                         " >/dev/null 2>&1").c_str()),
            0);
  ASSERT_TRUE(fs::exists(shot));
  EXPECT_GT(fs::file_size(shot), 10000u);  // a rendered page, not a blank one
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
  EXPECT_NE(md.find("| 1 | whole\\|\\*\\_x\\_\\* | 83.33 |"), std::string::npos) << md;
  EXPECT_NE(md.find("half&lt;b&gt;done&lt;/b&gt; (incomplete) | 33.33 |"), std::string::npos) << md;
  EXPECT_NE(md.find("33.33\\* |"), std::string::npos) << md;
  EXPECT_NE(md.find("partial.json): 1 of 3 routes"), std::string::npos) << md;
  EXPECT_EQ(Count(md, "incomplete"), 2u) << md;  // the entry and the note; the whole run is not marked
  EXPECT_EQ(md.find("<b>"), std::string::npos) << md;
  EXPECT_EQ(md.find("|*_x_*"), std::string::npos) << md;
  EXPECT_NE(html.find("<tr class=\"incomplete\">"), std::string::npos);
  EXPECT_EQ(Count(html, "class=\"incomplete\""), 1u);
  EXPECT_NE(html.find("(incomplete: 1 of 3 routes)"), std::string::npos);
  EXPECT_NE(html.find("id=\"incomplete\""), std::string::npos);
  EXPECT_EQ(html.find("<script>"), std::string::npos);
  EXPECT_EQ(html.find("<b>done"), std::string::npos);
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
