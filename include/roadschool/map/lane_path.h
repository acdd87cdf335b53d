#pragma once
// A route as a lane-level path: the lanes a car drives, edge by edge, with the
// junction-internal lanes between them, the lane changes the route needs, and
// the stop lines, lights and crossings met along it, in order.

#include <string>
#include <vector>

#include "roadschool/map/network.h"

namespace roadschool::map {

/// How a junction entry on the path is controlled.
enum class Control { kTrafficLight, kStop, kAllWayStop, kYield, kPriority, kUncontrolled };
const char* ControlName(Control c);

/// A piece of the path on one lane.
struct PathSegment {
  int lane = -1;          // index into RoadNetwork::lanes()
  double lane_s0_m = 0;   // [m] where the segment starts on its lane
  double lane_s1_m = 0;   // [m] where it ends on its lane
  double path_s0_m = 0;   // [m] where it starts along the path
  /// The arc length on its lane of path arc length s.
  double LaneS(double path_s_m) const { return lane_s0_m + (path_s_m - path_s0_m); }
};

/// The place where the path enters a junction (the stop line of its lane).
struct JunctionEntry {
  double s_m = 0;          // [m] along the path
  int connection = -1;     // index into RoadNetwork::connections()
  std::string junction;    // junction id
  Control control = Control::kUncontrolled;
  std::string tl;          // light id for kTrafficLight
  int link_index = -1;     // index into the light's state string
  double exit_s_m = 0;     // [m] where the path leaves the junction
};

/// A pedestrian crossing the path passes over.
struct CrossingOnPath {
  double s_m = 0;     // [m] along the path where the crossing's centreline meets it
  int crossing_lane = -1;
  std::string tl;     // the light that signals its pedestrians ("" = unsignalled)
  int link_index = -1;  // index into that light's state string
};

/// A lane change the route needs (from the entry lane to the exit lane of an edge).
struct LaneChange {
  double s_m = 0;       // [m] along the path, middle of the manoeuvre
  int from_lane = -1, to_lane = -1;
};

class LanePath {
 public:
  /// Builds the path along `edges` (consecutive, drivable by cars) from arc
  /// length `start_s_m` on the first edge to `end_s_m` on the last. The start
  /// lane is `start_lane` if it is a car lane of the first edge, otherwise the
  /// lane that needs the fewest lane changes. Throws InputError when two
  /// consecutive edges are not connected for cars.
  static LanePath Build(const RoadNetwork& net, const std::vector<int>& edges, double start_s_m,
                        double end_s_m, int start_lane = -1);

  double length_m() const { return length_m_; }
  const std::vector<int>& edges() const { return edges_; }
  const std::vector<PathSegment>& segments() const { return segments_; }
  const std::vector<JunctionEntry>& junctions() const { return junctions_; }
  const std::vector<CrossingOnPath>& crossings() const { return crossings_; }
  const std::vector<LaneChange>& lane_changes() const { return lane_changes_; }
  /// The driven centreline (lane changes blended in), ~1 m apart or at shape vertices.
  const std::vector<Vec2>& points() const { return points_; }
  const std::vector<double>& points_s() const { return points_s_; }

  /// Point and heading (rad) at path arc length s (clamped to the path).
  Vec2 PointAt(double s_m, double* heading_rad = nullptr) const;
  /// Projects p onto the path, searching [hint - back, hint + ahead] first and
  /// the whole path if nothing lies within 10 m there. Returns s; `lateral_m`
  /// receives the signed offset (left positive).
  double Project(Vec2 p, double hint_s_m, double* lateral_m = nullptr, double back_m = 20.0,
                 double ahead_m = 60.0) const;
  /// Projects p onto the part of the path between lo_s and hi_s only; returns
  /// s, with `lateral_m` (left positive) and `distance_m` (unsigned).
  double ProjectWindow(Vec2 p, double lo_s, double hi_s, double* lateral_m, double* distance_m) const;
  /// The segment that contains path arc length s.
  const PathSegment& SegmentAt(double s_m) const;
  /// The path's elevation at arc length s (its lane's; 0 on a flat network).
  double ZAt(const RoadNetwork& net, double s_m) const;

 private:
  double ProjectRange(Vec2 p, size_t i0, size_t i1, double* distance_m, double* lateral_m) const;
  void Append(Vec2 p);
  // Build's steps: the stretch of one edge from lane s_a on entry_lane to s_b on exit_lane (a lane
  // change blended in when they differ), and the junction through connection `conn` after it
  void AppendStretch(const RoadNetwork& net, int entry_lane, int exit_lane, double s_a, double s_b);
  void AppendJunction(const RoadNetwork& net, int conn);

  std::vector<int> edges_;
  std::vector<PathSegment> segments_;
  std::vector<JunctionEntry> junctions_;
  std::vector<CrossingOnPath> crossings_;
  std::vector<LaneChange> lane_changes_;
  std::vector<Vec2> points_;
  std::vector<double> points_s_;
  double length_m_ = 0;
};

}  // namespace roadschool::map
