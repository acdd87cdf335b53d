#pragma once
// A SUMO road network (.net.xml) as a lane graph: lanes with their polylines
// and permissions, edges, junctions, and the connections between lanes
// (through the junction-internal lanes). Loading makes no assumption about who
// authored the network: netconvert output of hand-written sources and
// OpenStreetMap imports load alike.

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "roadschool/core/types.h"

namespace roadschool::map {

/// What an edge is for, as SUMO's `function` attribute.
enum class EdgeFunction { kNormal, kInternal, kCrossing, kWalkingArea, kConnector };

/// One lane: a polyline along its centre, with its permissions.
struct Lane {
  std::string id;
  int edge = -1;                 // index into RoadNetwork::edges()
  int index = 0;                 // 0 = rightmost lane of its edge
  double length_m = 0.0;         // [m] as SUMO states it
  double speed_mps = 0.0;        // [m/s] speed limit
  double width_m = 3.2;          // [m]
  bool allows_car = false;       // passenger cars may drive here
  bool allows_pedestrian = false;
  std::vector<Vec2> shape;       // centreline, in driving direction
  std::vector<double> shape_s;   // [m] arc length at each shape point
  std::vector<double> shape_z;   // [m] elevation at each shape point (bridges); empty when flat
  std::vector<int> outgoing;     // indices into RoadNetwork::connections()

  /// The point and heading (rad) at arc length s along the shape (clamped).
  Vec2 PointAt(double s_m, double* heading_rad = nullptr) const;
  /// The arc length of the point of the shape nearest to p; `distance_m`
  /// receives the distance to it.
  double Project(Vec2 p, double* distance_m = nullptr) const;
  /// The elevation at arc length s (0 for a flat lane).
  double ZAt(double s_m) const;
};

/// A link between a lane and a lane of another edge across a junction.
struct Connection {
  int from_lane = -1;        // a normal (or internal) lane
  int to_lane = -1;          // the next non-internal lane
  std::vector<int> via;      // junction-internal lanes, in driving order
  std::string tl;            // controlling traffic light id ("" = none)
  int link_index = -1;       // index into the light's state string
  char dir = 's';            // s, l, r, t (turn), L, R (partially), invalid
  char state = 'M';          // M major, m minor (yield), = equal, s stop, w all-way stop, o off, ...
};

struct Edge {
  std::string id;
  EdgeFunction function = EdgeFunction::kNormal;
  std::string from_junction, to_junction;
  std::vector<int> lanes;                  // by lane index, rightmost first
  std::vector<std::string> crossing_edges; // for crossings: the road edges crossed
  bool allows_car = false;                 // some lane allows passenger cars
  bool allows_pedestrian = false;          // some lane allows pedestrians
  double length_m = 0.0;                   // [m] of its first lane
};

struct Junction {
  std::string id;
  std::string type;  // traffic_light, priority, priority_stop, allway_stop, right_before_left, ...
  Vec2 position;
  std::vector<Vec2> shape;
};

/// One phase of a signal program: how long it lasts and the state of every link.
struct SignalPhase {
  double duration_s = 0.0;
  double max_duration_s = 0.0;  // actuated programs' upper bound (0: not given)
  std::string state;            // one character a link index (r, y, g, G, s, u, o, O)
};

/// A <tlLogic> of the network: the program SUMO runs at the signal unless told otherwise.
struct SignalProgram {
  std::string id;       // the traffic light's id (Connection::tl)
  std::string program;  // programID
  std::string type;     // static, actuated, delay_based, ...
  std::vector<SignalPhase> phases;
};

/// The whole network, immutable after Load.
class RoadNetwork {
 public:
  /// Parses a .net.xml; throws InputError naming the file on failure.
  static RoadNetwork Load(const std::string& path);

  const std::string& path() const { return path_; }
  const std::vector<Lane>& lanes() const { return lanes_; }
  const std::vector<Edge>& edges() const { return edges_; }
  const std::vector<Connection>& connections() const { return connections_; }
  const std::vector<Junction>& junctions() const { return junctions_; }
  /// The signal programs the network ships (its <tlLogic> elements), in file order.
  const std::vector<SignalProgram>& signal_programs() const { return signal_programs_; }
  /// Some lane is raised (a bridge): places in the plane can be on two levels.
  bool has_elevation() const { return has_elevation_; }
  /// The shift netconvert added to the source's coordinates (`<location netOffset>`; 0,0 when
  /// the file gives none): network x, y = source x, y + offset.
  Vec2 net_offset() const { return net_offset_; }

  /// Index of the edge / lane / junction with this id, or -1.
  int FindEdge(std::string_view id) const;
  int FindLane(std::string_view id) const;
  int FindJunction(std::string_view id) const;

  /// The car lane nearest to p (only normal edges); -1 if the network has none.
  /// `s_m` and `distance_m` receive the arc length on it and the distance.
  int NearestCarLane(Vec2 p, double* s_m = nullptr, double* distance_m = nullptr) const;

  /// The fastest route for a passenger car from edge `from` to edge `to` at
  /// the speed limits, as SUMO's default router (Dijkstra on travel time, the
  /// junction-internal lanes included): the edge indices from `from` to `to`,
  /// empty if `to` cannot be reached. A test checks it against SUMO's own.
  std::vector<int> FastestCarRoute(int from_edge, int to_edge) const;

  /// Travel time of a car route at the speed limits [s], as FastestCarRoute
  /// weighs it; infinity if two consecutive edges are not connected.
  double CarRouteTime_s(const std::vector<int>& edges) const;

  /// The car lane beside `lane` on its edge, to its left or right; -1 if none.
  int CarLaneBeside(int lane, bool left) const;
  /// The oncoming lane beside `lane` (the leftmost car lane of its edge): the leftmost car lane of
  /// the normal edge running between the same junctions the other way; -1 if none.
  int OncomingCarLane(int lane) const;

  /// Connections from any car lane of `from_edge` into any car lane of `to_edge`.
  std::vector<int> CarConnections(int from_edge, int to_edge) const;

  /// Sum of car-lane lengths on normal edges [m]: the measure traffic density scales with.
  double CarLaneLength_m() const { return car_lane_length_m_; }
  /// Sum of sidewalk-lane lengths on normal edges [m].
  double SidewalkLength_m() const { return sidewalk_length_m_; }
  /// Bounding box of all lane shapes.
  Vec2 min_corner() const { return min_; }
  Vec2 max_corner() const { return max_; }

 private:
  double EdgeTime_s(int edge) const;

  std::string path_;
  std::vector<Lane> lanes_;
  std::vector<Edge> edges_;
  std::vector<Connection> connections_;
  std::vector<Junction> junctions_;
  std::vector<SignalProgram> signal_programs_;
  std::unordered_map<std::string, int> edge_index_, lane_index_, junction_index_;
  struct Successor {
    int edge;
    double via_time_s;  // travel time through the junction
  };
  std::vector<std::vector<Successor>> car_successors_;  // edge -> edges one junction on
  double car_lane_length_m_ = 0.0, sidewalk_length_m_ = 0.0;
  Vec2 min_, max_;
  Vec2 net_offset_;
  bool has_elevation_ = false;
};

/// Parses a SUMO shape attribute "x,y[,z] x,y[,z] ..."; false on malformed text. `z`, if
/// given, receives each point's elevation (0 where it has none), or is cleared when none has one.
bool ParseShape(std::string_view text, std::vector<Vec2>* out, std::vector<double>* z = nullptr);

}  // namespace roadschool::map
