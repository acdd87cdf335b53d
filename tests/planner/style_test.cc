// The teacher's per-episode style: drawn from the episode's seed, the same every time, balanced
// between its modes, and applied to the teacher's tuning.

#include "roadschool/planner/style.h"

#include <gtest/gtest.h>

#include <set>

namespace roadschool::planner {
namespace {

TEST(TeacherStyle, RandomDrawsAreSeededAndBalanced) {
  int left = 0, assertive = 0;
  std::set<std::string> names;
  for (uint64_t seed = 0; seed < 2000; ++seed) {
    const TeacherStyle s = DrawStyle("random", seed);
    EXPECT_EQ(StyleName(s), StyleName(DrawStyle("random", seed))) << "the same seed, the same style";
    left += s.side == "left";
    assertive += s.gap < 1.0;
    EXPECT_TRUE(s.side == "left" || s.side == "right");
    EXPECT_TRUE(s.gap == 0.7 || s.gap == 1.3) << s.gap;
    EXPECT_GE(s.cruise, 0.80);
    EXPECT_LT(s.cruise, 0.95);
    names.insert(StyleName(s));
  }
  // even odds: 2000 draws within 4 standard deviations (22) of 1000
  EXPECT_NEAR(left, 1000, 90);
  EXPECT_NEAR(assertive, 1000, 90);
  EXPECT_GT(names.size(), 50u) << "of 64 names (cruise is written to 2 digits)";
}

TEST(TeacherStyle, FixedValuesAndNone) {
  const TeacherStyle s = DrawStyle("side=right,gap=0.8,cruise=0.9", 7);
  EXPECT_EQ(s.side, "right");
  EXPECT_DOUBLE_EQ(s.gap, 0.8);
  EXPECT_DOUBLE_EQ(s.cruise, 0.9);
  EXPECT_EQ(StyleName(s), "side=right,gap=0.80,cruise=0.90");
  // none: the teacher's own tuning, untouched
  const TeacherConfig plain = Styled({}, DrawStyle("", 7));
  const TeacherConfig defaults;
  EXPECT_EQ(plain.speed_fraction, defaults.speed_fraction);
  EXPECT_EQ(plain.yield_horizon_s, defaults.yield_horizon_s);
  EXPECT_EQ(plain.gap_behind_min_m, defaults.gap_behind_min_m);
  EXPECT_EQ(plain.pass_side, defaults.pass_side);
}

TEST(TeacherStyle, AppliesToTheTeachersTuning) {
  const TeacherConfig defaults;
  const TeacherConfig c = Styled({}, DrawStyle("side=right,gap=1.3,cruise=0.85", 1));
  EXPECT_EQ(c.pass_side, PassSide::kRight);
  EXPECT_DOUBLE_EQ(c.speed_fraction, 0.85);
  EXPECT_DOUBLE_EQ(c.yield_horizon_s, 1.3 * defaults.yield_horizon_s);
  EXPECT_DOUBLE_EQ(c.gap_ahead_min_m, 1.3 * defaults.gap_ahead_min_m);
  EXPECT_EQ(Styled({}, DrawStyle("side=left", 1)).pass_side, PassSide::kLeft);
}

TEST(TeacherStyle, EpisodesOfRoutesWithOverlappingSeedsDrawApart) {
  sim::WorldModel a, b;
  a.route.id = "east";
  b.route.id = "west";
  a.route.teacher_style = b.route.teacher_style = "random";
  int same = 0;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    a.traffic.seed = b.traffic.seed = seed;
    const TeacherStyle x = EpisodeStyle(a), y = EpisodeStyle(b);
    same += x.side == y.side && x.gap == y.gap && x.cruise == y.cruise;
  }
  EXPECT_EQ(same, 0);
}

TEST(TeacherStyle, BadSpecsSayWhy) {
  EXPECT_EQ(CheckStyleSpec("random"), "");
  EXPECT_EQ(CheckStyleSpec(""), "");
  EXPECT_NE(CheckStyleSpec("side=up").find("left or right"), std::string::npos);
  EXPECT_NE(CheckStyleSpec("gap=fast").find("a number"), std::string::npos);
  EXPECT_NE(CheckStyleSpec("gap=9").find("[0.3, 3]"), std::string::npos);
  EXPECT_NE(CheckStyleSpec("colour=red").find("unknown key"), std::string::npos);
  EXPECT_NE(CheckStyleSpec("side").find("key=value"), std::string::npos);
  EXPECT_THROW(DrawStyle("cruise=2", 1), InputError);
}

}  // namespace
}  // namespace roadschool::planner
