#pragma once
// Suites: YAML files listing routes (schema: docs/suites.md). Loading checks
// everything a run would trip over later: unknown keys, wrong types, unknown
// maps and edges, unreachable routes; each error is an InputError of one line
// naming the file, the line and the key.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "roadschool/map/network.h"
#include "roadschool/sim/scenario.h"
#include "roadschool/sim/world.h"

namespace roadschool::io {

/// [m] the shortest route a suite may give (a shorter one would be scored on next to no driving).
inline constexpr double kMinRouteLength_m = 20.0;

struct Suite {
  std::string name;
  std::string description;
  std::string file;
  std::vector<sim::RouteSpec> routes;
  /// Loaded networks by file, shared by the routes that use them.
  std::map<std::string, std::shared_ptr<const map::RoadNetwork>> networks;
  /// What loading found suspicious but ran anyway (one line each, naming file and line): signals
  /// that never switch. The commands print them on stderr.
  std::vector<std::string> warnings;

  const sim::RouteSpec* FindRoute(const std::string& id) const;
  /// The route of this id; throws InputError "FILE: no route 'ID' (routes: a, b, ...)".
  const sim::RouteSpec& Route(const std::string& id) const;
  std::shared_ptr<const map::RoadNetwork> NetworkOf(const sim::RouteSpec& route) const {
    return networks.at(route.net_file);
  }
};

/// Parses and validates a suite (building every route's model once). With `route_errors`, a route
/// that fails is left out and its error kept there, and the other routes are still checked (the
/// suite's own keys still throw).
Suite LoadSuite(const std::string& path, std::vector<std::string>* route_errors = nullptr);
/// Prints the suite's warnings on stderr, one "warning: ..." line each.
void PrintWarnings(const Suite& suite);

/// Where map names resolve: $ROADSCHOOL_MAPS_DIR, else the build's maps folder.
std::string MapsDir();
/// Shipped data (suites) resolves from the working folder, then from the source tree.
std::string DataFile(const std::string& path);
/// Resolves a suite's `map` value: a name in MapsDir(), "sumo:RELATIVE" (a
/// network shipped with SUMO, under $SUMO_HOME), or a path to a .net.xml
/// (relative to the suite file's folder). Returns "" if no such file exists.
std::string ResolveMap(const std::string& map, const std::string& suite_dir);
/// The map names found in MapsDir(), sorted.
std::vector<std::string> ListMaps();

}  // namespace roadschool::io
