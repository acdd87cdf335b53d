#include "roadschool/io/suite.h"

#include "roadschool/map/signals.h"
#include "roadschool/planner/style.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>

#ifndef ROADSCHOOL_DEFAULT_MAPS_DIR
#define ROADSCHOOL_DEFAULT_MAPS_DIR "maps"
#endif
#ifndef ROADSCHOOL_SUMO_HOME
#define ROADSCHOOL_SUMO_HOME "/usr/share/sumo"
#endif

namespace roadschool::io {
namespace fs = std::filesystem;
namespace {

constexpr double kMaxCoordinate_m = 1e7;  // bounds map points and positions before the map checks them
constexpr size_t kMaxIdLength = 100;

// text from the file as a message shows it: printable, one line, not too long
std::string Shown(const std::string& s) {
  std::string out;
  for (char c : s.substr(0, 60)) {
    const unsigned char u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7f) ? c : '?';
  }
  return s.size() > 60 ? out + "..." : out;
}

bool HasControl(const std::string& s) {
  return std::any_of(s.begin(), s.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; });
}

// parsing context: the file, for messages that name file and line
struct Ctx {
  std::string file;

  std::string At(const YAML::Node& node) const {
    const YAML::Mark mark = node.Mark();
    return file + ":" + (mark.line >= 0 ? std::to_string(mark.line + 1) : std::string("?"));
  }
  [[noreturn]] void Fail(const YAML::Node& node, const std::string& what) const {
    throw InputError(At(node) + ": " + what);
  }

  void RequireMap(const YAML::Node& node, const std::string& key) const {
    if (!node.IsMap()) Fail(node, key + ": expected a mapping of keys to values");
  }

  // every key of `node` must be in `allowed`, and given once (yaml-cpp would keep one silently)
  void CheckKeys(const YAML::Node& node, const std::string& where,
                 std::initializer_list<const char*> allowed) const {
    RequireMap(node, where);
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) Fail(kv.first, "a key in " + where + " must be a plain word");
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) {
        Fail(kv.first, "key '" + Shown(key) + "' is given twice in " + where + " (give each key once)");
      }
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        Fail(kv.first, "unknown key '" + Shown(key) + "' in " + where + " (allowed: " + list + ")");
      }
    }
  }

  template <typename T>
  T As(const YAML::Node& node, const std::string& key, const char* type) const {
    if (!node.IsScalar()) Fail(node, key + ": expected " + std::string(type));
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      Fail(node, key + ": expected " + std::string(type) + ", got '" + Shown(node.Scalar()) + "'");
    }
  }
  // a one-line string (every string but the description names something)
  std::string Str(const YAML::Node& n, const std::string& key) const {
    std::string v = As<std::string>(n, key, "a string");
    if (HasControl(v)) Fail(n, key + ": '" + Shown(v) + "' has a control character (a tab, a line break?)");
    return v;
  }
  // a finite number in [lo, hi]; `what` says the range and unit for the message
  double Num(const YAML::Node& n, const std::string& key, double lo, double hi, const char* what) const {
    const double v = As<double>(n, key, "a number");
    if (!std::isfinite(v) || v < lo || v > hi) {
      Fail(n, key + ": " + Shown(n.Scalar()) + " is out of range (must be " + what + ")");
    }
    return v;
  }
  int64_t Int(const YAML::Node& n, const std::string& key) const {
    return As<int64_t>(n, key, "a whole number");
  }
  std::string OneOf(const YAML::Node& n, const std::string& key,
                    std::initializer_list<const char*> values) const {
    const std::string v = Str(n, key);
    std::string list;
    for (const char* a : values) {
      if (v == a) return v;
      list += (list.empty() ? "" : ", ") + std::string(a);
    }
    Fail(n, key + ": unknown value '" + Shown(v) + "' (one of: " + list + ")");
  }
};

sim::Place ParsePlace(const Ctx& ctx, const YAML::Node& n, const std::string& key) {
  if (key == "start") {
    ctx.CheckKeys(n, key, {"edge", "pos", "x", "y", "lane"});
  } else {
    ctx.CheckKeys(n, key, {"edge", "pos", "x", "y"});
  }
  sim::Place p;
  p.source = ctx.At(n) + ": " + key;
  if (n["edge"]) {
    p.edge = ctx.Str(n["edge"], key + ".edge");
    if (n["x"] || n["y"]) ctx.Fail(n, key + ": give either edge (and pos) or x and y, not both");
    if (n["pos"]) {
      // the edge's own length bounds it when the route is built (sim::BuildWorldModel)
      p.pos_m = ctx.Num(n["pos"], key + ".pos", 0.0, kMaxCoordinate_m, "metres along the edge, >= 0");
    }
  } else if (n["x"] && n["y"]) {
    p.has_xy = true;
    p.xy = {ctx.Num(n["x"], key + ".x", -kMaxCoordinate_m, kMaxCoordinate_m, "map metres, |x| <= 1e7"),
            ctx.Num(n["y"], key + ".y", -kMaxCoordinate_m, kMaxCoordinate_m, "map metres, |y| <= 1e7")};
    if (n["pos"]) ctx.Fail(n["pos"], key + ".pos: pos goes with edge, not with x and y");
    if (n["lane"]) ctx.Fail(n["lane"], key + ".lane: lane goes with edge, not with x and y");
  } else {
    ctx.Fail(n, key + ": needs edge (and optional pos) or both x and y");
  }
  if (n["lane"]) {
    const int64_t lane = ctx.Int(n["lane"], key + ".lane");
    if (lane < 0 || lane > 16) ctx.Fail(n["lane"], key + ".lane: a lane index of the edge, 0 (rightmost) to 16");
    p.lane = static_cast<int>(lane);
  }
  return p;
}

void ParseTraffic(const Ctx& ctx, const YAML::Node& n, sim::RouteSpec* r) {
  if (n.IsScalar()) {
    r->traffic = ctx.OneOf(n, "traffic", {"empty", "regular", "dense"});
    r->vehicles = -1;
    r->flows.clear();
    return;
  }
  ctx.CheckKeys(n, "traffic", {"vehicles", "flows"});
  r->traffic = "custom";
  r->vehicles = 0;
  r->flows.clear();
  if (n["vehicles"]) {
    const int64_t v = ctx.Int(n["vehicles"], "traffic.vehicles");
    if (v < 0 || v > 100000) ctx.Fail(n["vehicles"], "traffic.vehicles: must be in [0, 100000]");
    r->vehicles = static_cast<int>(v);
  }
  if (n["flows"]) {
    if (!n["flows"].IsSequence()) ctx.Fail(n["flows"], "traffic.flows: expected a list");
    for (const auto& f : n["flows"]) {
      ctx.CheckKeys(f, "traffic.flows[]", {"from", "to", "per_hour"});
      if (!f["from"] || !f["to"] || !f["per_hour"]) {
        ctx.Fail(f, "traffic.flows[]: needs from, to and per_hour");
      }
      traffic::Flow flow{ctx.Str(f["from"], "from"), ctx.Str(f["to"], "to"),
                         ctx.Num(f["per_hour"], "per_hour", 0.0, 7200.0, "in (0, 7200] vehicles per hour")};
      if (flow.vehicles_per_hour <= 0 || flow.vehicles_per_hour > 7200) {
        ctx.Fail(f["per_hour"], "per_hour: must be in (0, 7200] vehicles per hour");
      }
      r->flows.push_back(flow);
    }
  }
}

void ParsePedestrians(const Ctx& ctx, const YAML::Node& n, sim::RouteSpec* r) {
  if (n.IsScalar() && !n.Scalar().empty() && std::isdigit(static_cast<unsigned char>(n.Scalar()[0]))) {
    const int64_t v = ctx.Int(n, "pedestrians");
    if (v < 0 || v > 100000) ctx.Fail(n, "pedestrians: must be in [0, 100000]");
    r->pedestrians = "custom";
    r->pedestrian_count = static_cast<int>(v);
    return;
  }
  r->pedestrians = ctx.OneOf(n, "pedestrians", {"none", "low", "regular", "high"});
  r->pedestrian_count = -1;
}

void ParseTimeLimit(const Ctx& ctx, const YAML::Node& n, sim::TimeLimit* t) {
  ctx.CheckKeys(n, "time_limit", {"policy", "seconds_per_m", "initial_s", "seconds"});
  if (n["policy"]) t->policy = ctx.OneOf(n["policy"], "time_limit.policy", {"leaderboard", "fixed"});
  const double max_s = sim::kMaxTimeLimit_s;
  if (n["seconds_per_m"]) {
    t->seconds_per_m = ctx.Num(n["seconds_per_m"], "time_limit.seconds_per_m", 0.0, 100.0, "in (0, 100] s/m");
  }
  if (n["initial_s"]) t->initial_s = ctx.Num(n["initial_s"], "time_limit.initial_s", 0.0, max_s, "in [0, 86400] s");
  if (n["seconds"]) t->fixed_s = ctx.Num(n["seconds"], "time_limit.seconds", 0.0, max_s, "in (0, 86400] s");
  if (t->policy == "fixed" && t->fixed_s <= 0) {
    ctx.Fail(n, "time_limit: policy fixed needs seconds > 0");
  }
  if (t->seconds_per_m <= 0 || t->initial_s < 0) {
    ctx.Fail(n, "time_limit: seconds_per_m must be > 0 and initial_s >= 0");
  }
}

// the per-route settings that `defaults` may also give
void ParseSetting(const Ctx& ctx, const std::string& key, const YAML::Node& v, sim::RouteSpec* r) {
  if (key == "traffic") {
    ParseTraffic(ctx, v, r);
  } else if (key == "pedestrians") {
    ParsePedestrians(ctx, v, r);
  } else if (key == "seed") {
    const int64_t seed = ctx.Int(v, "seed");
    if (seed < 0) ctx.Fail(v, "seed: must be >= 0");
    r->seed = static_cast<uint64_t>(seed);
  } else if (key == "condition") {
    const std::string c = ctx.Str(v, "condition");
    std::string list;
    for (const char* known : sim::kConditions) {
      if (c == known) {
        r->condition = c;
        return;
      }
      list += (list.empty() ? "" : ", ") + std::string(known);
    }
    ctx.Fail(v, "condition: unknown visual condition '" + c + "' (one of: " + list + ")");
  } else if (key == "time_limit") {
    ParseTimeLimit(ctx, v, &r->time_limit);
  } else if (key == "map") {
    r->map = ctx.Str(v, "map");
  } else if (key == "signals") {
    r->signals = ctx.OneOf(v, "signals", {"as_is", "default_timing"});
  } else if (key == "teacher_style") {
    r->teacher_style = ctx.Str(v, "teacher_style");
    const std::string why = planner::CheckStyleSpec(r->teacher_style);
    if (!why.empty()) {
      ctx.Fail(v, "teacher_style: " + why + " (random, or e.g. side=left,gap=0.8,cruise=0.9)");
    }
  }
}

// one scenario event of a route: its type, where, its trigger, and the keys its type takes
sim::ScenarioEvent ParseEvent(const Ctx& ctx, const YAML::Node& n, const std::string& where) {
  ctx.CheckKeys(n, where, {"type", "at", "trigger", "side", "speed", "decel", "distance", "gap", "duration"});
  sim::ScenarioEvent e;
  e.source = ctx.At(n) + ": " + where;
  if (!n["type"]) ctx.Fail(n, where + ": missing key 'type' (roadschool suites --events lists the types)");
  e.type = ctx.Str(n["type"], where + ".type");
  const sim::ScenarioType* type = sim::FindScenarioType(e.type);
  if (!type) {
    std::string list;
    for (const auto& t : sim::ScenarioTypes()) list += (list.empty() ? "" : ", ") + std::string(t.name);
    ctx.Fail(n["type"], where + ".type: unknown event type '" + Shown(e.type) + "' (one of: " + list + ")");
  }
  if (!n["at"]) ctx.Fail(n, where + ": missing key 'at' (metres along the route where it happens)");
  e.at_m = ctx.Num(n["at"], where + ".at", 0.0, kMaxCoordinate_m, "metres along the route, >= 0");
  // the keys beyond type, at and trigger that this type takes
  const std::string takes = std::string(" ") + type->keys + " ";
  for (const char* key : {"side", "speed", "decel", "distance", "gap", "duration"}) {
    if (n[key] && takes.find(std::string(" ") + key + " ") == std::string::npos) {
      ctx.Fail(n[key], where + "." + key + ": " + e.type + " takes no '" + key + "' (it takes: " +
                           (std::string(type->keys).empty() ? std::string("type, at, trigger") : "type, at, trigger, " + std::string(type->keys)) + ")");
    }
  }
  if (n["side"]) e.side = ctx.OneOf(n["side"], where + ".side", {"left", "right", "either"});
  if (e.side == "either" && e.type.rfind("Parked", 0) != 0 && e.type.rfind("Accident", 0) != 0 &&
      e.type.rfind("Construction", 0) != 0) {
    ctx.Fail(n["side"], where + ".side: either is for obstacles (a choice point); give left or right");
  }
  if (n["speed"]) e.speed_mps = ctx.Num(n["speed"], where + ".speed", 0.1, 70.0, "in [0.1, 70] m/s");
  if (n["decel"]) e.decel_mps2 = ctx.Num(n["decel"], where + ".decel", 0.5, 12.0, "in [0.5, 12] m/s^2");
  if (n["distance"]) e.distance_m = ctx.Num(n["distance"], where + ".distance", 1.0, 500.0, "in [1, 500] m");
  if (n["gap"]) e.gap_m = ctx.Num(n["gap"], where + ".gap", 0.5, 100.0, "in [0.5, 100] m");
  if (n["duration"]) e.duration_s = ctx.Num(n["duration"], where + ".duration", 0.0, 3600.0, "in [0, 3600] s");
  if (n["trigger"]) {
    const YAML::Node t = n["trigger"];
    ctx.CheckKeys(t, where + ".trigger", {"route_m", "time_s"});
    if (t["route_m"] && t["time_s"]) ctx.Fail(t, where + ".trigger: give route_m or time_s, not both");
    if (t["route_m"]) {
      e.trigger_route_m = ctx.Num(t["route_m"], where + ".trigger.route_m", 0.0, kMaxCoordinate_m, "metres along the route, >= 0");
    } else if (t["time_s"]) {
      e.trigger_time_s = ctx.Num(t["time_s"], where + ".trigger.time_s", 0.0, sim::kMaxTimeLimit_s, "simulated seconds in [0, 86400]");
    } else {
      ctx.Fail(t, where + ".trigger: needs route_m (metres along the route) or time_s (simulated seconds)");
    }
  }
  return e;
}

// a route id names files (run logs, records, episodes): a plain file name, never a path
void CheckRouteId(const Ctx& ctx, const YAML::Node& n, const std::string& id) {
  const char* rule = "letters, digits, '_', '-' and '.', not starting with '.', at most 100 characters";
  if (id.empty()) ctx.Fail(n, "id: the route id is empty (use " + std::string(rule) + ")");
  if (id.size() > kMaxIdLength) ctx.Fail(n, "id: route id is too long (use " + std::string(rule) + ")");
  bool ok = id[0] != '.';
  for (char c : id) {
    const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    ok &= alnum || c == '_' || c == '-' || c == '.';
  }
  if (!ok) ctx.Fail(n, "id: route id '" + Shown(id) + "' is not a plain file name (use " + std::string(rule) + ")");
}

// what only the built route knows: its length and its time limit
void CheckBuiltRoute(const Ctx& ctx, const YAML::Node& rn, const sim::RouteSpec& r, const sim::WorldModel& m) {
  if (!(m.path.length_m() >= kMinRouteLength_m)) {
    char len[32];
    std::snprintf(len, sizeof len, "%.1f", m.path.length_m());
    ctx.Fail(rn, "route " + r.id + ": start and end are " + len + " m apart along the route (at least " +
                     std::to_string(static_cast<int>(kMinRouteLength_m)) + " m; move the end further on)");
  }
  if (!(m.time_limit_s > 0.0 && m.time_limit_s <= sim::kMaxTimeLimit_s)) {
    ctx.Fail(rn, "route " + r.id + ": time limit of " + std::to_string(m.time_limit_s) +
                     " s is out of range (must be in (0, 86400] s; lower time_limit.seconds_per_m)");
  }
}

// a route through a junction's turnaround (SUMO's router takes one where it is fastest): a car
// cannot turn on the spot within its lanes, so every driver is scored for leaving them there
void WarnTurnaround(const Ctx& ctx, const YAML::Node& rn, const sim::RouteSpec& r, const sim::WorldModel& m,
                    Suite* suite) {
  const auto& edges = m.net->edges();
  const std::vector<int>& path = m.path.edges();
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const map::Edge& a = edges[path[i]];
    const map::Edge& b = edges[path[i + 1]];
    if (a.to_junction == b.from_junction && a.from_junction == b.to_junction) {
      suite->warnings.push_back(ctx.At(rn) + ": route " + r.id + " turns around at junction '" + a.to_junction +
                                "' (edge '" + a.id + "' to '" + b.id + "'); a car leaves its lanes there and is "
                                "scored outside_route_lanes; give the route a waypoint or another end");
      return;
    }
  }
}

// a route over an edge shorter than the ego moves in a step: SUMO 1.15's moveToXY then puts the
// ego from one junction's lane straight onto the next one's, and SUMO aborts on an assertion
// (MSVehicle::getBackPositionOnLane) when it next asks where the ego's back is (docs/sumo.md)
void WarnTinyEdge(const Ctx& ctx, const YAML::Node& rn, const sim::RouteSpec& r, const sim::WorldModel& m,
                  Suite* suite) {
  constexpr double kTiny_m = 1.0;
  for (int e : m.path.edges()) {
    const map::Edge& edge = m.net->edges()[e];
    if (edge.length_m < kTiny_m) {
      char len[32];
      std::snprintf(len, sizeof len, "%.2f", edge.length_m);
      suite->warnings.push_back(ctx.At(rn) + ": route " + r.id + " crosses edge '" + edge.id + "' of " + len +
                                " m, shorter than the ego moves in a step; SUMO may abort there "
                                "(MSVehicle::getBackPositionOnLane); give the route a waypoint or another end");
      return;
    }
  }
}

// signals whose programs never switch, named with their phase (the fix: signals: default_timing)
void WarnFrozen(const Ctx& ctx, const YAML::Node& map_node, const std::string& map_name, const map::RoadNetwork& net,
                Suite* suite) {
  for (const map::FrozenPhase& f : map::FrozenSignals(net)) {
    char dur[32];
    std::snprintf(dur, sizeof dur, "%.0f", f.duration_s);
    suite->warnings.push_back(ctx.At(map_node) + ": map '" + map_name + "': signal '" + f.signal + "' (program '" +
                              f.program + "') stays in phase " + std::to_string(f.phase) + " (" + f.state +
                              ") for " + dur + " s, so it never switches in a run; `signals: default_timing` "
                              "gives it SUMO's default timing");
  }
}

}  // namespace

std::string DataFile(const std::string& path) {
  std::error_code ec;
  if (fs::exists(path, ec) || fs::path(path).is_absolute()) return path;
  const fs::path shipped = fs::path(ROADSCHOOL_SOURCE_DIR) / path;
  return fs::exists(shipped, ec) ? shipped.string() : path;
}

std::string MapsDir() {
  if (const char* env = std::getenv("ROADSCHOOL_MAPS_DIR"); env && *env) return env;
  return ROADSCHOOL_DEFAULT_MAPS_DIR;
}

std::string ResolveMap(const std::string& map, const std::string& suite_dir) {
  fs::path p;
  if (map.rfind("sumo:", 0) == 0) {
    const char* home = std::getenv("SUMO_HOME");
    p = fs::path(home && *home ? home : ROADSCHOOL_SUMO_HOME) / map.substr(5);
  } else if (map.size() > 8 && map.find(".net.xml") != std::string::npos) {
    p = fs::path(map);
    if (p.is_relative()) p = fs::path(suite_dir) / p;
  } else {
    p = fs::path(MapsDir()) / (map + ".net.xml");
  }
  std::error_code ec;
  return fs::is_regular_file(p, ec) ? p.lexically_normal().string() : std::string();
}

std::vector<std::string> ListMaps() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(MapsDir(), ec)) {
    const std::string name = entry.path().filename().string();
    const std::string suffix = ".net.xml";
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      names.push_back(name.substr(0, name.size() - suffix.size()));
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

const sim::RouteSpec* Suite::FindRoute(const std::string& id) const {
  for (const auto& r : routes) {
    if (r.id == id) return &r;
  }
  return nullptr;
}

const sim::RouteSpec& Suite::Route(const std::string& id) const {
  if (const sim::RouteSpec* r = FindRoute(id)) return *r;
  std::string ids;
  for (const auto& r : routes) ids += (ids.empty() ? "" : ", ") + r.id;
  throw InputError(file + ": no route '" + id + "' (routes: " + ids + ")");
}

namespace {

// one route of the suite, checked and built once; throws InputError naming its file and line
sim::RouteSpec ParseRoute(const Ctx& ctx, const YAML::Node& root, const YAML::Node& rn, const sim::RouteSpec& defaults,
                          const std::string& suite_dir, std::set<std::string>* ids_seen, std::set<std::string>* warned,
                          Suite* out) {
  Suite& suite = *out;
  std::set<std::string>& ids = *ids_seen;
  ctx.CheckKeys(rn, "route", {"id", "map", "start", "end", "waypoints", "traffic", "pedestrians",
                              "seed", "condition", "time_limit", "events", "teacher_style", "signals"});
  sim::RouteSpec r = defaults;
  r.source = ctx.At(rn);
  if (!rn["id"]) ctx.Fail(rn, "route: missing key 'id'");
  r.id = ctx.Str(rn["id"], "id");
  CheckRouteId(ctx, rn["id"], r.id);
  if (!ids.insert(r.id).second) ctx.Fail(rn["id"], "id: route id '" + r.id + "' is used twice");
  r.source = ctx.At(rn) + ": route " + r.id;
  for (const auto& kv : rn) ParseSetting(ctx, kv.first.as<std::string>(), kv.second, &r);
  if (!rn["start"] || !rn["end"]) ctx.Fail(rn, "route " + r.id + ": needs start and end");
  r.start = ParsePlace(ctx, rn["start"], "start");
  r.end = ParsePlace(ctx, rn["end"], "end");
  if (rn["waypoints"]) {
    if (!rn["waypoints"].IsSequence()) ctx.Fail(rn["waypoints"], "waypoints: expected a list");
    for (const auto& w : rn["waypoints"]) r.waypoints.push_back(ParsePlace(ctx, w, "waypoints[]"));
  }
  if (rn["events"]) {
    if (!rn["events"].IsSequence()) ctx.Fail(rn["events"], "events: expected a list of events");
    for (size_t k = 0; k < rn["events"].size(); ++k) {
      r.events.push_back(ParseEvent(ctx, rn["events"][k], "events[" + std::to_string(k) + "]"));
    }
  }
  if (r.map.empty()) ctx.Fail(rn, "route " + r.id + ": missing key 'map' (here or in defaults)");
  const YAML::Node map_node = rn["map"] ? rn["map"] : root["defaults"]["map"];
  r.net_file = ResolveMap(r.map, suite_dir);
  if (r.net_file.empty()) {
    std::string known;
    for (const auto& m : ListMaps()) known += (known.empty() ? "" : ", ") + m;
    ctx.Fail(map_node, "map: unknown map '" + r.map + "' (built maps: " +
                           (known.empty() ? "none; run make" : known) + "; or a .net.xml path)");
  }
  auto& net = suite.networks[r.net_file];
  if (!net) net = std::make_shared<const map::RoadNetwork>(map::RoadNetwork::Load(r.net_file));
  if (r.signals == "as_is" && warned->insert(r.net_file).second) WarnFrozen(ctx, map_node, r.map, *net, &suite);
  for (const auto& f : r.flows) {
    if (net->FindEdge(f.from_edge) < 0 || net->FindEdge(f.to_edge) < 0 ||
        net->FastestCarRoute(net->FindEdge(f.from_edge), net->FindEdge(f.to_edge)).empty()) {
      // the flows are the route's own or the defaults'
      ctx.Fail(rn["traffic"] ? rn["traffic"] : root["defaults"]["traffic"], "traffic.flows: no car route from '" + f.from_edge + "' to '" +
                                  f.to_edge + "' in map '" + r.map + "'");
    }
  }
  // validates edges, positions and reachability
  const sim::WorldModel model = sim::BuildWorldModel(r, net);
  CheckBuiltRoute(ctx, rn, r, model);
  WarnTurnaround(ctx, rn, r, model, &suite);
  WarnTinyEdge(ctx, rn, r, model, &suite);
  return r;
}

Suite ParseSuite(const std::string& path, std::vector<std::string>* errors) {
  Ctx ctx{path};
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": cannot open the suite file (roadschool suites lists the shipped ones)");
  } catch (const YAML::ParserException& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML (" + e.msg + ")");
  }
  if (!root.IsMap()) throw InputError(path + ":1: a suite is a mapping with keys suite and routes");
  ctx.CheckKeys(root, "the suite", {"suite", "description", "defaults", "routes"});
  Suite suite;
  suite.file = path;
  if (!root["suite"]) throw InputError(path + ":1: missing key 'suite' (the suite's name)");
  suite.name = ctx.Str(root["suite"], "suite");
  if (root["description"]) suite.description = ctx.As<std::string>(root["description"], "description", "a string");

  sim::RouteSpec defaults;
  if (root["defaults"]) {
    ctx.CheckKeys(root["defaults"], "defaults",
                  {"map", "traffic", "pedestrians", "seed", "condition", "time_limit", "teacher_style", "signals"});
    for (const auto& kv : root["defaults"]) {
      ParseSetting(ctx, kv.first.as<std::string>(), kv.second, &defaults);
    }
  }
  const YAML::Node routes = root["routes"];
  if (!routes || !routes.IsSequence() || routes.size() == 0) {
    throw InputError(path + ":1: key 'routes' must be a non-empty list of routes");
  }
  const std::string suite_dir = fs::path(path).parent_path().string();
  std::set<std::string> ids, warned;
  for (const auto& rn : routes) {
    if (!errors) {
      suite.routes.push_back(ParseRoute(ctx, root, rn, defaults, suite_dir, &ids, &warned, &suite));
      continue;
    }
    try {
      suite.routes.push_back(ParseRoute(ctx, root, rn, defaults, suite_dir, &ids, &warned, &suite));
    } catch (const InputError& e) {
      errors->push_back(e.what());
    } catch (const YAML::Exception& e) {
      errors->push_back(path + ":" + (e.mark.line >= 0 ? std::to_string(e.mark.line + 1) : std::string("?")) +
                        ": not a valid route (" + Shown(e.msg) + ")");
    }
  }
  return suite;
}

}  // namespace

void PrintWarnings(const Suite& suite) {
  for (const std::string& w : suite.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
}

Suite LoadSuite(const std::string& path, std::vector<std::string>* route_errors) {
  try {
    return ParseSuite(path, route_errors);
  } catch (const YAML::Exception& e) {
    // anything else yaml-cpp refuses is the file's fault too (ParseSuite names the common cases)
    throw InputError(path + ":" + (e.mark.line >= 0 ? std::to_string(e.mark.line + 1) : std::string("?")) +
                     ": not a valid suite (" + Shown(e.msg) + ")");
  }
}

}  // namespace roadschool::io
