#pragma once
// The CARLA Leaderboard's route files, read as they are written (carla-simulator/leaderboard,
// leaderboard/utils/route_parser.py): CARLA coordinates, no network involved. io/ turns them into
// suite routes on a SUMO network (io/carla_import.h, docs/carla.md).
//
// Leaderboard 2.0 form:
//   <routes><route id="0" town="Town12">
//     <weathers>...</weathers>                               (not read)
//     <waypoints><position x="983.5" y="5382.2" z="371"/>...</waypoints>
//     <scenarios><scenario name="Accident_1" type="Accident">
//       <trigger_point x="427.2" y="6086.8" z="359" yaw="144"/>
//       <distance value="80"/> <direction value="left"/> <frequency from="35" to="110"/> ...
//     </scenario></scenarios>
//   </route></routes>
// Leaderboard 1.0 form: <waypoint x y z pitch roll yaw/> directly under <route>; its scenarios live
// in a separate JSON file, which is not read.

#include <string>
#include <utility>
#include <vector>

namespace roadschool::map {

/// A point in CARLA's coordinates (left-handed: x forward, y to the right, z up; yaw in degrees,
/// clockwise seen from above).
struct CarlaPoint {
  double x = 0.0, y = 0.0, z = 0.0;  // [m]
  double yaw_deg = 0.0;              // [deg]
  bool has_yaw = false;
  int line = 0;  // the line of its element in the file
};

/// A scenario's parameter: `<distance value="80"/>`, `<frequency from="35" to="110"/>`, ...
struct CarlaParam {
  std::string name;                                        // the element's name
  std::vector<std::pair<std::string, std::string>> attrs;  // its attributes, as written
  int line = 0;
};

/// One <scenario> of a route.
struct CarlaScenario {
  std::string name, type;
  CarlaPoint trigger;
  std::vector<CarlaParam> params;  // in file order
  int line = 0;

  /// The parameter `name`, or nullptr when it is not given.
  const CarlaParam* Param(const std::string& name) const;
};

struct CarlaRoute {
  std::string id, town;
  std::vector<CarlaPoint> positions;     // <waypoints><position/> (2.0) or <waypoint/> (1.0), in order
  std::vector<CarlaScenario> scenarios;  // <scenarios> (2.0 only)
  bool leaderboard1 = false;             // written in the 1.0 form
  int line = 0;
};

/// Reads a route file. Throws InputError "FILE:LINE: <element>: what is wrong" on anything that
/// does not follow either form: not XML, no <routes>, a route without id, town or positions, a
/// position or trigger point whose x or y is missing, not a number or not finite, a scenario
/// without type or trigger point, a route id given twice.
std::vector<CarlaRoute> ReadCarlaRoutes(const std::string& path);

}  // namespace roadschool::map
