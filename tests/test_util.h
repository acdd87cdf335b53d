#pragma once
// Scenario builders shared by the tests (and mirrored by benchmark/).

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "roadschool/io/suite.h"
#include "roadschool/map/network.h"
#include "roadschool/sim/scenario.h"
#include "roadschool/sim/world.h"

namespace roadschool::testing {

/// A shipped map, loaded once per test program.
inline std::shared_ptr<const map::RoadNetwork> Net(const std::string& map_name) {
  static std::map<std::string, std::shared_ptr<const map::RoadNetwork>> cache;
  auto& net = cache[map_name];
  if (!net) {
    const std::string file = io::ResolveMap(map_name, ".");
    if (file.empty()) throw std::runtime_error("map " + map_name + " is not built");
    net = std::make_shared<const map::RoadNetwork>(map::RoadNetwork::Load(file));
  }
  return net;
}

/// A route between two edges with no background traffic (tests add what they need).
inline sim::RouteSpec Route(const std::string& map_name, const std::string& from, const std::string& to,
                            uint64_t seed = 1) {
  sim::RouteSpec r;
  r.id = "test";
  r.map = map_name;
  r.net_file = io::ResolveMap(map_name, ".");
  r.start.edge = from;
  r.end.edge = to;
  r.traffic = "empty";
  r.pedestrians = "none";
  r.seed = seed;
  r.source = "test";
  return r;
}

/// A path from the shipped source tree.
inline std::string Source(const std::string& relative) {
  return std::string(ROADSCHOOL_SOURCE_DIR) + "/" + relative;
}

}  // namespace roadschool::testing
