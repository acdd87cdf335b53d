#include "roadschool/map/signals.h"

#include <gtest/gtest.h>
#include <pugixml.hpp>
#include <unistd.h>


#include "roadschool/core/types.h"
#include "test_util.h"

namespace roadschool::map {
namespace {

// the grid town with signal A0's first phase lasting `seconds`, in the test's scratch folder
std::string FrozenGrid(int seconds, const std::string& name) {
  static const roadschool::testing::ScratchDir dir("signals_test");
  return roadschool::testing::FrozenGrid(dir / (name + ".net.xml"), seconds);
}

TEST(Signals, FindsTheFrozenPhaseAndOnlyIt) {
  const std::string file = FrozenGrid(10000, "frozen_grid");
  const RoadNetwork net = RoadNetwork::Load(file);
  const std::vector<FrozenPhase> frozen = FrozenSignals(net);
  ASSERT_EQ(frozen.size(), 1u);
  EXPECT_EQ(frozen[0].signal, "A0");
  EXPECT_EQ(frozen[0].phase, 0);
  EXPECT_EQ(frozen[0].duration_s, 10000.0);
  EXPECT_TRUE(FrozenSignals(*roadschool::testing::Net("grid")).empty());
  // a phase just under the bound is a long phase, not a frozen one
  EXPECT_TRUE(FrozenSignals(RoadNetwork::Load(FrozenGrid(999, "long_grid"))).empty());
}

// the rebuilt program is netconvert's: the grid's own A0 (authored: 25 s greens, 8 s left turns,
// 1 s all-red) becomes netconvert's default (greens of 28 s and left turns of 6 s with this
// network's crossings), on the network's link indices
TEST(Signals, RebuildsNetconvertsDefaultProgramOnTheNetworksLinks) {
  const std::string file = FrozenGrid(10000, "rebuild_grid");
  const std::string add = DefaultSignalPrograms(file, {"A0"});
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file(add.c_str()));
  const pugi::xml_node logic = doc.child("additional").child("tlLogic");
  EXPECT_STREQ(logic.attribute("id").value(), "A0");
  EXPECT_STREQ(logic.attribute("programID").value(), kDefaultProgramId);
  EXPECT_FALSE(logic.next_sibling("tlLogic"));
  const RoadNetwork net = RoadNetwork::Load(file);
  size_t width = 0;
  for (const SignalProgram& p : net.signal_programs()) {
    if (p.id == "A0") width = p.phases[0].state.size();
  }
  double cycle = 0.0;
  int phases = 0, greens = 0;
  for (pugi::xml_node ph : logic.children("phase")) {
    const double d = ph.attribute("duration").as_double();
    const std::string state = ph.attribute("state").value();
    EXPECT_EQ(state.size(), width);
    EXPECT_GT(d, 0.0);
    EXPECT_LT(d, 60.0);
    cycle += d;
    ++phases;
    greens += state.find('G') != std::string::npos;
  }
  EXPECT_EQ(phases, 10);
  EXPECT_GE(greens, 2);
  EXPECT_DOUBLE_EQ(cycle, 90.0);  // 2 x (28 + 5 + 3 + 6 + 3): netconvert's default cycle here
  // made once: the second call finds the file
  EXPECT_EQ(DefaultSignalPrograms(file, {"A0"}), add);
}

TEST(Signals, ANetconvertThatFailsIsAnErrorNamingTheNetwork) {
  const std::string file = FrozenGrid(12345, "broken_grid");
  ::setenv("ROADSCHOOL_NETCONVERT", "/bin/false", 1);
  try {
    DefaultSignalPrograms(file, {"A0"});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file + ": its signals cannot be rebuilt"), std::string::npos) << e.what();
  }
  ::unsetenv("ROADSCHOOL_NETCONVERT");
  // and a signal netconvert builds no program for
  try {
    DefaultSignalPrograms(file, {"no_such_signal"});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("signal 'no_such_signal' cannot be rebuilt"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace roadschool::map
