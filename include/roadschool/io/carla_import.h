#pragma once
// CARLA Leaderboard routes as a suite (docs/carla.md): the route file's positions, moved into the
// SUMO network's coordinates and snapped to its lanes, become a route (start, the waypoints that
// the fastest route needs to follow them, end); its scenarios of the types roadschool plays become
// events, the rest are listed as skipped. The suite written loads with LoadSuite.

#include <string>
#include <vector>

#include "roadschool/core/types.h"
#include "roadschool/sim/scenario.h"

namespace roadschool::io {

/// The tolerances of the import, in one place (docs/carla.md states them).
inline constexpr double kCarlaOffNetwork_m = 10.0;   // a position farther from every car lane is an error
inline constexpr double kCarlaOnLane_m = 3.0;        // a position this near a road's car lane is on it
inline constexpr double kCarlaFollow_m = 10.0;       // the route must pass every position this near
inline constexpr double kCarlaTriggerNear_m = 10.0;  // a trigger point farther from the route: skipped

struct CarlaImportOptions {
  std::string routes_file;  // the CARLA route XML
  std::string net;          // the SUMO network: a .net.xml path, a built map name or sumo:RELATIVE
  bool has_offset = false;  // false: the network's own netOffset
  Vec2 offset;              // [m] SUMO x = CARLA x + offset.x, SUMO y = offset.y - CARLA y
  std::string town;         // the network's CARLA town; "" = the network file's name (Town01.net.xml)
  std::string out;          // the suite file to write
  std::string suite_name;   // "" = the out file's name without .yaml
};

/// What became of a route or a scenario that was not imported, and why.
struct CarlaSkip {
  std::string what;  // "route 3 (town Town02, line 80)", "scenario ControlLoss_1 (ControlLoss, line 40)"
  std::string why;
};

struct CarlaImportedRoute {
  std::string carla_id;
  int line = 0;
  sim::RouteSpec spec;              // as written (events included)
  size_t positions = 0;             // CARLA positions read
  double farthest_m = 0.0;          // [m] the farthest a position lies from the route
  int farthest_line = 0;            // ... that position's line
  double length_m = 0.0;            // [m] the route's length
  std::vector<std::string> events;  // one line per imported scenario: what it became
  std::vector<CarlaSkip> skipped;   // its scenarios not imported
  bool leaderboard1 = false;        // from the 1.0 form (no scenarios in the file)
};

struct CarlaImport {
  std::string routes_file, net_file, map;  // map: the suite's `map` value
  std::string town;
  Vec2 offset;
  std::string offset_source;  // "--offset" or "the network's netOffset"
  std::vector<CarlaImportedRoute> routes;
  std::vector<CarlaSkip> skipped_routes;
};

/// Imports the routes and writes the suite to options.out (to a temporary file, checked with
/// LoadSuite, then renamed). Throws InputError (naming the file, line and element) when the route
/// file is malformed, a route's town is unknown, no route is on the network's town, a position
/// lies off the network (kCarlaOffNetwork_m: the offset is wrong?) or no route could be imported.
CarlaImport ImportCarlaRoutes(const CarlaImportOptions& options);

/// The import's report, one line each: the routes, their events and everything skipped.
std::vector<std::string> CarlaImportReport(const CarlaImport& import);

}  // namespace roadschool::io
