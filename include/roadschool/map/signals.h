#pragma once
// Signal programs that never switch, and SUMO's default timing for them.
//
// Some networks ship programs with static phases of 1,000 s and more (SUMO's
// game networks: a player switches them), so an approach stays red for a whole
// run. FrozenSignals finds them; DefaultSignalPrograms gives them the program
// netconvert builds for a signal that has none (its default timing), as an
// additional file SUMO loads beside the network (docs/suites.md, `signals`).

#include <string>
#include <vector>

#include "roadschool/map/network.h"

namespace roadschool::map {

/// A phase at least this long never ends within a run [s].
constexpr double kFrozenPhase_s = 1000.0;
/// The programID of the rebuilt programs (SUMO runs the program loaded last).
constexpr const char* kDefaultProgramId = "roadschool_default";

/// A phase that never switches within a run.
struct FrozenPhase {
  std::string signal;   // the traffic light's id
  std::string program;  // its programID
  int phase = 0;        // index in the program
  double duration_s = 0.0;
  std::string state;
};

/// The first frozen phase of every signal program that has one (a static phase, or an actuated
/// one whose maximum, of at least kFrozenPhase_s), in the network's order.
std::vector<FrozenPhase> FrozenSignals(const RoadNetwork& net);

/// An additional file (SUMO's <additional> with <tlLogic programID=kDefaultProgramId>) holding,
/// for each signal of `signals`, the program netconvert builds for it when the network's own
/// programs are left out (netconvert's plain output, rebuilt without its .tll.xml), its link
/// indices mapped onto the network's. Made once per network and signal list, in the temporary
/// folder (written to a temporary file and renamed); returns its path. Throws InputError naming
/// the network and the signal when they cannot be rebuilt: netconvert missing or failing, or the
/// rebuilt signal controlling other links than the network's. $ROADSCHOOL_NETCONVERT names the
/// netconvert to run (default: the first on PATH).
std::string DefaultSignalPrograms(const std::string& net_file, const std::vector<std::string>& signals);

}  // namespace roadschool::map
