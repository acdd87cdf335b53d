#include "roadschool/map/network.h"

#include <pugixml.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <queue>
#include <sstream>

namespace roadschool::map {
namespace {

// whether a SUMO permission list (allow/disallow tokens) names a class
bool NamesClass(std::string_view list, std::string_view vclass) {
  size_t pos = 0;
  while (pos < list.size()) {
    size_t end = list.find(' ', pos);
    if (end == std::string_view::npos) end = list.size();
    std::string_view token = list.substr(pos, end - pos);
    if (token == vclass || token == "all") return true;
    pos = end + 1;
  }
  return false;
}

// SUMO's rule: allow wins if given, else everything but disallow
bool Permits(const pugi::xml_node& lane, std::string_view vclass) {
  if (auto allow = lane.attribute("allow")) return NamesClass(allow.value(), vclass);
  if (auto disallow = lane.attribute("disallow")) return !NamesClass(disallow.value(), vclass);
  return true;
}

EdgeFunction ParseFunction(std::string_view f) {
  if (f == "internal") return EdgeFunction::kInternal;
  if (f == "crossing") return EdgeFunction::kCrossing;
  if (f == "walkingarea") return EdgeFunction::kWalkingArea;
  if (f == "connector") return EdgeFunction::kConnector;
  return EdgeFunction::kNormal;
}

double SegmentProjection(Vec2 a, Vec2 b, Vec2 p, double* t) {
  const Vec2 ab = b - a;
  const double len2 = Dot(ab, ab);
  double u = len2 > 0.0 ? Dot(p - a, ab) / len2 : 0.0;
  u = std::clamp(u, 0.0, 1.0);
  *t = u;
  return Norm(p - (a + u * ab));
}

}  // namespace

bool ParseShape(std::string_view text, std::vector<Vec2>* out, std::vector<double>* z) {
  out->clear();
  bool raised = false;
  if (z) z->clear();
  const char* p = text.data();
  const char* end = text.data() + text.size();
  while (p < end) {
    while (p < end && *p == ' ') ++p;
    if (p >= end) break;
    double v[3] = {0, 0, 0};
    int n = 0;
    while (p < end && *p != ' ') {
      if (n == 3) return false;
      auto [next, ec] = std::from_chars(p, end, v[n]);
      if (ec != std::errc()) return false;
      ++n;
      p = next;
      if (p < end && *p == ',') ++p;
    }
    if (n < 2) return false;
    out->push_back({v[0], v[1]});
    if (z) z->push_back(v[2]);
    raised |= v[2] != 0.0;
  }
  if (z && !raised) z->clear();
  return out->size() >= 2;
}

namespace {

// the shape segment [i - 1, i] holding arc length s (clamped to the shape) and the fraction u along it
size_t Locate(const std::vector<double>& shape_s, double s_m, double* u) {
  s_m = std::clamp(s_m, 0.0, shape_s.back());
  const size_t i = std::clamp<size_t>(std::upper_bound(shape_s.begin(), shape_s.end(), s_m) - shape_s.begin(), 1,
                                      shape_s.size() - 1);
  const double seg = shape_s[i] - shape_s[i - 1];
  *u = seg > 0.0 ? (s_m - shape_s[i - 1]) / seg : 0.0;
  return i;
}

}  // namespace

double Lane::ZAt(double s_m) const {
  if (shape_z.empty()) return 0.0;
  double u;
  const size_t i = Locate(shape_s, s_m, &u);
  return shape_z[i - 1] + u * (shape_z[i] - shape_z[i - 1]);
}

Vec2 Lane::PointAt(double s_m, double* heading_rad) const {
  double u;
  const size_t i = Locate(shape_s, s_m, &u);
  const Vec2 a = shape[i - 1], b = shape[i];
  if (heading_rad) *heading_rad = std::atan2(b.y - a.y, b.x - a.x);
  return a + u * (b - a);
}

double Lane::Project(Vec2 p, double* distance_m) const {
  double best = std::numeric_limits<double>::infinity(), best_s = 0.0;
  for (size_t i = 1; i < shape.size(); ++i) {
    double t;
    const double d = SegmentProjection(shape[i - 1], shape[i], p, &t);
    if (d < best) {
      best = d;
      best_s = shape_s[i - 1] + t * (shape_s[i] - shape_s[i - 1]);
    }
  }
  if (distance_m) *distance_m = best;
  return best_s;
}

namespace {

// the parsed document's <net> element; throws InputError when the file is unreadable or not a network
pugi::xml_node OpenNet(pugi::xml_document* doc, const std::string& path) {
  const pugi::xml_parse_result parsed = doc->load_file(path.c_str());
  if (!parsed) {
    throw InputError(path + ": cannot read the SUMO network (" + parsed.description() +
                     "); build it with netconvert or give the path of a .net.xml");
  }
  const pugi::xml_node root = doc->child("net");
  if (!root) throw InputError(path + ": not a SUMO network (no <net> element)");
  return root;
}

// an <edge>'s own attributes (its lanes are read apart)
Edge ReadEdge(const pugi::xml_node& e) {
  Edge edge;
  edge.id = e.attribute("id").value();
  edge.function = ParseFunction(e.attribute("function").value());
  edge.from_junction = e.attribute("from").value();
  edge.to_junction = e.attribute("to").value();
  std::istringstream crossed(e.attribute("crossingEdges").value());
  for (std::string id; crossed >> id;) edge.crossing_edges.push_back(id);
  return edge;
}

// a <lane> of edge `edge_idx`, with its shape's arc lengths; throws InputError on a malformed shape
Lane ReadLane(const pugi::xml_node& l, EdgeFunction function, int edge_idx, const std::string& path) {
  Lane lane;
  lane.id = l.attribute("id").value();
  lane.edge = edge_idx;
  lane.index = l.attribute("index").as_int();
  lane.length_m = l.attribute("length").as_double();
  lane.speed_mps = l.attribute("speed").as_double();
  lane.width_m = l.attribute("width").as_double(3.2);
  lane.allows_car = Permits(l, "passenger") && function != EdgeFunction::kCrossing &&
                    function != EdgeFunction::kWalkingArea;
  lane.allows_pedestrian = Permits(l, "pedestrian");
  if (!ParseShape(l.attribute("shape").value(), &lane.shape, &lane.shape_z)) {
    throw InputError(path + ": lane '" + lane.id + "' has a malformed shape attribute");
  }
  lane.shape_s.resize(lane.shape.size());
  lane.shape_s[0] = 0.0;
  for (size_t i = 1; i < lane.shape.size(); ++i) {
    lane.shape_s[i] = lane.shape_s[i - 1] + Norm(lane.shape[i] - lane.shape[i - 1]);
  }
  return lane;
}

// a <junction>: id, type, centre and outline (which may be empty)
Junction ReadJunction(const pugi::xml_node& j) {
  Junction junction;
  junction.id = j.attribute("id").value();
  junction.type = j.attribute("type").value();
  junction.position = {j.attribute("x").as_double(), j.attribute("y").as_double()};
  ParseShape(j.attribute("shape").value(), &junction.shape);  // may be empty
  return junction;
}

// a raw lane-to-lane link of a <connection>
struct Link {
  int to_lane;
  int via_lane;
  std::string tl;
  int link_index;
  char dir, state;
};

// the raw links keyed by from lane (internal links included); a connection naming an unknown edge or
// lane is skipped
std::vector<std::vector<Link>> ReadLinks(const pugi::xml_node& root, const RoadNetwork& net) {
  std::vector<std::vector<Link>> links(net.lanes().size());
  for (pugi::xml_node c : root.children("connection")) {
    const int from_edge = net.FindEdge(c.attribute("from").value());
    const int to_edge = net.FindEdge(c.attribute("to").value());
    if (from_edge < 0 || to_edge < 0) continue;
    const auto& fl = net.edges()[from_edge].lanes;
    const auto& tl = net.edges()[to_edge].lanes;
    const int fi = c.attribute("fromLane").as_int(-1), ti = c.attribute("toLane").as_int(-1);
    if (fi < 0 || ti < 0 || fi >= static_cast<int>(fl.size()) || ti >= static_cast<int>(tl.size())) {
      continue;
    }
    Link link;
    link.to_lane = tl[ti];
    link.via_lane = net.FindLane(c.attribute("via").value());
    link.tl = c.attribute("tl").value();
    link.link_index = c.attribute("linkIndex").as_int(-1);
    link.dir = c.attribute("dir").value()[0] ? c.attribute("dir").value()[0] : 's';
    link.state = c.attribute("state").value()[0] ? c.attribute("state").value()[0] : 'M';
    links[fl[fi]].push_back(std::move(link));
  }
  return links;
}

// the connection of a link from non-internal lane `from`, with its chain of internal lanes
Connection ChainConnection(const std::vector<std::vector<Link>>& links, int from, const Link& link) {
  Connection conn;
  conn.from_lane = from;
  conn.to_lane = link.to_lane;
  conn.tl = link.tl;
  conn.link_index = link.link_index;
  conn.dir = link.dir;
  conn.state = link.state;
  int via = link.via_lane;
  // follow internal lanes (internal junctions split them) up to the target
  for (int guard = 0; via >= 0 && guard < 16; ++guard) {
    conn.via.push_back(via);
    // an internal lane links on to the same target, possibly via another internal lane
    int next = -1;
    for (const Link& l2 : links[via]) {
      if (l2.to_lane == link.to_lane) {
        next = l2.via_lane;
        break;
      }
    }
    via = next;
  }
  return conn;
}

// whether a car can take connection c (its lanes and internal lanes all allow cars), and its time
// through the internal lanes
bool CarPassage(const std::vector<Lane>& lanes, const Connection& c, double* via_time_s) {
  if (!lanes[c.from_lane].allows_car || !lanes[c.to_lane].allows_car) return false;
  bool via_ok = true;
  double via_time = 0.0;
  for (int v : c.via) {
    via_ok &= lanes[v].allows_car;
    via_time += lanes[v].length_m / std::max(lanes[v].speed_mps, 0.1);
  }
  *via_time_s = via_time;
  return via_ok;
}

}  // namespace

RoadNetwork RoadNetwork::Load(const std::string& path) {
  pugi::xml_document doc;
  const pugi::xml_node root = OpenNet(&doc, path);

  RoadNetwork net;
  net.path_ = path;
  net.min_ = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  net.max_ = {-net.min_.x, -net.min_.y};
  if (const pugi::xml_attribute offset = root.child("location").attribute("netOffset")) {
    // "x,y": netconvert's shift of the source coordinates
    const std::string_view text = offset.value();
    const size_t comma = text.find(',');
    double v[2];
    const bool ok = comma != std::string_view::npos &&
                    std::from_chars(text.data(), text.data() + comma, v[0]).ptr == text.data() + comma &&
                    std::from_chars(text.data() + comma + 1, text.data() + text.size(), v[1]).ptr ==
                        text.data() + text.size() &&
                    std::isfinite(v[0]) && std::isfinite(v[1]);
    if (!ok) {
      throw InputError(path + ": <location netOffset=\"" + std::string(text.substr(0, 40)) +
                       "\"> is not an x,y pair of numbers");
    }
    net.net_offset_ = {v[0], v[1]};
  }

  // edges and their lanes, with the network's totals and bounds
  for (pugi::xml_node e : root.children("edge")) {
    Edge edge = ReadEdge(e);
    const int edge_idx = static_cast<int>(net.edges_.size());
    for (pugi::xml_node l : e.children("lane")) {
      Lane lane = ReadLane(l, edge.function, edge_idx, path);
      net.has_elevation_ |= !lane.shape_z.empty();
      for (Vec2 p : lane.shape) {
        net.min_ = {std::min(net.min_.x, p.x), std::min(net.min_.y, p.y)};
        net.max_ = {std::max(net.max_.x, p.x), std::max(net.max_.y, p.y)};
      }
      if (edge.function == EdgeFunction::kNormal) {
        if (lane.allows_car) net.car_lane_length_m_ += lane.length_m;
        if (lane.allows_pedestrian && !lane.allows_car) net.sidewalk_length_m_ += lane.length_m;
      }
      edge.allows_car |= lane.allows_car;
      edge.allows_pedestrian |= lane.allows_pedestrian;
      const int lane_idx = static_cast<int>(net.lanes_.size());
      net.lane_index_[lane.id] = lane_idx;
      net.lanes_.push_back(std::move(lane));
      edge.lanes.push_back(lane_idx);
    }
    std::sort(edge.lanes.begin(), edge.lanes.end(),
              [&](int a, int b) { return net.lanes_[a].index < net.lanes_[b].index; });
    if (!edge.lanes.empty()) edge.length_m = net.lanes_[edge.lanes[0]].length_m;
    net.edge_index_[edge.id] = edge_idx;
    net.edges_.push_back(std::move(edge));
  }

  for (pugi::xml_node j : root.children("junction")) {
    Junction junction = ReadJunction(j);
    net.junction_index_[junction.id] = static_cast<int>(net.junctions_.size());
    net.junctions_.push_back(std::move(junction));
  }

  for (pugi::xml_node t : root.children("tlLogic")) {
    SignalProgram program{t.attribute("id").value(), t.attribute("programID").value(), t.attribute("type").value(), {}};
    for (pugi::xml_node ph : t.children("phase")) {
      program.phases.push_back({ph.attribute("duration").as_double(), ph.attribute("maxDur").as_double(),
                                ph.attribute("state").value()});
    }
    net.signal_programs_.push_back(std::move(program));
  }

  // connections between non-internal lanes, with their chain of internal lanes
  const std::vector<std::vector<Link>> links = ReadLinks(root, net);
  for (size_t from = 0; from < net.lanes_.size(); ++from) {
    if (net.edges_[net.lanes_[from].edge].function == EdgeFunction::kInternal) continue;
    for (const Link& link : links[from]) {
      const int idx = static_cast<int>(net.connections_.size());
      net.lanes_[from].outgoing.push_back(idx);
      net.connections_.push_back(ChainConnection(links, static_cast<int>(from), link));
    }
  }

  // edge-level successor graph for cars
  net.car_successors_.assign(net.edges_.size(), {});
  for (const Connection& c : net.connections_) {
    double via_time;
    if (!CarPassage(net.lanes_, c, &via_time)) continue;
    const int to_edge = net.lanes_[c.to_lane].edge;
    auto& succ = net.car_successors_[net.lanes_[c.from_lane].edge];
    auto it = std::find_if(succ.begin(), succ.end(), [&](const Successor& s) { return s.edge == to_edge; });
    if (it == succ.end()) {
      succ.push_back({to_edge, via_time});
    } else {
      it->via_time_s = std::min(it->via_time_s, via_time);
    }
  }
  if (net.lanes_.empty()) throw InputError(path + ": the network has no lanes");
  return net;
}

int RoadNetwork::FindEdge(std::string_view id) const {
  auto it = edge_index_.find(std::string(id));
  return it == edge_index_.end() ? -1 : it->second;
}
int RoadNetwork::FindLane(std::string_view id) const {
  if (id.empty()) return -1;
  auto it = lane_index_.find(std::string(id));
  return it == lane_index_.end() ? -1 : it->second;
}
int RoadNetwork::FindJunction(std::string_view id) const {
  auto it = junction_index_.find(std::string(id));
  return it == junction_index_.end() ? -1 : it->second;
}

int RoadNetwork::NearestCarLane(Vec2 p, double* s_m, double* distance_m) const {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity(), best_s = 0.0;
  for (size_t i = 0; i < lanes_.size(); ++i) {
    const Lane& lane = lanes_[i];
    if (!lane.allows_car || edges_[lane.edge].function != EdgeFunction::kNormal) continue;
    double d;
    const double s = lane.Project(p, &d);
    if (d < best_d) {
      best_d = d;
      best_s = s;
      best = static_cast<int>(i);
    }
  }
  if (s_m) *s_m = best_s;
  if (distance_m) *distance_m = best_d;
  return best;
}

double RoadNetwork::EdgeTime_s(int edge) const {
  double speed = 0.1;
  for (int l : edges_[edge].lanes) {
    if (lanes_[l].allows_car) speed = std::max(speed, lanes_[l].speed_mps);
  }
  return edges_[edge].length_m / speed;
}

double RoadNetwork::CarRouteTime_s(const std::vector<int>& edges) const {
  if (edges.empty()) return std::numeric_limits<double>::infinity();
  double t = EdgeTime_s(edges[0]);
  for (size_t i = 1; i < edges.size(); ++i) {
    const auto& succ = car_successors_[edges[i - 1]];
    auto it = std::find_if(succ.begin(), succ.end(), [&](const Successor& s) { return s.edge == edges[i]; });
    if (it == succ.end()) return std::numeric_limits<double>::infinity();
    t += it->via_time_s + EdgeTime_s(edges[i]);
  }
  return t;
}

std::vector<int> RoadNetwork::FastestCarRoute(int from_edge, int to_edge) const {
  if (from_edge < 0 || to_edge < 0 || !edges_[from_edge].allows_car || !edges_[to_edge].allows_car) {
    return {};
  }
  if (from_edge == to_edge) return {from_edge};
  // Dijkstra on travel time at the speed limit: an edge costs its length over
  // its fastest car lane's speed, a junction its internal lanes' time
  std::vector<double> cost(edges_.size(), std::numeric_limits<double>::infinity());
  std::vector<int> previous(edges_.size(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  cost[from_edge] = EdgeTime_s(from_edge);
  open.push({cost[from_edge], from_edge});
  while (!open.empty()) {
    const auto [c, e] = open.top();
    open.pop();
    if (c > cost[e]) continue;
    if (e == to_edge) break;
    for (const Successor& s : car_successors_[e]) {
      const double next = c + s.via_time_s + EdgeTime_s(s.edge);
      if (next < cost[s.edge]) {
        cost[s.edge] = next;
        previous[s.edge] = e;
        open.push({next, s.edge});
      }
    }
  }
  if (previous[to_edge] < 0) return {};
  std::vector<int> route;
  for (int e = to_edge; e >= 0; e = previous[e]) route.push_back(e);
  std::reverse(route.begin(), route.end());
  return route;
}

std::vector<int> RoadNetwork::CarConnections(int from_edge, int to_edge) const {
  std::vector<int> out;
  for (int l : edges_[from_edge].lanes) {
    if (!lanes_[l].allows_car) continue;
    for (int c : lanes_[l].outgoing) {
      const Connection& conn = connections_[c];
      if (lanes_[conn.to_lane].edge != to_edge || !lanes_[conn.to_lane].allows_car) continue;
      bool via_ok = true;
      for (int v : conn.via) via_ok &= lanes_[v].allows_car;
      if (via_ok) out.push_back(c);
    }
  }
  return out;
}

int RoadNetwork::CarLaneBeside(int lane, bool left) const {
  const Lane& l = lanes_[lane];
  const auto& on_edge = edges_[l.edge].lanes;
  const int k = l.index + (left ? 1 : -1);
  if (k < 0 || k >= static_cast<int>(on_edge.size())) return -1;
  return lanes_[on_edge[k]].allows_car ? on_edge[k] : -1;
}

int RoadNetwork::OncomingCarLane(int lane) const {
  if (CarLaneBeside(lane, true) >= 0) return -1;  // not the leftmost lane: no oncoming lane beside
  const Edge& ours = edges_[lanes_[lane].edge];
  for (const Edge& e : edges_) {
    if (e.function != EdgeFunction::kNormal || e.from_junction != ours.to_junction ||
        e.to_junction != ours.from_junction) {
      continue;
    }
    for (auto it = e.lanes.rbegin(); it != e.lanes.rend(); ++it) {
      if (lanes_[*it].allows_car) return *it;
    }
  }
  return -1;
}

}  // namespace roadschool::map
