#include "roadschool/io/carla_import.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include "roadschool/io/suite.h"
#include "roadschool/map/carla_routes.h"
#include "roadschool/map/network.h"
#include "roadschool/sim/world.h"

namespace roadschool::io {
namespace fs = std::filesystem;
namespace {

// CARLA's towns (the Leaderboard's and the co-simulation's); "_Opt" names the same layout
constexpr const char* kCarlaTowns[] = {"Town01", "Town02",   "Town03", "Town04", "Town05", "Town06",
                                       "Town07", "Town10HD", "Town11", "Town12", "Town13", "Town15"};
constexpr double kSameEdgeSlack_m =
    1.0;  // a position this little behind the last on its edge is the same place
constexpr double kTriggerHeading_deg =
    45.0;  // a trigger facing farther off the route's heading belongs to another way

constexpr double kPi = 3.14159265358979323846;

std::string Fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

// text from the file as a message or a YAML comment shows it: printable, one line, not too long
std::string Shown(const std::string& s, size_t max = 60) {
  std::string out;
  for (char c : s.substr(0, max)) {
    const unsigned char u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7f) ? c : '?';
  }
  return s.size() > max ? out + "..." : out;
}

// a YAML double-quoted string
std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else {
      out += (u >= 0x20 && u < 0x7f) ? c : '?';
    }
  }
  return out + "\"";
}

std::string BaseTown(const std::string& town) {
  const std::string opt = "_Opt";
  if (town.size() > opt.size() && town.compare(town.size() - opt.size(), opt.size(), opt) == 0) {
    return town.substr(0, town.size() - opt.size());
  }
  return town;
}
bool IsCarlaTown(const std::string& town) {
  return std::any_of(std::begin(kCarlaTowns), std::end(kCarlaTowns),
                     [&](const char* t) { return BaseTown(town) == t; });
}

bool StartsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }
bool IsObstacle(const std::string& t) {
  return StartsWith(t, "ParkedObstacle") || StartsWith(t, "Accident") ||
         StartsWith(t, "ConstructionObstacle");
}

// CARLA is left-handed (y to the right): the network's y is the offset's minus CARLA's
Vec2 ToNet(const map::CarlaPoint& p, Vec2 offset) { return {p.x + offset.x, offset.y - p.y}; }
double NetHeading(double yaw_deg) { return -yaw_deg * kPi / 180.0; }
double AngleOff_deg(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * kPi)) * 180.0 / kPi; }

// a route or a scenario that cannot be imported (listed, never dropped silently)
struct Skip {
  std::string why;
};

// a position on a road: its car lane and where on it
struct Place {
  int lane = -1, edge = -1;
  double s_m = 0.0;
  int line = 0;
};

// what one import shares between its steps
struct Job {
  const CarlaImportOptions& options;
  const map::RoadNetwork& net;
  std::shared_ptr<const map::RoadNetwork> net_ptr;
  CarlaImport* result;

  [[noreturn]] void Fail(int line, const std::string& element, const std::string& what) const {
    throw InputError(options.routes_file + ":" + std::to_string(line) + ": <" + element + ">: " + what);
  }
};

// ---------------------------------------------------------------- positions onto lanes

// the car lane of a road nearest to p (facing `heading` within 90 degrees, when given), or the
// junction point it is; an error when p is far from every car lane (a wrong offset)
bool Snap(const Job& job, const map::CarlaPoint& cp, const char* element, Place* out) {
  const Vec2 p = ToNet(cp, job.result->offset);
  const double heading = NetHeading(cp.yaw_deg);
  double best_road = std::numeric_limits<double>::infinity(), best_any = best_road, best_s = 0.0;
  int best_lane = -1;
  for (size_t i = 0; i < job.net.lanes().size(); ++i) {
    const map::Lane& lane = job.net.lanes()[i];
    const map::EdgeFunction f = job.net.edges()[lane.edge].function;
    if (!lane.allows_car || (f != map::EdgeFunction::kNormal && f != map::EdgeFunction::kInternal)) continue;
    double d;
    const double s = lane.Project(p, &d);
    best_any = std::min(best_any, d);
    if (f != map::EdgeFunction::kNormal || d >= best_road) continue;
    double lane_heading;
    lane.PointAt(s, &lane_heading);
    if (cp.has_yaw && AngleOff_deg(lane_heading, heading) > 90.0) continue;  // the other way
    best_road = d;
    best_s = s;
    best_lane = static_cast<int>(i);
  }
  if (best_any > kCarlaOffNetwork_m) {
    job.Fail(cp.line, element,
             Fmt("CARLA (%.1f, %.1f) is (%.1f, ", cp.x, cp.y, p.x) + Fmt("%.1f) on the network, ", p.y) +
                 (std::isfinite(best_any) ? Fmt("%.1f m from its nearest car lane", best_any)
                                          : std::string("which has no car lane")) +
                 Fmt(" (at most %.0f m): is the offset right? (", kCarlaOffNetwork_m) +
                 Fmt("%.2f,%.2f from ", job.result->offset.x, job.result->offset.y) +
                 job.result->offset_source +
                 "; --offset X,Y sets it: network x = CARLA x + X, y = Y - CARLA y)");
  }
  // a road's lane, unless the point lies inside a junction
  if (best_lane < 0 || best_road > kCarlaOnLane_m || best_road > best_any + 0.5) return false;
  out->lane = best_lane;
  out->edge = job.net.lanes()[best_lane].edge;
  out->s_m = best_s;
  out->line = cp.line;
  return true;
}

// ---------------------------------------------------------------- the places a route needs

// the edges from a to b as BuildWorldModel routes them
std::vector<int> Leg(const map::RoadNetwork& net, const Place& a, const Place& b) {
  if (a.edge == b.edge && b.s_m >= a.s_m) return {a.edge};
  if (a.edge == b.edge) return {};  // a loop back onto the same edge: not a route of ours
  return net.FastestCarRoute(a.edge, b.edge);
}

std::vector<int> Joined(std::vector<int> a, const std::vector<int>& b) {
  if (a.empty() || b.empty()) return {};
  a.insert(a.end(), b.begin() + 1, b.end());
  return a;
}

// start, the waypoints the fastest route needs to pass every place in order, end
std::vector<Place> Reduce(const Job& job, const std::vector<Place>& places) {
  // positions on one edge in order are one place: the start keeps the first of its run, the end
  // the last of its
  std::vector<Place> merged;
  for (const Place& p : places) {
    if (!merged.empty() && merged.back().edge == p.edge && p.s_m >= merged.back().s_m - kSameEdgeSlack_m)
      continue;
    merged.push_back(p);
  }
  const Place& last = places.back();  // in the last run, always
  if (merged.size() == 1) merged.push_back(last);
  merged.back().s_m = std::max(merged.back().s_m, last.s_m);
  merged.back().line = last.line;
  for (size_t i = 1; i < merged.size(); ++i) {
    if (Leg(job.net, merged[i - 1], merged[i]).empty()) {
      const std::string why =
          merged[i - 1].edge == merged[i].edge
              ? Fmt("the position at line %.0f lies behind the one before it on edge '", merged[i].line) +
                    job.net.edges()[merged[i].edge].id + "' (a loop: not a route of ours)"
              : "edge '" + job.net.edges()[merged[i].edge].id +
                    Fmt("' (line %.0f) cannot be reached by car from edge '", merged[i].line) +
                    job.net.edges()[merged[i - 1].edge].id + "'";
      throw Skip{why};
    }
  }
  // a waypoint is needed where the route without it differs
  std::vector<Place> kept = {merged.front()};
  for (size_t i = 1; i + 1 < merged.size(); ++i) {
    const Place& prev = kept.back();
    const std::vector<int> with =
        Joined(Leg(job.net, prev, merged[i]), Leg(job.net, merged[i], merged[i + 1]));
    if (Leg(job.net, prev, merged[i + 1]) != with) kept.push_back(merged[i]);
  }
  kept.push_back(merged.back());
  return kept;
}

// ---------------------------------------------------------------- scenarios onto events

// a parameter's value as a number (CARLA's default when it is not given)
double ParamNumber(const Job& job, const map::CarlaScenario& sc, const char* name, double fallback) {
  const map::CarlaParam* p = sc.Param(name);
  if (!p) return fallback;
  for (const auto& [key, value] : p->attrs) {
    if (key != "value") continue;
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(v) || std::abs(v) > 1e7) {
      job.Fail(p->line, name, "value \"" + Shown(value) + "\" is not a number");
    }
    return v;
  }
  job.Fail(p->line, name, "missing attribute 'value'");
}

// the `direction` parameter: left or right (CARLA's default: right)
std::string Direction(const Job& job, const map::CarlaScenario& sc) {
  const map::CarlaParam* p = sc.Param("direction");
  if (!p) return "right";
  for (const auto& [key, value] : p->attrs) {
    if (key != "value") continue;
    if (value != "left" && value != "right")
      job.Fail(p->line, "direction", "value \"" + Shown(value) + "\" is not left or right");
    return value;
  }
  job.Fail(p->line, "direction", "missing attribute 'value'");
}

// a CARLA scenario as our event, placed where CARLA places its actors; `how` says so
sim::ScenarioEvent MapScenario(const Job& job, const map::CarlaScenario& sc, double trigger_s,
                               std::string* how) {
  sim::ScenarioEvent e;
  e.type = sc.type;
  std::set<std::string> read;
  const std::string& t = sc.type;
  *how = Fmt("trigger point at %.1f m", trigger_s);
  if (IsObstacle(t)) {
    // route_obstacles.py / construction_crash_vehicle.py: the obstacle `distance` past the trigger,
    // leaning to `direction`, so that the way round is the other side
    const double d = ParamNumber(job, sc, "distance", StartsWith(t, "Construction") ? 100.0 : 120.0);
    read.insert("distance");
    e.at_m = trigger_s + d;
    *how += Fmt(" + distance %.0f m", d);
    if (t.find("TwoWays") == std::string::npos) {
      const std::string dir = Direction(job, sc);
      read.insert("direction");
      e.side = dir == "right" ? "left" : "right";
      *how += "; leaning " + dir + ", passed on the " + e.side;
    }
  } else if (t == "HardBreakRoute") {
    e.at_m = trigger_s;  // hard_break.py: the leader brakes as the ego passes the trigger
  } else if (t == "StaticCutIn") {
    // cut_in_with_static_vehicle.py: parked cars on the `direction` lane from `distance` past the trigger
    const double d = ParamNumber(job, sc, "distance", 100.0);
    read.insert({"distance", "direction"});
    e.at_m = trigger_s + d;
    e.side = Direction(job, sc);
    *how += Fmt(" + distance %.0f m", d) + "; from the " + e.side;
  } else if (t == "HighwayCutIn") {
    // highway_cut_in.py: the car merges as the ego passes the trigger
    e.at_m = trigger_s;
    e.trigger_route_m = trigger_s;
  } else if (t == "DynamicObjectCrossing" || t == "ParkingCrossingPedestrian") {
    // object_crash_vehicle.py: the blocker and the pedestrian `distance` past the trigger
    const double d = ParamNumber(job, sc, "distance", 12.0);
    read.insert({"distance", "direction"});
    if (Direction(job, sc) == "left")
      throw Skip{"direction left: roadschool's pedestrian steps out from the right kerb only"};
    e.at_m = trigger_s + d;
    *how += Fmt(" + distance %.0f m", d);
  } else if (StartsWith(t, "OppositeVehicle")) {
    // opposite_vehicle_taking_priority.py: at the junction after the trigger, from `direction`
    e.at_m = trigger_s;
    e.side = Direction(job, sc);
    read.insert("direction");
    *how += "; from the " + e.side;
  } else {
    // yield_to_emergency_vehicle.py: the ambulance `distance` behind the ego at the trigger
    const double d = ParamNumber(job, sc, "distance", 140.0);
    read.insert("distance");
    if (d < 1.0 || d > 500.0) throw Skip{Fmt("distance %.0f m is out of roadschool's range (1 to 500 m)", d)};
    e.at_m = trigger_s;
    e.trigger_route_m = trigger_s;
    e.distance_m = d;
    *how += Fmt("; ambulance %.0f m behind", d);
  }
  std::string unread;
  for (const map::CarlaParam& p : sc.params) {
    if (!read.count(p.name) && unread.find(" " + p.name + ",") == std::string::npos)
      unread += " " + p.name + ",";
  }
  if (!unread.empty()) *how += "; not mapped:" + unread.substr(0, unread.size() - 1);
  return e;
}

// a scenario as an event on the route, checked there as the suite's loader checks it
struct Candidate {
  sim::ScenarioEvent event;
  sim::PlannedEvent planned;
  double span_from_m = 0.0;  // [m] the event acts on the route from here to planned.end_m
  std::string what, how;
};

Candidate PlaceScenario(const Job& job, const map::CarlaScenario& sc, const sim::WorldModel& model) {
  if (!sim::FindScenarioType(sc.type)) throw Skip{"no roadschool event of this type"};
  double lateral, d;
  const Vec2 p = ToNet(sc.trigger, job.result->offset);
  const double s = model.path.ProjectWindow(p, 0.0, model.path.length_m(), &lateral, &d);
  if (d > kCarlaTriggerNear_m) {
    throw Skip{Fmt("its trigger point is %.1f m from the route (at most %.0f m)", d, kCarlaTriggerNear_m)};
  }
  double heading;
  model.path.PointAt(s, &heading);
  const double off = AngleOff_deg(heading, NetHeading(sc.trigger.yaw_deg));
  if (sc.trigger.has_yaw && off > kTriggerHeading_deg) {
    throw Skip{Fmt(
        "its trigger faces %.0f degrees off the route's heading there (a scenario of the other way)", off)};
  }
  Candidate c;
  c.event = MapScenario(job, sc, s, &c.how);
  c.event.at_m = std::round(c.event.at_m * 10.0) / 10.0;  // as written
  if (c.event.trigger_route_m >= 0)
    c.event.trigger_route_m = std::round(c.event.trigger_route_m * 10.0) / 10.0;
  try {
    c.planned = sim::PlanEvents({c.event}, job.net, model.path).front();  // what the suite's loader checks
  } catch (const InputError& err) {
    const std::string why = err.what();
    throw Skip{why.rfind(": ", 0) == 0 ? why.substr(2) : why};
  }
  // HardBreakRoute's leader drives ahead of the ego from the route's start (sim/events.cc)
  c.span_from_m = c.event.type == "HardBreakRoute" ? 0.0 : std::min(c.planned.trigger_m, c.planned.at_m);
  c.how = Shown(sc.name) + " (line " + std::to_string(sc.line) + "): " + c.how;
  return c;
}

// the route's events: each scenario of a type we play, placed on the route, in route order, one at
// a time (an event whose stretch of the route overlaps the one before it is skipped)
void ImportScenarios(const Job& job, const map::CarlaRoute& route, const sim::WorldModel& model,
                     CarlaImportedRoute* out) {
  std::vector<Candidate> candidates;
  for (const map::CarlaScenario& sc : route.scenarios) {
    const std::string what =
        "scenario " + Shown(sc.name) + " (" + Shown(sc.type) + ", line " + std::to_string(sc.line) + ")";
    try {
      candidates.push_back(PlaceScenario(job, sc, model));
      candidates.back().what = what;
    } catch (const Skip& skip) {
      out->skipped.push_back({what, skip.why});
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.span_from_m < b.span_from_m; });
  const Candidate* last = nullptr;
  for (const Candidate& c : candidates) {
    if (last && c.span_from_m < last->planned.end_m) {
      out->skipped.push_back(
          {c.what,
           last->event.type +
               Fmt(" at %.1f m acts on the route up to %.1f m, ", last->event.at_m, last->planned.end_m) +
               Fmt("this one from %.1f m", c.span_from_m) +
               (c.event.type == "HardBreakRoute" ? " (its leader drives ahead of the ego from the start)"
                                                 : "") +
               ": one event at a time"});
      continue;
    }
    out->events.push_back(c.event.type + Fmt(" at %.1f m <- ", c.event.at_m) + c.how);
    out->spec.events.push_back(c.event);
    last = &c;
  }
}

// ---------------------------------------------------------------- one route

CarlaImportedRoute ImportRoute(const Job& job, const map::CarlaRoute& route, const std::string& id) {
  CarlaImportedRoute out;
  out.carla_id = route.id;
  out.line = route.line;
  out.positions = route.positions.size();
  out.leaderboard1 = route.leaderboard1;
  const char* element = route.leaderboard1 ? "waypoint" : "position";
  std::vector<Place> places;
  for (const map::CarlaPoint& cp : route.positions) {
    Place p;
    if (Snap(job, cp, element, &p)) places.push_back(p);  // a junction's point is only checked below
  }
  if (places.size() < 2)
    throw Skip{"fewer than 2 of its positions lie on a road's lane (the others inside junctions)"};
  const std::vector<Place> kept = Reduce(job, places);

  sim::RouteSpec& r = out.spec;
  r.id = id;
  r.map = job.result->map;
  r.net_file = job.net.path();
  r.source = job.options.routes_file + ":" + std::to_string(route.line) + ": route " + Shown(route.id);
  auto place = [&](const Place& p) {
    sim::Place q;
    q.edge = job.net.edges()[p.edge].id;
    q.pos_m = std::floor(std::min(p.s_m, job.net.edges()[p.edge].length_m) * 100.0) / 100.0;  // as written
    return q;
  };
  r.start = place(kept.front());
  r.start.lane = job.net.lanes()[kept.front().lane].index;
  for (size_t i = 1; i + 1 < kept.size(); ++i) r.waypoints.push_back(place(kept[i]));
  r.end = place(kept.back());
  sim::WorldModel model;
  try {
    model = sim::BuildWorldModel(r, job.net_ptr);
  } catch (const InputError& e) {
    throw Skip{e.what()};
  }
  out.length_m = model.path.length_m();
  if (out.length_m < kMinRouteLength_m)
    throw Skip{Fmt("it is %.1f m long (at least %.0f m)", out.length_m, kMinRouteLength_m)};
  // the route found must pass every CARLA position, in order
  double s = 0.0;
  for (const map::CarlaPoint& cp : route.positions) {
    double lateral, d;
    const double at = model.path.ProjectWindow(ToNet(cp, job.result->offset), s, out.length_m, &lateral, &d);
    if (d > kCarlaFollow_m) {
      throw Skip{Fmt("the route found passes %.1f m from the position at line %.0f (at most ", d, cp.line) +
                 Fmt("%.0f m): its lanes do not follow CARLA's there", kCarlaFollow_m)};
    }
    if (d > out.farthest_m) out.farthest_m = d, out.farthest_line = cp.line;
    s = at;
  }
  ImportScenarios(job, route, model, &out);
  return out;
}

// ---------------------------------------------------------------- the suite file

std::string PlaceYaml(const sim::Place& p, bool with_lane) {
  std::string s = "{edge: " + Quote(p.edge) + Fmt(", pos: %.2f", p.pos_m);
  if (with_lane) s += ", lane: " + std::to_string(p.lane);
  return s + "}";
}

std::string EventYaml(const sim::ScenarioEvent& e) {
  std::string s = "{type: " + e.type + Fmt(", at: %.1f", e.at_m);
  if (!e.side.empty()) s += ", side: " + e.side;
  if (e.distance_m >= 0) s += Fmt(", distance: %.0f", e.distance_m);
  if (e.trigger_route_m >= 0) s += Fmt(", trigger: {route_m: %.1f}", e.trigger_route_m);
  return s + "}";
}

std::string SuiteYaml(const CarlaImport& imp, const std::string& name) {
  std::string y = "# written by roadschool import-carla-routes (docs/carla.md); the report:\n";
  for (const std::string& line : CarlaImportReport(imp)) y += "#   " + Shown(line, 400) + "\n";
  y += "suite: " + Quote(name) + "\n";
  y += "description: " +
       Quote("CARLA Leaderboard routes of " + fs::path(imp.routes_file).filename().string() + " (town " +
             imp.town + ") on " + fs::path(imp.net_file).filename().string()) +
       "\n";
  y += "routes:\n";
  for (const CarlaImportedRoute& r : imp.routes) {
    y += "  # CARLA route " + Shown(r.carla_id) + " (line " + std::to_string(r.line) + ")\n";
    for (const CarlaSkip& s : r.skipped)
      y += "  #   skipped " + Shown(s.what, 200) + ": " + Shown(s.why, 300) + "\n";
    y += "  - id: " + Quote(r.spec.id) + "\n";
    y += "    map: " + Quote(r.spec.map) + "\n";
    y += "    start: " + PlaceYaml(r.spec.start, true) + "\n";
    if (!r.spec.waypoints.empty()) {
      y += "    waypoints:\n";
      for (const sim::Place& w : r.spec.waypoints) y += "      - " + PlaceYaml(w, false) + "\n";
    }
    y += "    end: " + PlaceYaml(r.spec.end, false) + "\n";
    if (!r.spec.events.empty()) {
      y += "    events:\n";
      for (size_t i = 0; i < r.spec.events.size(); ++i) {
        y += "      - " + EventYaml(r.spec.events[i]) + "  # " + Shown(r.events[i], 300) + "\n";
      }
    }
  }
  return y;
}

// the suite, written to a temporary file, loaded as any suite would be, then renamed
void WriteSuite(const CarlaImport& imp, const std::string& out, const std::string& name) {
  const std::string tmp = out + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << SuiteYaml(imp, name);
    f.close();
    if (!f) throw InputError(out + ": cannot write the suite (is its folder writable?)");
  }
  std::error_code ec;
  try {
    LoadSuite(tmp);
  } catch (const InputError& e) {
    fs::remove(tmp, ec);
    throw std::runtime_error(std::string("the imported suite does not load (a bug of the import): ") +
                             e.what());
  }
  fs::rename(tmp, out, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(out + ": cannot write the suite (" + ec.message() + ")");
  }
}

// the suite's `map` value for the network: a built map's name, sumo:..., or a path from the suite's folder
std::string MapValue(const CarlaImportOptions& o, const std::string& net_file) {
  if (o.net.find(".net.xml") == std::string::npos || StartsWith(o.net, "sumo:")) return o.net;
  std::error_code ec;
  const std::string stem = fs::path(net_file).filename().string();
  const std::string name = stem.substr(0, stem.size() - std::string(".net.xml").size());
  const std::string built = ResolveMap(name, ".");
  if (!built.empty() && fs::equivalent(built, net_file, ec)) return name;
  const fs::path folder = fs::absolute(fs::path(o.out)).parent_path();
  return fs::relative(fs::absolute(net_file), folder, ec).generic_string();
}

}  // namespace

CarlaImport ImportCarlaRoutes(const CarlaImportOptions& o) {
  CarlaImport imp;
  imp.routes_file = o.routes_file;
  const std::vector<map::CarlaRoute> routes = map::ReadCarlaRoutes(o.routes_file);
  imp.net_file = ResolveMap(o.net, ".");
  if (imp.net_file.empty()) {
    throw InputError("--net: no network '" + Shown(o.net) +
                     "' (a .net.xml file, a built map name or sumo:RELATIVE)");
  }
  const fs::path out_folder = fs::absolute(fs::path(o.out)).parent_path();
  std::error_code ec;
  if (!fs::is_directory(out_folder, ec)) throw InputError("--out: " + o.out + ": its folder does not exist");
  auto net = std::make_shared<const map::RoadNetwork>(map::RoadNetwork::Load(imp.net_file));
  const std::string file = fs::path(imp.net_file).filename().string();
  imp.town = !o.town.empty() ? o.town : file.substr(0, file.find(".net.xml"));
  imp.map = MapValue(o, imp.net_file);
  imp.offset = o.has_offset ? o.offset : net->net_offset();
  imp.offset_source = o.has_offset ? "--offset" : "the network's netOffset";
  const Job job{o, *net, net, &imp};

  // the routes of the network's town; another town's are listed, an unknown town is an error
  std::set<std::string> towns, ids;
  for (const map::CarlaRoute& r : routes) {
    const std::string what =
        "route " + Shown(r.id) + " (town " + Shown(r.town) + ", line " + std::to_string(r.line) + ")";
    towns.insert(r.town);
    if (BaseTown(r.town) != BaseTown(imp.town)) {
      if (!IsCarlaTown(r.town)) {
        std::string list;
        for (const char* t : kCarlaTowns) list += (list.empty() ? "" : ", ") + std::string(t);
        job.Fail(r.line, "route",
                 "route '" + Shown(r.id) + "': unknown town '" + Shown(r.town) + "' (CARLA's: " + list +
                     "; the network's: " + imp.town + ", --town names it)");
      }
      imp.skipped_routes.push_back({what, "on " + r.town + ", not on the network's town " + imp.town});
      continue;
    }
    std::string id = BaseTown(r.town) + "_" + r.id;
    for (char& c : id) {
      const bool ok =
          (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '.';
      if (!ok) c = '_';
    }
    id = id.substr(0, 90);
    for (int k = 2; !ids.insert(id).second; ++k) id = id.substr(0, 90) + "_" + std::to_string(k);
    try {
      imp.routes.push_back(ImportRoute(job, r, id));
    } catch (const Skip& skip) {
      imp.skipped_routes.push_back({what, skip.why});
    }
  }
  if (imp.routes.empty()) {
    std::string list;
    for (const std::string& t : towns) list += (list.empty() ? "" : ", ") + Shown(t);
    std::string why = imp.skipped_routes.empty()
                          ? ""
                          : imp.skipped_routes.front().what + ": " + imp.skipped_routes.front().why;
    throw InputError(o.routes_file + ": no route could be imported onto " + file + " (town " + imp.town +
                     "; the file's towns: " + list + "); first: " + why);
  }
  std::string name = o.suite_name;
  if (name.empty()) name = fs::path(o.out).stem().string();
  WriteSuite(imp, o.out, name);
  return imp;
}

std::vector<std::string> CarlaImportReport(const CarlaImport& imp) {
  std::vector<std::string> lines;
  lines.push_back(std::to_string(imp.routes.size()) + " of " +
                  std::to_string(imp.routes.size() + imp.skipped_routes.size()) + " routes of " +
                  fs::path(imp.routes_file).filename().string() + " imported onto " +
                  fs::path(imp.net_file).filename().string() + " (town " + imp.town +
                  Fmt("); CARLA to network: x + %.2f, %.2f - y (", imp.offset.x, imp.offset.y) +
                  imp.offset_source + ")");
  std::map<std::string, int> skipped_types;
  for (const CarlaImportedRoute& r : imp.routes) {
    std::string waypoints;
    for (const sim::Place& w : r.spec.waypoints) waypoints += (waypoints.empty() ? "" : " ") + w.edge;
    lines.push_back(
        "route " + Shown(r.carla_id) + " (line " + std::to_string(r.line) + ") -> " + r.spec.id + ": " +
        std::to_string(r.positions) + " positions -> start " + r.spec.start.edge + ", waypoints " +
        (waypoints.empty() ? std::string("none") : waypoints) + ", end " + r.spec.end.edge +
        Fmt("; %.0f m; every position within %.1f m of the route", r.length_m, r.farthest_m) +
        Fmt(" (at most %.0f m)", kCarlaFollow_m) +
        (r.leaderboard1 ? "; Leaderboard 1.0 form: its scenarios are in a separate JSON file, not read"
                        : ""));
    for (const std::string& e : r.events) lines.push_back("  event " + e);
    for (const CarlaSkip& s : r.skipped) {
      lines.push_back("  skipped " + s.what + ": " + s.why);
      const size_t open = s.what.find(" (");
      if (s.why == "no roadschool event of this type" && open != std::string::npos) {
        ++skipped_types[s.what.substr(open + 2, s.what.find(',', open) - open - 2)];
      }
    }
  }
  for (const CarlaSkip& s : imp.skipped_routes) lines.push_back("skipped " + s.what + ": " + s.why);
  if (!skipped_types.empty()) {
    std::string list;
    for (const auto& [type, n] : skipped_types)
      list += (list.empty() ? "" : ", ") + type + " (" + std::to_string(n) + ")";
    lines.push_back("scenario types skipped (no roadschool event): " + list);
  }
  return lines;
}

}  // namespace roadschool::io
