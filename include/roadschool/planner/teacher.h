#pragma once
// The privileged teacher: drives with full knowledge of the world (every
// actor's pose, speed and lane, every light's state), through the same
// controls as every other agent. Design (docs/teacher.md): the route's
// centreline tracked by pure pursuit; the longitudinal choice is the most
// restrictive of an intelligent-driver-model response to every constraint
// ahead — speed limits and curves, leaders and actors predicted to enter the
// ego's corridor, red and amber lights, stop signs, yielding at minor links,
// pedestrians on crossings, the route's end — with a way out of deadlocks. Scenario events'
// actors are read by their roles: obstacles are gone round (a lateral offset of the driven line,
// onto a lane beside or, when it is free, the oncoming lane), emergency vehicles are made room for.

#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "roadschool/planner/control.h"
#include "roadschool/sim/world.h"

namespace roadschool::planner {

/// Why the teacher chose its speed (labels for students, overlays, debugging).
enum class Reason { kFreeRoad, kCurve, kLeader, kRedLight, kStopSign, kYield, kPedestrian, kRouteEnd };
const char* ReasonName(Reason r);

/// The side an obstacle is passed on where a lane running our way lies beside it on both sides.
enum class PassSide { kLeft, kRight, kEither };
const char* PassSideName(PassSide s);
/// "left" | "right" | "either" (PassSideName's inverse); false for anything else.
bool ParsePassSide(std::string_view name, PassSide* out);

/// The teacher's tuning: every number its plan uses (docs/teacher.md says why each is what it is).
struct TeacherConfig {
  // the intelligent driver model (IDM) behind every constraint
  double accel_max_mps2 = 2.0;         // [m/s^2] IDM a
  double decel_comfort_mps2 = 3.0;     // [m/s^2] IDM b
  double decel_max_mps2 = 7.5;         // [m/s^2] emergency braking bound
  double time_headway_s = 1.4;         // [s] IDM T
  double gap_min_m = 3.0;              // [m] IDM s0 behind vehicles
  double pedestrian_gap_m = 2.0;       // [m] IDM s0 behind pedestrians in the corridor
  double stop_gap_m = 1.0;             // [m] s0 before stop lines
  double min_desired_speed_mps = 1.0;  // [m/s] IDM v0 never below this (a lane with a tiny limit)

  // what is looked at
  double horizon_m = 90.0;         // [m] what is considered ahead
  double horizon_margin_m = 30.0;  // [m] ... at least this past the comfortable stopping distance
  double behind_m = 2.0;           // [m] actors whose centre is this far behind ours are ignored
  double project_behind_m = 5.0;   // [m] points are projected onto the path from this far behind us

  // speed limits and curves
  double speed_fraction = 0.95;             // [-] of the lane's speed limit
  double lat_accel_max_mps2 = 2.5;          // [m/s^2] in curves
  double limit_horizon_margin_m = 15.0;     // [m] lower limits looked for this past the comfortable stop
  double limit_step_m = 2.0;                // [m] between the points the limits ahead are sampled at
  double curvature_chord_m = 3.0;           // [m] between the three lane points a curvature is measured from
  double curve_min_curvature_per_m = 1e-3;  // [1/m] flatter is no curve

  // actors in the corridor, and those forecast to enter it
  double vehicle_margin_m = 0.4;     // [m] corridor margin around a vehicle's footprint
  double pedestrian_margin_m = 0.9;  // [m] ... around a pedestrian on the road
  double kerbside_margin_m = 0.3;    // [m] ... around one on a sidewalk or walking area (passed)
  double creep_margin_m = 0.1;       // [m] ... around a vehicle while creeping out of a deadlock
  double moving_mps = 0.3;           // [m/s] an actor slower than this stands (forecasts, foes, pedestrians)
  double standing_mps = 0.5;         // [m/s] a leader slower than this along the path is a stop line
  double sweep_beside_m = 2.5;       // [m] a vehicle standing this far outside the corridor is checked against
  double sweep_relax_m = 5.0;        // [m] ... our footprint swept along the driven line, our offset from it
                                     //     and heading error now fading out over this distance
  double sweep_stop_m = 0.5;         // [m] ... stopping this short of where the two would touch
  double walk_across_mps = 0.5;      // [m/s] a pedestrian crossing the corridor faster is let leave it...
  double walk_across_gap_m = 3.0;    // [m] ... when at least this far ahead
  double walk_across_spare_s = 1.5;  // [s] ... and out of it this long before we arrive
  double drive_across_mps = 4.0;     // [m/s] as a scenario vehicle driving across faster (it will not stop)
  double plan_speed_min_mps = 0.5;   // [m/s] arrival times are reckoned at no less than this speed
  double forecast_step_s = 0.5;      // [s] a mover's forecast positions are this far apart...
  double forecast_s = 3.0;           // [s] ... up to this far ahead, at constant speed
  double scenario_forecast_s = 5.0;  // [s] ... and this far for a scenario actor (role kScenario: it will not yield)
  double forecast_min_angle_rad = 0.5;  // [rad] a laneless vehicle's forecast counts only crossing us at more
  double forecast_reach_lengths =
      3.0;  // [lengths] a forecast meeting counts if we are within v t + this many car lengths
  double forecast_stop_gap_m = 2.0;  // [m] the stop before a forecast meeting, behind the mover's back
  double cut_in_coolness = 0.99;     // [-] the ACC model's c, for a leader of role kScenario (one cut in)...
  double cut_in_decel_mps2 = 1.5;    // [m/s^2] ... braking about this much more than the CAH needs...
  double cut_in_braking_mps2 = 1.0;  // [m/s^2] ... unless it brakes harder than this (then the IDM's answer)
  double wary_mps = 8.0;             // [m/s] past a standing scenario actor (role kScenario) beside our way...
  double wary_m = 25.0;              // [m] ... from this far before it...
  double wary_lat_m = 4.0;           // [m] ... when it is this near the corridor

  // junctions: lights, stop signs, yielding
  double junction_passed_m = 0.3;       // [m] a junction's line this far behind the bumper is passed
  double amber_extra_decel_mps2 = 1.0;  // [m/s^2] at amber, stop if it takes at most decel_comfort + this
  double stop_sign_reach_m = 3.5;       // [m] a stop sign's stop counts within this of its line...
  double stopped_mps = 0.05;            // [m/s] ... below this speed
  double standstill_mps = 0.1;          // [m/s] slower: waiting (yield, deadlock and lane-change clocks run)
  double yield_horizon_s = 4.5;         // [s] foes arriving sooner are yielded to
  double yield_clear_margin_s = 2.0;    // [s] ... as are those arriving before we clear the junction + this
  double foe_timed_mps = 1.0;           // [m/s] foes slower than this are not timed to the junction
  double foe_pulling_away_m = 6.0;      // [m] a foe moving this near its line is on its way in
  double foe_approach_m = 80.0;         // [m] foes are watched this far up their approaches, across edges
  double deadlock_s = 12.0;             // [s] waiting at a yield this long: go, carefully
  double junction_box_min_m = 3.0;      // [m] junctions at least this long are keep-clear boxes

  // keep-clear zones: crossings and junction boxes
  double crossing_zone_margin_m = 0.5;  // [m] a crossing's zone reaches this past its edges
  double keep_clear_back_m = 0.3;       // [m] a stop moved out of a zone leaves the bumper this far before it
  double earlier_crossing_back_m = 0.5;  // [m] ... for a pedestrian's stop, before an earlier crossing

  // pedestrians at crossings
  double crossing_behind_m = 1.0;  // [m] crossings whose middle is this far behind the bumper are passed
  double crossing_ahead_m = 40.0;  // [m] crossings farther ahead are not watched yet
  double crossing_watch_m = 9.0;   // [m] pedestrians this near where the route meets a crossing are watched
  double crossing_end_margin_m = 0.25;     // [m] on the crossing's lane, not this near its ends (the kerb)
  double crossing_after_junction_m = 6.0;  // [m] a crossing this far past a junction's exit guards it
  double stepping_on_m = 1.5;              // [m] a moving pedestrian this near the crossing steps on
  double approach_m = 4.0;                 // [m] one walking towards it from this near approaches...
  double approach_mps = 0.3;               // [m/s] ... at more than this towards it
  double pulling_away_mps = 2.0;  // [m/s] slower, we are pulling away (approachers count; no clearing ahead)
  double pedestrian_reach_m = 2.5;  // [m] a pedestrian reaches our path this far before the meeting point
  double clear_spare_s = 1.5;       // [s] we pass one still far if over the crossing this long before it
  double crossing_stop_m = 1.5;     // [m] the stop line for a crossing, before its near edge
  double oblique_min_sine = 0.5;    // [-] the crossing's half-width is widened by 1/sine, to at most 2x
  double crossing_cleared_m = 0.5;  // [m] a bumper past the stop line by this is on the crossing: clear it
  double kerb_horizon_m = 60.0;     // [m] signalled crossings this near: pedestrians wait at the kerb if
  double pull_away_mps2 = 1.5;      // [m/s^2] ... our time to be over it, pulling away at this,
  double kerb_spare_s = 2.0;        // [s] ... plus this, ends before their light turns
  double kerb_stop_m = 1.5;         // [m] a forecast meeting this near such a crossing ends at its kerb

  // the route's end, lane changes, deadlocks
  double route_end_overrun_m = 1.5;  // [m] stop this far past the route's end (with the bumper half a car on)
  double lane_change_before_m = 30.0;     // [m] a lane change's window starts this before its point...
  double lane_change_lookahead_m = 15.0;  // [m] ... and is looked at once that start is this near the bumper
  double lane_change_after_m = 15.0;      // [m] ... until our centre is this past its point
  double gap_beside_m = 2.0;              // [m] no gap on the target lane: a car beside us (or this near)...
  double gap_behind_min_m = 5.0;          // [m] ... one behind nearer than max(this,
  double gap_behind_s = 0.8;              // [s]    this times its speed)
  double gap_closing_s = 3.0;             // [s] ... or closing in on us within this
  double gap_ahead_min_m = 4.0;           // [m] ... or one ahead nearer than max(this,
  double gap_ahead_s = 0.5;               // [s]    this times our speed)
  double merge_follower_decel_mps2 = 3.0;  // [m/s^2] held back deadlock_s from a way round by a lane beside: a
                                           // gap behind is one its car stops in at this (SUMO's cars brake for
                                           // the ego in their way, sim/ego_in_the_way.h), closing or not
  double lane_end_margin_m = 0.5;         // [m] still on the old lane up to this before its end
  double lane_end_stop_m = 1.0;           // [m] a held lane change stops this before its lane's end
  double creep_speed_mps = 2.0;           // [m/s] creeping out of a deadlock
  double creep_s = 4.0;                   // [s] for this long

  // going round obstacles (actors of role kObstacle standing in the corridor): a lateral offset of
  // the driven line, blended in, held while beside them, blended back; onto a lane beside that runs
  // our way, or, where there is none, the oncoming lane when it is free for long enough
  PassSide pass_side = PassSide::kLeft;    // with lanes our way on both sides (kEither: the first with a gap, left first)
  double detour_lat_accel_mps2 = 1.0;      // [m/s^2] a blend is long enough for this lateral acceleration at our speed...
  double detour_lat_accel_max_mps2 = 2.5;  // [m/s^2] ... and not begun where it would need more (it slows first)
  double detour_radius_min_m = 6.5;        // [m] ... and never tighter than this (1.4 times the car's turning circle)...
  double detour_radius_tight_m = 5.0;      // [m] ... nor, begun at walking pace (stopped close behind), than this
  double obstacle_group_m = 10.0;          // [m] obstacle parts this near one another are gone round as one
  double obstacle_before_m = 1.5;          // [m] out by the whole offset with the bumper this far before them...
  double obstacle_after_m = 3.0;           // [m] ... until the rear is this far past their front
  double obstacle_wait_slack_m = 2.0;      // [m] waiting for a way round: room for the tightest blend and this much more
  double pass_clearance_m = 0.6;           // [m] room beside an obstacle passed by the oncoming lane (> vehicle_margin_m)
  double oncoming_lat_accel_mps2 = 2.0;    // [m/s^2] a blend onto and off the oncoming lane is designed for this
  double oncoming_look_m = 250.0;          // [m] oncoming vehicles this far ahead are timed...
  double oncoming_margin_s = 2.0;          // [s] ... and reach the detour's end this long after we are back in lane,
  double oncoming_gone_s = 0.5;            // [s] ... or have gone by us this long before we begin to move out

  // making room for an emergency vehicle (role kEmergency) coming up behind on our lane
  double emergency_near_m = 80.0;       // [m] this near behind: to the lane on our right, or keep right in ours
  double emergency_passed_m = 10.0;     // [m] ... until its rear is this far ahead of our front
  double emergency_keep_right_m = 0.6;  // [m] keeping right in our lane: this far right of its centre...
  double emergency_slow_mps = 4.0;      // [m/s] ... and at most this fast until it has passed

  // steering and the planned trajectory
  double pursuit_reach_m = 30.0;  // [m] the centreline handed to pure pursuit reaches this far...
  double pursuit_step_m = 1.5;    // [m] ... in points this far apart
  int waypoints = 8;              // planned trajectory points
  double waypoint_dt_s = 0.5;     // [s] between them
  int waypoint_substeps = 5;      // integration steps between two waypoints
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
  /// The teacher keeps a reference to the model: a temporary one would dangle.
  explicit Teacher(const sim::WorldModel&& model, TeacherConfig config = {}) = delete;
  /// One step's plan; call once per step, in order (it keeps stop-sign and deadlock state).
  TeacherOutput Plan(const sim::WorldState& state);

 private:
  struct Constraint {
    double accel;
    Reason reason;
  };
  struct Frame;  // what one Plan call's steps share (teacher_frame.h)
  /// A lateral offset of the driven line over a stretch of the route (teacher_detour.cc): round an
  /// obstacle, or out of an emergency vehicle's way. Along the route, of our centre: from in_s0 to
  /// in_s1 the offset blends in; it is held until the return begins at out_s0 and is over at out_s1.
  struct Detour {
    bool active = false;
    bool oncoming = false;   // by the oncoming lane
    bool emergency = false;  // making room: held until the emergency vehicle has passed
    bool returning = false;  // the way back has begun (out_s0, out_s1 are set)
    int lane = -1;           // the lane it goes onto (the route's own when keeping right in it)
    int back_lane = -1;      // the route's lane it comes back to
    double offset_m = 0.0;   // [m] left of the route's line, + left
    double in_s0_m = 0.0, in_s1_m = 0.0;  // [m]
    double release_s_m = std::numeric_limits<double>::infinity();  // [m] the way back may begin here
    double out_s0_m = 0.0, out_s1_m = 0.0;                           // [m]
    double slow_mps = -1.0;  // [m/s] >= 0: a speed to keep to meanwhile
    ActorHandle actor = -1;  // the emergency vehicle
    double OffsetAt(double s_m) const;
  };
  /// A way round an obstacle: the lane, the offset onto it, whether it is the oncoming one.
  struct Way {
    int lane = -1;
    bool oncoming = false;
    double offset_m = 0.0;  // [m] + left
  };
  /// Obstacle parts ahead in the corridor, gone round as one (teacher_detour.cc).
  struct ObstacleGroup {
    double back_s_m = 0.0, front_s_m = 0.0;  // [m] along the route
    double left_m = 0.0, right_m = 0.0;      // [m] their extent across, left of the route's line (+ left)
  };
  double Idm(double v, double v0, double gap, double lead_speed, double s0) const;
  double CutIn(double v, double v0, double gap, double lead_speed, double lead_accel, double s0) const;
  double ScenarioAccel(const Actor& a) const;
  double SpeedLimitAhead(double ego_s, double v, Reason* reason) const;
  bool FoesComing(size_t junction, const sim::WorldState& s) const;
  void FindFoeApproaches();  // fills foe_approaches_ from foe_lanes_
  bool GapOnLane(int lane, const sim::WorldState& s, bool cooperative = false) const;

  // the steps of Plan, in order
  Frame Begin(const sim::WorldState& s) const;
  void ConsiderLimits(Frame& f) const;
  void MarkKerbWaits(const Frame& f);
  void ConsiderActor(Frame& f, const Actor& a) const;
  void ConsiderJunctions(Frame& f);
  void ConsiderCrossings(Frame& f) const;
  void ConsiderPedestrian(Frame& f, const map::CrossingOnPath& c, Vec2 meet, bool kerb_waits,
                          const Actor& a) const;
  void UpdateDeadlock(Frame& f);
  void HoldLaneChange(Frame& f);
  void PlanDetour(Frame& f);  // round obstacles, out of an emergency vehicle's way (teacher_detour.cc)
  void Steer(const Frame& f, TeacherOutput* out);
  void PlanTrajectory(const Frame& f, TeacherOutput* out) const;

  // what the steps share
  void CrossingZone(const map::CrossingOnPath& e, double* start, double* end) const;
  double BeforeZone(double line_s, double front_s, double start, double end, double back_m) const;
  double KeepClear(const Frame& f, double line_s) const;
  void StopAt(Frame& f, double line_s, Reason reason) const;
  double Project(const Frame& f, Vec2 p, double* lat) const;
  bool OtherLevel(const Actor& a, double path_s) const;
  bool Kerbside(const Actor& a) const;
  bool StopsAtKerb(const Actor& a, double path_s) const;
  Vec2 DrivenPoint(double s_m) const;  // the route's line at s, the detour's offset on it

  // the detour's steps (teacher_detour.cc)
  void UpdateDetour(Frame& f);
  bool MakeRoom(Frame& f);
  void GoRound(Frame& f);
  bool FindObstacleGroup(const Frame& f, ObstacleGroup* g);
  int WaysRound(const ObstacleGroup& g, Way ways[2]) const;
  bool WayFree(const Frame& f, const Way& w, double in_s0, double in_s1, double out_s1) const;
  bool KeepsMovement(const Way& w, double entry_s) const;
  bool OncomingFree(const Frame& f, const Way& w, double in_s0, double in_s1, double out_s1) const;
  double BlendLength(double v, double offset_m, double lat_accel_mps2, double radius_m) const;
  double LateralOf(int lane, double s_m) const;
  double SweptHit(const Frame& f, const Actor& a, double margin_m, double look_m) const;
  double BlendClearOfJunctions(double design, double offset_m, double* hold_s) const;
  double WayBeginsAt(const Way& w, double from_s, double hold_s) const;
  double LatAccel(bool oncoming) const;

  const sim::WorldModel& model_;
  TeacherConfig config_;
  LateralController lateral_;
  LongitudinalController longitudinal_;
  std::vector<std::vector<int>> foe_lanes_;  // per junction entry: lanes whose traffic crosses ours
  // per junction entry: the lanes upstream of its foe lanes (sorted by lane), each with the distance
  // from its end to the foe's stop line: on short edges (OpenStreetMap's) a fast foe is still there
  std::vector<std::vector<std::pair<int, double>>> foe_approaches_;
  std::vector<char> stop_done_;              // per junction entry: full stop made
  std::vector<double> waiting_s_;            // per junction entry: time spent yielding
  double lane_change_wait_s_ = 0.0;          // time held back from a lane change at a standstill
  double standstill_s_ = 0.0;                // stopped behind a leader this long
  double creep_s_ = 0.0;                     // > 0: creeping out of a deadlock, seconds left
  double detour_wait_s_ = 0.0;               // time held back at a standstill from a way round
  std::vector<Vec2> centreline_;             // scratch: path ahead in the ego frame
  std::vector<char> kerb_waits_;             // scratch, per crossing of the path: its pedestrians wait
  Detour detour_;                            // the offset of the driven line under way, if any
  std::vector<ObstacleGroup> obstacles_;     // scratch: obstacle parts ahead, by their back
  std::vector<std::pair<ActorHandle, double>> scenario_speeds_;  // last step's speeds of scenario actors [m/s]
};

}  // namespace roadschool::planner
