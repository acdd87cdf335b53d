#pragma once
// The teacher's per-episode style, so that its demonstrations are multi-modal where driving is:
// the side an obstacle is passed on where both are right, how small a gap it takes, how fast it
// cruises within the limit. A route's `teacher_style` (suite key, or --teacher-style) names it:
// "" (none: the teacher's defaults), "random" (drawn from the episode's seed), or fixed values
// "side=left,gap=0.8,cruise=0.9". The style is privileged: datasets record it for analysis, it is
// never a student input.

#include <cstdint>
#include <string>

#include "roadschool/planner/teacher.h"

namespace roadschool::planner {

struct TeacherStyle {
  std::string side;      // "left" | "right": where an obstacle may be passed on either side; "": the default
  double gap = 1.0;      // gap acceptance: x the yield horizon and the lane-change gaps (< 1: takes smaller gaps)
  double cruise = 0.95;  // x the lane's speed limit
};

/// The style a spec names for an episode of this seed ("random": drawn from the seed: side left or
/// right with equal odds, gap 0.7 (takes marginal gaps) or 1.3 (lets them go) with equal odds, cruise
/// uniform in [0.80, 0.95]). Throws InputError naming the spec when it is malformed.
TeacherStyle DrawStyle(const std::string& spec, uint64_t seed);
/// The style of an episode: the route's spec drawn from the episode's seed and the route's id (routes
/// whose seeds overlap, 601 + repetition and 602 + repetition, still draw apart).
TeacherStyle EpisodeStyle(const sim::WorldModel& model);
/// "side=left,gap=0.70,cruise=0.87": what a dataset and a results record write.
std::string StyleName(const TeacherStyle& style);
/// The teacher's tuning with the style applied.
TeacherConfig Styled(TeacherConfig config, const TeacherStyle& style);
/// "" when `spec` is a valid style spec, else why not (for the suite loader's message).
std::string CheckStyleSpec(const std::string& spec);

}  // namespace roadschool::planner
