#pragma once
// The privileged teacher: drives with full knowledge of the world (every
// actor's pose, speed and lane, every light's state), through the same
// controls as every other agent. Design (docs/teacher.md): the route's
// centreline tracked by pure pursuit; the longitudinal choice is the most
// restrictive of an intelligent-driver-model response to every constraint
// ahead — speed limits and curves, leaders and actors predicted to enter the
// ego's corridor, red and amber lights, stop signs, yielding at minor links,
// pedestrians on crossings, the route's end — with a way out of deadlocks.

#include <string>
#include <vector>

#include "roadschool/planner/control.h"
#include "roadschool/sim/world.h"

namespace roadschool::planner {

/// Why the teacher chose its speed (labels for students, overlays, debugging).
enum class Reason { kFreeRoad, kCurve, kLeader, kRedLight, kStopSign, kYield, kPedestrian, kRouteEnd };
const char* ReasonName(Reason r);

struct TeacherConfig {
  double accel_max_mps2 = 2.0;        // [m/s^2] IDM a
  double decel_comfort_mps2 = 3.0;    // [m/s^2] IDM b
  double decel_max_mps2 = 7.5;        // [m/s^2] emergency braking bound
  double time_headway_s = 1.4;        // [s] IDM T
  double gap_min_m = 3.0;             // [m] IDM s0 behind vehicles
  double stop_gap_m = 1.0;            // [m] s0 before stop lines
  double lat_accel_max_mps2 = 2.5;    // [m/s^2] in curves
  double speed_fraction = 0.95;       // of the lane's speed limit
  double yield_horizon_s = 4.5;       // [s] foes arriving sooner are yielded to
  double deadlock_s = 12.0;           // [s] waiting at a yield this long: go, carefully
  double horizon_m = 90.0;            // [m] what is considered ahead
  int waypoints = 8;                  // planned trajectory points
  double waypoint_dt_s = 0.5;         // [s] between them
};

struct TeacherOutput {
  vehicle::Controls controls;
  std::vector<Vec2> waypoints;  // [m] future positions in the ego frame, waypoint_dt_s apart
  Reason reason = Reason::kFreeRoad;
  double target_accel_mps2 = 0.0;
};

class Teacher {
 public:
  explicit Teacher(const sim::WorldModel& model, TeacherConfig config = {});
  /// One step's plan; call once per step, in order (it keeps stop-sign and deadlock state).
  TeacherOutput Plan(const sim::WorldState& state);

 private:
  struct Constraint {
    double accel;
    Reason reason;
  };
  double Idm(double v, double v0, double gap, double lead_speed, double s0) const;
  double SpeedLimitAhead(double ego_s, double v, Reason* reason) const;
  bool FoesComing(size_t junction, const sim::WorldState& s) const;
  bool GapOnLane(int lane, const sim::WorldState& s) const;

  const sim::WorldModel& model_;
  TeacherConfig config_;
  LateralController lateral_;
  LongitudinalController longitudinal_;
  std::vector<std::vector<int>> foe_lanes_;  // per junction entry: lanes whose traffic crosses ours
  std::vector<char> stop_done_;              // per junction entry: full stop made
  std::vector<double> waiting_s_;            // per junction entry: time spent yielding
  double lane_change_wait_s_ = 0.0;          // time held back from a lane change at a standstill
  double standstill_s_ = 0.0;                // stopped behind a leader this long
  double creep_s_ = 0.0;                     // > 0: creeping out of a deadlock, seconds left
  std::vector<Vec2> centreline_;             // scratch: path ahead in the ego frame
  std::vector<char> kerb_waits_;             // scratch, per crossing of the path: its pedestrians wait
};

}  // namespace roadschool::planner
