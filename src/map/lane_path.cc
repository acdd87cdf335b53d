#include "roadschool/map/lane_path.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace roadschool::map {
namespace {

constexpr double kChangeLengthPerLane_m = 25.0;  // a lane change takes ~25 m of road
constexpr int kNoPath = 1 << 20;

Control ControlOf(const RoadNetwork& net, const Connection& c) {
  if (!c.tl.empty()) return Control::kTrafficLight;
  switch (c.state) {
    case 's': return Control::kStop;
    case 'w': return Control::kAllWayStop;
    case 'm':
    case '=': return Control::kYield;
    case 'M': return Control::kPriority;
    default: break;
  }
  (void)net;
  return Control::kUncontrolled;
}

double Smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

// intersection parameter of segments ab and cd, as a fraction along ab
bool SegmentsIntersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d, double* t_ab) {
  const Vec2 r = b - a, s = d - c;
  const double denom = Cross(r, s);
  if (std::abs(denom) < 1e-12) return false;
  const double t = Cross(c - a, s) / denom;
  const double u = Cross(c - a, r) / denom;
  if (t < 0.0 || t > 1.0 || u < 0.0 || u > 1.0) return false;
  *t_ab = t;
  return true;
}

}  // namespace

const char* ControlName(Control c) {
  switch (c) {
    case Control::kTrafficLight: return "traffic_light";
    case Control::kStop: return "stop";
    case Control::kAllWayStop: return "allway_stop";
    case Control::kYield: return "yield";
    case Control::kPriority: return "priority";
    case Control::kUncontrolled: return "uncontrolled";
  }
  return "uncontrolled";
}

void LanePath::Append(Vec2 p) {
  if (!points_.empty()) {
    const double d = Norm(p - points_.back());
    if (d < 1e-6) return;
    points_s_.push_back(points_s_.back() + d);
  } else {
    points_s_.push_back(0.0);
  }
  points_.push_back(p);
}

namespace {

// the lanes a route can take: each edge's car lanes (rightmost first) and, for entering edge i on
// its a-th car lane, the fewest lane changes to the end (cost) and the connection that achieves it (choice)
struct LanePlan {
  std::vector<std::vector<int>> car_lanes, cost, choice;
};

// car lanes of every edge, rightmost first; throws InputError for an edge with none
std::vector<std::vector<int>> CarLanes(const RoadNetwork& net, const std::vector<int>& edges) {
  std::vector<std::vector<int>> car_lanes(edges.size());
  for (size_t i = 0; i < edges.size(); ++i) {
    for (int l : net.edges()[edges[i]].lanes) {
      if (net.lanes()[l].allows_car) car_lanes[i].push_back(l);
    }
    if (car_lanes[i].empty()) {
      throw InputError("edge '" + net.edges()[edges[i]].id + "' has no lane for cars");
    }
  }
  return car_lanes;
}

// the backward pass: fewest lane changes from entering edge i on lane l to the end; throws
// InputError when two consecutive edges are not connected for cars
LanePlan PlanLanes(const RoadNetwork& net, const std::vector<int>& edges) {
  const auto& lanes = net.lanes();
  const auto& conns = net.connections();
  const size_t n = edges.size();
  LanePlan plan;
  plan.car_lanes = CarLanes(net, edges);
  const auto& car_lanes = plan.car_lanes;
  auto& cost = plan.cost;
  auto& choice = plan.choice;  // best connection from that entry lane
  cost.resize(n);
  choice.resize(n);
  cost[n - 1].assign(car_lanes[n - 1].size(), 0);
  choice[n - 1].assign(car_lanes[n - 1].size(), -1);
  for (size_t i = n - 1; i-- > 0;) {
    const auto options = net.CarConnections(edges[i], edges[i + 1]);
    if (options.empty()) {
      throw InputError("edges '" + net.edges()[edges[i]].id + "' and '" +
                       net.edges()[edges[i + 1]].id + "' are not connected for cars");
    }
    cost[i].assign(car_lanes[i].size(), kNoPath);
    choice[i].assign(car_lanes[i].size(), -1);
    for (size_t a = 0; a < car_lanes[i].size(); ++a) {
      const int entry_index = lanes[car_lanes[i][a]].index;
      for (int c : options) {
        const auto& next = car_lanes[i + 1];
        const size_t b = std::find(next.begin(), next.end(), conns[c].to_lane) - next.begin();
        if (b == next.size()) continue;
        const int total = std::abs(entry_index - lanes[conns[c].from_lane].index) + cost[i + 1][b];
        if (total < cost[i][a]) {
          cost[i][a] = total;
          choice[i][a] = c;
        }
      }
    }
  }
  return plan;
}

// the first edge's entry: `start_lane` if it is one of its car lanes, else the one with the fewest changes
size_t EntryOnFirstEdge(const LanePlan& plan, int start_lane) {
  size_t entry = std::min_element(plan.cost[0].begin(), plan.cost[0].end()) - plan.cost[0].begin();
  for (size_t a = 0; a < plan.car_lanes[0].size(); ++a) {
    if (plan.car_lanes[0][a] == start_lane) entry = a;
  }
  return entry;
}

// whether crossing edge e crosses one of the route's edges
bool CrossesRoute(const RoadNetwork& net, const Edge& e, const std::vector<int>& edges) {
  bool relevant = false;
  for (const std::string& crossed : e.crossing_edges) {
    const int ce = net.FindEdge(crossed);
    relevant |= std::find(edges.begin(), edges.end(), ce) != edges.end();
  }
  return relevant;
}

// crossings over the polyline (points, points_s): crossing lanes that cross one of the route's edges,
// each where its shape first meets the polyline, ordered along it
std::vector<CrossingOnPath> CrossingsOn(const RoadNetwork& net, const std::vector<int>& edges,
                                        const std::vector<Vec2>& points,
                                        const std::vector<double>& points_s) {
  const auto& lanes = net.lanes();
  std::vector<CrossingOnPath> crossings;
  for (size_t l = 0; l < lanes.size(); ++l) {
    const Edge& e = net.edges()[lanes[l].edge];
    if (e.function != EdgeFunction::kCrossing) continue;
    if (!CrossesRoute(net, e, edges)) continue;
    const auto& shape = lanes[l].shape;
    for (size_t k = 1; k < points.size(); ++k) {
      bool hit = false;
      for (size_t m = 1; m < shape.size() && !hit; ++m) {
        double t;
        if (SegmentsIntersect(points[k - 1], points[k], shape[m - 1], shape[m], &t)) {
          const double s = points_s[k - 1] + t * (points_s[k] - points_s[k - 1]);
          CrossingOnPath c;
          c.s_m = s;
          c.crossing_lane = static_cast<int>(l);
          // its pedestrians' signal: the link from a walking area onto it
          for (const Connection& conn : net.connections()) {
            if (conn.to_lane == static_cast<int>(l) && !conn.tl.empty()) {
              c.tl = conn.tl;
              c.link_index = conn.link_index;
              break;
            }
          }
          crossings.push_back(std::move(c));
          hit = true;
        }
      }
      if (hit) break;
    }
  }
  std::sort(crossings.begin(), crossings.end(),
            [](const CrossingOnPath& a, const CrossingOnPath& b) { return a.s_m < b.s_m; });
  return crossings;
}

}  // namespace

void LanePath::AppendStretch(const RoadNetwork& net, int entry_lane, int exit_lane, double s_a, double s_b) {
  const Lane& le = net.lanes()[entry_lane];
  const Lane& lx = net.lanes()[exit_lane];
  const double path_s = points_.empty() ? 0.0 : points_s_.back();
  if (entry_lane == exit_lane) {
    segments_.push_back({entry_lane, s_a, s_b, path_s});
    Append(le.PointAt(s_a));
    for (size_t k = 0; k < le.shape.size(); ++k) {
      if (le.shape_s[k] > s_a && le.shape_s[k] < s_b) Append(le.shape[k]);
    }
    Append(le.PointAt(s_b));
    return;
  }
  // blend from the entry lane to the exit lane around 40% of the edge
  const double available = s_b - s_a;
  const int changes = std::abs(le.index - lx.index);
  const double window = std::min(changes * kChangeLengthPerLane_m, 0.8 * available);
  const double mid = s_a + 0.4 * available;
  const double w0 = mid - 0.5 * window;
  segments_.push_back({entry_lane, s_a, mid, path_s});
  segments_.push_back({exit_lane, mid, s_b, path_s + (mid - s_a)});
  lane_changes_.push_back({path_s + (mid - s_a), entry_lane, exit_lane});
  const int steps = std::max(2, static_cast<int>(std::ceil(available)));
  for (int k = 0; k <= steps; ++k) {
    const double s = s_a + available * k / steps;
    const double w = window > 0.0 ? Smoothstep((s - w0) / window) : (s >= mid ? 1.0 : 0.0);
    const Vec2 pe = le.PointAt(s), px = lx.PointAt(s);
    Append(pe + w * (px - pe));
  }
}

void LanePath::AppendJunction(const RoadNetwork& net, int conn) {
  // the junction: its stop line is the end of the exit lane (the connection's from lane)
  const Connection& c = net.connections()[conn];
  JunctionEntry je;
  je.s_m = points_s_.back();
  je.connection = conn;
  je.junction = net.edges()[net.lanes()[c.from_lane].edge].to_junction;
  je.control = ControlOf(net, c);
  je.tl = c.tl;
  je.link_index = c.link_index;
  for (int v : c.via) {
    const Lane& lv = net.lanes()[v];
    segments_.push_back({v, 0.0, lv.shape_s.back(), points_s_.back()});
    for (Vec2 p : lv.shape) Append(p);
  }
  je.exit_s_m = points_s_.back();
  junctions_.push_back(std::move(je));
}

LanePath LanePath::Build(const RoadNetwork& net, const std::vector<int>& edges, double start_s_m,
                         double end_s_m, int start_lane) {
  if (edges.empty()) throw InputError("a route needs at least one edge");
  const LanePlan plan = PlanLanes(net, edges);
  const auto& lanes = net.lanes();
  const auto& conns = net.connections();
  const size_t n = edges.size();

  LanePath path;
  path.edges_ = edges;
  size_t entry = EntryOnFirstEdge(plan, start_lane);
  // each edge from its entry lane to its exit lane (the chosen connection's), then the junction after it
  for (size_t i = 0; i < n; ++i) {
    const int entry_lane = plan.car_lanes[i][entry];
    const int conn = plan.choice[i][entry];
    const int exit_lane = conn >= 0 ? conns[conn].from_lane : entry_lane;
    const Lane& lx = lanes[exit_lane];
    const double s_a = i == 0 ? std::clamp(start_s_m, 0.0, lanes[entry_lane].shape_s.back()) : 0.0;
    const double s_b = i + 1 == n ? std::clamp(end_s_m, s_a, lx.shape_s.back()) : lx.shape_s.back();
    path.AppendStretch(net, entry_lane, exit_lane, s_a, s_b);
    if (conn >= 0) {
      path.AppendJunction(net, conn);
      // the entry lane on the next edge is the connection's target
      const auto& next = plan.car_lanes[i + 1];
      entry = std::find(next.begin(), next.end(), conns[conn].to_lane) - next.begin();
    }
  }
  if (path.points_.size() < 2) {
    // a zero-length route still needs a direction: extend 1 m along the lane
    const Lane& l = lanes[path.segments_.front().lane];
    double heading;
    const Vec2 p = l.PointAt(start_s_m, &heading);
    path.points_ = {p, p + Vec2{std::cos(heading), std::sin(heading)}};
    path.points_s_ = {0.0, 1.0};
  }
  path.length_m_ = path.points_s_.back();
  path.crossings_ = CrossingsOn(net, edges, path.points_, path.points_s_);
  return path;
}

Vec2 LanePath::PointAt(double s_m, double* heading_rad) const {
  s_m = std::clamp(s_m, 0.0, length_m_);
  size_t i = std::upper_bound(points_s_.begin(), points_s_.end(), s_m) - points_s_.begin();
  i = std::clamp<size_t>(i, 1, points_.size() - 1);
  const Vec2 a = points_[i - 1], b = points_[i];
  const double seg = points_s_[i] - points_s_[i - 1];
  const double u = seg > 0.0 ? (s_m - points_s_[i - 1]) / seg : 0.0;
  if (heading_rad) *heading_rad = std::atan2(b.y - a.y, b.x - a.x);
  return a + u * (b - a);
}

double LanePath::ProjectRange(Vec2 p, size_t i0, size_t i1, double* distance_m,
                              double* lateral_m) const {
  double best = std::numeric_limits<double>::infinity(), best_s = 0.0, best_lat = 0.0;
  for (size_t i = std::max<size_t>(i0, 1); i <= i1 && i < points_.size(); ++i) {
    const Vec2 a = points_[i - 1], ab = points_[i] - a;
    const double len2 = Dot(ab, ab);
    const double u = len2 > 0.0 ? std::clamp(Dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    const Vec2 q = a + u * ab;
    const double d = Norm(p - q);
    if (d < best) {
      best = d;
      best_s = points_s_[i - 1] + u * (points_s_[i] - points_s_[i - 1]);
      best_lat = Cross(ab, p - a) >= 0.0 ? d : -d;
    }
  }
  *distance_m = best;
  if (lateral_m) *lateral_m = best_lat;
  return best_s;
}

double LanePath::Project(Vec2 p, double hint_s_m, double* lateral_m, double back_m,
                         double ahead_m) const {
  const auto lo = std::lower_bound(points_s_.begin(), points_s_.end(), hint_s_m - back_m);
  const auto hi = std::upper_bound(points_s_.begin(), points_s_.end(), hint_s_m + ahead_m);
  const size_t i0 = lo == points_s_.begin() ? 0 : (lo - points_s_.begin()) - 1;
  const size_t i1 = std::min<size_t>(hi - points_s_.begin(), points_.size() - 1);
  double d;
  const double s = ProjectRange(p, i0, i1, &d, lateral_m);
  if (d <= 10.0) return s;
  return ProjectRange(p, 0, points_.size() - 1, &d, lateral_m);
}

double LanePath::ProjectWindow(Vec2 p, double lo_s, double hi_s, double* lateral_m, double* distance_m) const {
  const auto lo = std::lower_bound(points_s_.begin(), points_s_.end(), lo_s);
  const auto hi = std::upper_bound(points_s_.begin(), points_s_.end(), hi_s);
  const size_t i0 = lo == points_s_.begin() ? 0 : (lo - points_s_.begin()) - 1;
  const size_t i1 = std::min<size_t>(hi - points_s_.begin(), points_.size() - 1);
  return ProjectRange(p, i0, i1, distance_m, lateral_m);
}

const PathSegment& LanePath::SegmentAt(double s_m) const {
  for (size_t i = segments_.size(); i-- > 0;) {
    if (segments_[i].path_s0_m <= s_m) return segments_[i];
  }
  return segments_.front();
}

double LanePath::ZAt(const RoadNetwork& net, double s_m) const {
  if (!net.has_elevation()) return 0.0;  // (called every step: skip the segment search on flat towns)
  const PathSegment& seg = SegmentAt(s_m);
  const Lane& lane = net.lanes()[seg.lane];
  return lane.ZAt(seg.LaneS(s_m));
}

}  // namespace roadschool::map
