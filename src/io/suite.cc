#include "roadschool/io/suite.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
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

  // every key of `node` must be in `allowed`
  void CheckKeys(const YAML::Node& node, const std::string& where,
                 std::initializer_list<const char*> allowed) const {
    RequireMap(node, where);
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        Fail(kv.first, "unknown key '" + key + "' in " + where + " (allowed: " + list + ")");
      }
    }
  }

  template <typename T>
  T As(const YAML::Node& node, const std::string& key, const char* type) const {
    if (!node.IsScalar()) Fail(node, key + ": expected " + std::string(type));
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      Fail(node, key + ": expected " + std::string(type) + ", got '" + node.Scalar() + "'");
    }
  }
  std::string Str(const YAML::Node& n, const std::string& key) const {
    return As<std::string>(n, key, "a string");
  }
  double Num(const YAML::Node& n, const std::string& key) const {
    return As<double>(n, key, "a number");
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
    Fail(n, key + ": unknown value '" + v + "' (one of: " + list + ")");
  }
};

sim::Place ParsePlace(const Ctx& ctx, const YAML::Node& n, const std::string& key) {
  ctx.CheckKeys(n, key, {"edge", "pos", "x", "y"});
  sim::Place p;
  p.source = ctx.At(n) + ": " + key;
  if (n["edge"]) {
    p.edge = ctx.Str(n["edge"], key + ".edge");
    if (n["x"] || n["y"]) ctx.Fail(n, key + ": give either edge (and pos) or x and y, not both");
    if (n["pos"]) {
      p.pos_m = ctx.Num(n["pos"], key + ".pos");
      if (p.pos_m < 0) ctx.Fail(n["pos"], key + ".pos: must be >= 0 (metres along the edge)");
    }
  } else if (n["x"] && n["y"]) {
    p.has_xy = true;
    p.xy = {ctx.Num(n["x"], key + ".x"), ctx.Num(n["y"], key + ".y")};
    if (n["pos"]) ctx.Fail(n["pos"], key + ".pos: pos goes with edge, not with x and y");
  } else {
    ctx.Fail(n, key + ": needs edge (and optional pos) or both x and y");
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
                         ctx.Num(f["per_hour"], "per_hour")};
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
  if (n["seconds_per_m"]) t->seconds_per_m = ctx.Num(n["seconds_per_m"], "time_limit.seconds_per_m");
  if (n["initial_s"]) t->initial_s = ctx.Num(n["initial_s"], "time_limit.initial_s");
  if (n["seconds"]) t->fixed_s = ctx.Num(n["seconds"], "time_limit.seconds");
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
  }
}

}  // namespace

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

Suite LoadSuite(const std::string& path) {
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
  if (root["description"]) suite.description = ctx.Str(root["description"], "description");

  sim::RouteSpec defaults;
  if (root["defaults"]) {
    ctx.CheckKeys(root["defaults"], "defaults",
                  {"map", "traffic", "pedestrians", "seed", "condition", "time_limit"});
    for (const auto& kv : root["defaults"]) {
      ParseSetting(ctx, kv.first.as<std::string>(), kv.second, &defaults);
    }
  }
  const YAML::Node routes = root["routes"];
  if (!routes || !routes.IsSequence() || routes.size() == 0) {
    throw InputError(path + ":1: key 'routes' must be a non-empty list of routes");
  }
  const std::string suite_dir = fs::path(path).parent_path().string();
  std::set<std::string> ids;
  for (const auto& rn : routes) {
    ctx.CheckKeys(rn, "route", {"id", "map", "start", "end", "waypoints", "traffic", "pedestrians",
                                "seed", "condition", "time_limit"});
    sim::RouteSpec r = defaults;
    r.source = ctx.At(rn);
    if (!rn["id"]) ctx.Fail(rn, "route: missing key 'id'");
    r.id = ctx.Str(rn["id"], "id");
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
    for (const auto& f : r.flows) {
      if (net->FindEdge(f.from_edge) < 0 || net->FindEdge(f.to_edge) < 0 ||
          net->FastestCarRoute(net->FindEdge(f.from_edge), net->FindEdge(f.to_edge)).empty()) {
        ctx.Fail(rn["traffic"], "traffic.flows: no car route from '" + f.from_edge + "' to '" +
                                    f.to_edge + "' in map '" + r.map + "'");
      }
    }
    sim::BuildWorldModel(r, net);  // validates edges, positions and reachability
    suite.routes.push_back(std::move(r));
  }
  return suite;
}

}  // namespace roadschool::io
