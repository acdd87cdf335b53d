#include "roadschool/agents/builtin.h"

#include <gtest/gtest.h>

namespace roadschool::agents {
namespace {

TEST(ScriptedDriver, ParsesSegments) {
  const auto segs = ScriptedDriver::Parse("0,0.5,0@2;-0.25,0,1@1.5");
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_DOUBLE_EQ(segs[0].controls.throttle, 0.5);
  EXPECT_DOUBLE_EQ(segs[1].controls.steer, -0.25);
  EXPECT_DOUBLE_EQ(segs[1].duration_s, 1.5);
}

TEST(ScriptedDriver, RejectsBadSegmentsWithTheFix) {
  for (const char* bad : {"", "0,0.5@2", "0,2,0@1", "0,0,0@0", "a,b,c@1", "0,0,0@1x"}) {
    try {
      ScriptedDriver::Parse(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("scripted"), std::string::npos);
    }
  }
}

TEST(ScriptedDriver, PlaysSegmentsInTimeThenBrakes) {
  ScriptedDriver d(ScriptedDriver::Parse("0,1,0@0.1;0.5,0,0@0.1"));
  sim::WorldModel model;
  sim::WorldState state;
  std::vector<double> throttle, steer, brake;
  for (int i = 1; i <= 5; ++i) {
    state.time_s = i * model.dt_s;
    const auto c = d.Act(model, state);
    throttle.push_back(c.throttle), steer.push_back(c.steer), brake.push_back(c.brake);
  }
  EXPECT_EQ(throttle, (std::vector<double>{1, 1, 0, 0, 0}));
  EXPECT_EQ(steer, (std::vector<double>{0, 0, 0.5, 0.5, 0}));
  EXPECT_EQ(brake, (std::vector<double>{0, 0, 0, 0, 1}));
}

TEST(MakeDriver, KnowsTheBuiltInsAndRefusesOthers) {
  EXPECT_NE(MakeDriver("idle"), nullptr);
  EXPECT_NE(MakeDriver("scripted:0,0,1@1"), nullptr);
  EXPECT_THROW(MakeDriver("teacher-from-the-future"), InputError);
}

}  // namespace
}  // namespace roadschool::agents
