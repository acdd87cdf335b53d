#pragma once
// What the steps of one Teacher::Plan call share (teacher.cc, teacher_detour.cc).

#include <limits>

#include "roadschool/planner/teacher.h"

namespace roadschool::planner {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct Teacher::Frame {
  explicit Frame(const sim::WorldState& state) : s(state) {}
  const sim::WorldState& s;
  double v = 0.0;                            // [m/s] our speed, >= 0
  double ego_s = 0.0;                        // [m] our centre along the route
  double front_s = 0.0;                      // [m] our front bumper along the route
  double v0 = 0.0;                           // [m/s] the desired speed here
  double horizon = 0.0;                      // [m] what lies ahead and matters
  bool creeping = false;                     // creeping out of a deadlock
  Vec2 ego;                                  // [m] our centre, map frame
  Vec2 end, end_dir;                         // the route's end point and its heading there
  Constraint best{kInf, Reason::kFreeRoad};  // the most restrictive constraint so far
  // the lane change under way or next, and whether we keep to our lane for want of a gap
  const map::LaneChange* change = nullptr;
  bool hold = false;
  double from_lane_s = 0.0;  // [m] our position along the lane we change from
  // the obstacle parts PlanDetour waits behind or goes round (ConsiderActor leaves them to it)
  bool obstacles_planned = false;
  double obstacles_back_s = 0.0, obstacles_front_s = 0.0;  // [m] along the route

  void Consider(double accel, Reason reason) {
    if (accel < best.accel) best = {accel, reason};
  }
};

}  // namespace roadschool::planner
