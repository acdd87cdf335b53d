#include "roadschool/map/carla_routes.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <pugixml.hpp>
#include <set>
#include <sstream>

#include "roadschool/core/types.h"

namespace roadschool::map {
namespace {

constexpr double kMaxCoordinate_m = 1e7;  // CARLA's largest towns span a few km

// text from the file as a message shows it: printable, one line, not too long
std::string Shown(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 40)) {
    const unsigned char u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7f) ? c : '?';
  }
  return s.size() > 40 ? out + "..." : out;
}

// the file's text and where its lines start, so that elements can be named by line
struct Source {
  std::string path;
  std::string text;
  std::vector<size_t> line_starts;  // where each line but the first starts

  int LineAt(ptrdiff_t offset) const {
    if (offset < 0) return 0;
    // line 1, plus one for each line break before the offset
    return 1 + static_cast<int>(
                   std::upper_bound(line_starts.begin(), line_starts.end(), static_cast<size_t>(offset)) -
                   line_starts.begin());
  }
  int Line(const pugi::xml_node& n) const { return LineAt(n.offset_debug()); }
  [[noreturn]] void Fail(const pugi::xml_node& n, const std::string& what) const {
    throw InputError(path + ":" + std::to_string(Line(n)) + ": <" + n.name() + ">: " + what);
  }
};

// a number attribute: present, all of it a number, finite and within `limit`
double Number(const Source& src, const pugi::xml_node& n, const char* name, bool required, double fallback,
              double limit = kMaxCoordinate_m) {
  const pugi::xml_attribute a = n.attribute(name);
  if (!a) {
    if (required) src.Fail(n, std::string("missing attribute '") + name + "' (a number)");
    return fallback;
  }
  std::string_view text = a.value();
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    src.Fail(n, std::string(name) + "=\"" + Shown(a.value()) + "\" is not a number");
  }
  if (!std::isfinite(v) || std::abs(v) > limit) {
    src.Fail(
        n, std::string(name) + "=\"" + Shown(a.value()) + "\" is out of range (finite, |" + name + "| <= " +
               (limit == kMaxCoordinate_m ? std::string("1e7 m") : std::to_string(static_cast<int>(limit))) +
               ")");
  }
  return v;
}

CarlaPoint ReadPoint(const Source& src, const pugi::xml_node& n, bool yaw_required) {
  CarlaPoint p;
  p.line = src.Line(n);
  p.x = Number(src, n, "x", true, 0.0);
  p.y = Number(src, n, "y", true, 0.0);
  p.z = Number(src, n, "z", false, 0.0);
  p.has_yaw = static_cast<bool>(n.attribute("yaw"));
  if (yaw_required && !p.has_yaw) src.Fail(n, "missing attribute 'yaw' (degrees)");
  p.yaw_deg = Number(src, n, "yaw", false, 0.0, 1e5);
  return p;
}

CarlaScenario ReadScenario(const Source& src, const pugi::xml_node& s) {
  CarlaScenario sc;
  sc.line = src.Line(s);
  sc.type = s.attribute("type").value();
  if (sc.type.empty()) src.Fail(s, "missing attribute 'type' (a CARLA scenario type, e.g. Accident)");
  sc.name = s.attribute("name") ? s.attribute("name").value() : sc.type;
  bool has_trigger = false;
  for (pugi::xml_node c : s.children()) {
    if (c.type() != pugi::node_element) continue;
    if (std::string_view(c.name()) == "trigger_point") {
      if (has_trigger) src.Fail(c, "scenario '" + Shown(sc.name) + "' has a second trigger point (give one)");
      sc.trigger = ReadPoint(src, c, false);
      has_trigger = true;
      continue;
    }
    CarlaParam param{c.name(), {}, src.Line(c)};
    for (pugi::xml_attribute a : c.attributes()) param.attrs.emplace_back(a.name(), a.value());
    sc.params.push_back(std::move(param));
  }
  if (!has_trigger) src.Fail(s, "scenario '" + Shown(sc.name) + "' has no <trigger_point x y z yaw/>");
  return sc;
}

CarlaRoute ReadRoute(const Source& src, const pugi::xml_node& r) {
  CarlaRoute route;
  route.line = src.Line(r);
  if (!r.attribute("id") || std::string_view(r.attribute("id").value()).empty()) {
    src.Fail(r, "missing attribute 'id'");
  }
  route.id = r.attribute("id").value();
  if (!r.attribute("town") || std::string_view(r.attribute("town").value()).empty()) {
    src.Fail(r, "route '" + Shown(route.id) + "': missing attribute 'town' (e.g. Town01)");
  }
  route.town = r.attribute("town").value();
  bool has_waypoints = false;
  for (pugi::xml_node c : r.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string_view name = c.name();
    if (name == "waypoints") {
      // the 2.0 form: <position x y z/> in order
      if (has_waypoints) src.Fail(c, "route '" + Shown(route.id) + "' has a second <waypoints>");
      has_waypoints = true;
      for (pugi::xml_node p : c.children()) {
        if (p.type() != pugi::node_element) continue;
        if (std::string_view(p.name()) != "position")
          src.Fail(p, "unexpected element in <waypoints> (it holds <position x y z/>)");
        route.positions.push_back(ReadPoint(src, p, false));
      }
    } else if (name == "waypoint") {
      // the 1.0 form: <waypoint x y z pitch roll yaw/> directly under <route>
      route.leaderboard1 = true;
      route.positions.push_back(ReadPoint(src, c, false));
    } else if (name == "scenarios") {
      for (pugi::xml_node s : c.children()) {
        if (s.type() != pugi::node_element) continue;
        if (std::string_view(s.name()) != "scenario")
          src.Fail(s, "unexpected element in <scenarios> (it holds <scenario>)");
        route.scenarios.push_back(ReadScenario(src, s));
      }
    }
    // <weathers>, <weather> and anything else CARLA adds are not read
  }
  if (has_waypoints && route.leaderboard1) {
    src.Fail(r, "route '" + Shown(route.id) +
                    "' mixes <waypoints> (Leaderboard 2.0) with <waypoint> (1.0); use one form");
  }
  if (route.positions.size() < 2) {
    src.Fail(r, "route '" + Shown(route.id) + "' has " + std::to_string(route.positions.size()) +
                    " positions (needs <waypoints> with at least 2 <position x y z/>)");
  }
  return route;
}

}  // namespace

const CarlaParam* CarlaScenario::Param(const std::string& name) const {
  for (const CarlaParam& p : params) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

std::vector<CarlaRoute> ReadCarlaRoutes(const std::string& path) {
  Source src;
  src.path = path;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the route file");
  std::ostringstream buf;
  buf << in.rdbuf();
  src.text = buf.str();
  for (size_t i = 0; i < src.text.size(); ++i) {
    if (src.text[i] == '\n') src.line_starts.push_back(i + 1);
  }

  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_buffer(src.text.data(), src.text.size());
  if (!parsed) {
    throw InputError(path + ":" + std::to_string(src.LineAt(parsed.offset)) + ": not valid XML (" +
                     parsed.description() + ")");
  }
  const pugi::xml_node root = doc.child("routes");
  if (!root) {
    throw InputError(
        path +
        ":1: not a CARLA route file (no <routes> element; the Leaderboard's data/routes_*.xml have one)");
  }
  std::vector<CarlaRoute> routes;
  std::set<std::string> ids;
  for (pugi::xml_node r : root.children("route")) {
    CarlaRoute route = ReadRoute(src, r);
    if (!ids.insert(route.id).second) {
      src.Fail(r, "route id '" + Shown(route.id) + "' is given twice (each route needs its own id)");
    }
    routes.push_back(std::move(route));
  }
  if (routes.empty())
    throw InputError(path + ":" + std::to_string(src.Line(root)) + ": <routes>: no <route> in it");
  return routes;
}

}  // namespace roadschool::map
