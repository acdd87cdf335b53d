#include "roadschool/map/network.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "test_util.h"

namespace roadschool::map {
namespace {

using roadschool::testing::Net;

TEST(ParseShape, ReadsPointsAndRejectsGarbage) {
  std::vector<Vec2> pts;
  ASSERT_TRUE(ParseShape("0,0 10.5,-2 3,4,1.5", &pts));
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_DOUBLE_EQ(pts[1].x, 10.5);
  EXPECT_DOUBLE_EQ(pts[1].y, -2.0);
  EXPECT_DOUBLE_EQ(pts[2].y, 4.0);  // z is dropped
  std::vector<double> z;
  ASSERT_TRUE(ParseShape("0,0 10.5,-2 3,4,1.5", &pts, &z));
  ASSERT_EQ(z.size(), 3u);  // 0 where a point has none
  EXPECT_DOUBLE_EQ(z[0], 0.0);
  EXPECT_DOUBLE_EQ(z[2], 1.5);
  ASSERT_TRUE(ParseShape("0,0 1,1", &pts, &z));
  EXPECT_TRUE(z.empty());  // flat: no elevations kept
  EXPECT_FALSE(ParseShape("0,0", &pts));  // one point is no line
  EXPECT_FALSE(ParseShape("0,0 a,b", &pts));
}

TEST(RoadNetwork, MissingFileIsAnInputErrorNamingIt) {
  try {
    RoadNetwork::Load("no/such/town.net.xml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/town.net.xml"), std::string::npos);
  }
}

TEST(RoadNetwork, GridHasSidewalksLightsAndCarLanes) {
  const auto net = Net("grid");
  const int e = net->FindEdge("A0B0");
  ASSERT_GE(e, 0);
  int car = 0, walk = 0;
  for (int l : net->edges()[e].lanes) {
    const Lane& lane = net->lanes()[l];
    car += lane.allows_car;
    walk += lane.allows_pedestrian && !lane.allows_car;
    EXPECT_GE(lane.shape.size(), 2u);
    EXPECT_NEAR(lane.shape_s.back(), lane.length_m, 0.05 * lane.length_m + 0.1);
  }
  EXPECT_GE(car, 2);   // two lanes a direction
  EXPECT_EQ(walk, 1);  // and a sidewalk
  int lights = 0;
  for (const auto& j : net->junctions()) lights += j.type == "traffic_light";
  EXPECT_GE(lights, 9);  // at least 3 x 3 signalized junctions
  EXPECT_GT(net->CarLaneLength_m(), 5000.0);
  EXPECT_GT(net->SidewalkLength_m(), 1000.0);
  // every connection into a junction with a light names the light and its link
  for (const Connection& c : net->connections()) {
    const Edge& from = net->edges()[net->lanes()[c.from_lane].edge];
    const int j = net->FindJunction(from.to_junction);
    if (j >= 0 && net->junctions()[j].type == "traffic_light" && net->lanes()[c.from_lane].allows_car) {
      EXPECT_FALSE(c.tl.empty()) << net->lanes()[c.from_lane].id;
      EXPECT_GE(c.link_index, 0);
    }
  }
}

TEST(RoadNetwork, FastestRouteTurnsWhereTheMapSays) {
  const auto net = Net("grid");
  const auto route = net->FastestCarRoute(net->FindEdge("A0B0"), net->FindEdge("B1C1"));
  ASSERT_FALSE(route.empty());
  EXPECT_EQ(net->edges()[route.front()].id, "A0B0");
  EXPECT_EQ(net->edges()[route.back()].id, "B1C1");
  for (size_t i = 1; i < route.size(); ++i) {
    EXPECT_FALSE(net->CarConnections(route[i - 1], route[i]).empty());
  }
  // a sidewalk-only or unknown edge has no car route
  EXPECT_TRUE(net->FastestCarRoute(-1, route.back()).empty());
}

TEST(RoadNetwork, NearestCarLaneSnapsAPoint) {
  const auto net = Net("grid");
  const Lane& lane = net->lanes()[net->edges()[net->FindEdge("A0B0")].lanes.back()];
  const Vec2 p = lane.PointAt(30.0);
  double s, d;
  const int found = net->NearestCarLane(p + Vec2{0.0, 0.3}, &s, &d);
  ASSERT_GE(found, 0);
  EXPECT_TRUE(net->lanes()[found].allows_car);
  EXPECT_LT(d, 1.0);
}

// <location netOffset>: CARLA's co-simulation networks carry theirs (Town01: 0.06,328.61)
TEST(RoadNetwork, ReadsTheNetOffsetAndRefusesAMalformedOne) {
  EXPECT_DOUBLE_EQ(testing::Net("grid")->net_offset().x, 0.0);
  EXPECT_DOUBLE_EQ(testing::Net("grid")->net_offset().y, 0.0);
  std::stringstream text;
  text << std::ifstream(testing::MapFile("grid")).rdbuf();
  const std::string grid = text.str(), from = "netOffset=\"0.00,0.00\"";
  ASSERT_NE(grid.find(from), std::string::npos);
  const testing::ScratchDir dir("net_offset");
  auto with = [&](const std::string& offset) {
    std::string net = grid;
    net.replace(net.find(from), from.size(), "netOffset=\"" + offset + "\"");
    const std::string file = (dir / "Town01.net.xml").string();
    std::ofstream(file) << net;
    return file;
  };
  const RoadNetwork town = RoadNetwork::Load(with("0.06,328.61"));
  EXPECT_DOUBLE_EQ(town.net_offset().x, 0.06);
  EXPECT_DOUBLE_EQ(town.net_offset().y, 328.61);
  for (const char* bad : {"0.06", "a,b", "1,2,3", "nan,1", ""}) {
    try {
      RoadNetwork::Load(with(bad));
      ADD_FAILURE() << "loaded netOffset " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("is not an x,y pair of numbers"), std::string::npos) << e.what();
    }
  }
}

TEST(RoadNetwork, TheHighwayBridgeIsRaisedAndTheGridIsFlat) {
  EXPECT_FALSE(Net("grid")->has_elevation());
  const auto net = Net("highway");
  ASSERT_TRUE(net->has_elevation());
  // the crossroad over the motorway at interchange A: up at 5.5 m between its ramps, 0 at its ends
  const Lane& bridge = net->lanes()[net->edges()[net->FindEdge("ASAN")].lanes.back()];
  EXPECT_NEAR(bridge.ZAt(0.5 * bridge.shape_s.back()), 5.5, 1e-9);
  EXPECT_NEAR(bridge.ZAt(0.0), 0.0, 1e-9);
  const Lane& motorway = net->lanes()[net->edges()[net->FindEdge("WB1a")].lanes.front()];
  EXPECT_TRUE(motorway.shape_z.empty());
  EXPECT_EQ(motorway.ZAt(10.0), 0.0);
}

// A network converted from OpenStreetMap and shipped with SUMO: rails, bus and
// bicycle lanes, internal junction lanes. Cars may use only passenger lanes.
TEST(RoadNetwork, LoadsAnOpenStreetMapNetworkAndKeepsCarsOffOtherLanes) {
  const std::string file = roadschool::testing::SumoFile("tools/game/DRT/osm.net.xml");
  ASSERT_TRUE(std::filesystem::is_regular_file(file)) << "sumo-tools ships tools/game/DRT/osm.net.xml";
  const RoadNetwork net = RoadNetwork::Load(file);
  int internal = 0, car = 0, not_car = 0;
  for (const Lane& lane : net.lanes()) {
    const Edge& e = net.edges()[lane.edge];
    internal += e.function == EdgeFunction::kInternal;
    car += lane.allows_car;
    not_car += !lane.allows_car;
  }
  EXPECT_GT(internal, 100);
  EXPECT_GT(car, 1000);
  EXPECT_GT(not_car, 1000);  // rails, bus-only, bicycle and sidewalk lanes
  // the bus/bicycle lane and the rail lanes of the file are not for cars
  int checked = 0;
  for (const Lane& lane : net.lanes()) {
    if (lane.id.find(":") == 0) continue;
    if (!lane.allows_car && lane.allows_pedestrian) ++checked;
  }
  EXPECT_GT(checked, 100);
  // routes between car edges cross internal lanes only where cars may go
  std::vector<int> car_edges;
  for (size_t e = 0; e < net.edges().size(); ++e) {
    if (net.edges()[e].function == EdgeFunction::kNormal && net.edges()[e].allows_car &&
        net.edges()[e].length_m > 50) {
      car_edges.push_back(static_cast<int>(e));
    }
  }
  ASSERT_GT(car_edges.size(), 20u);
  int routed = 0;
  for (size_t k = 0; k + 1 < 20; ++k) {
    const auto route = net.FastestCarRoute(car_edges[k * 7 % car_edges.size()],
                                           car_edges[(k * 13 + 5) % car_edges.size()]);
    if (route.empty()) continue;
    ++routed;
    for (int e : route) EXPECT_TRUE(net.edges()[e].allows_car);
  }
  EXPECT_GT(routed, 5);
}

}  // namespace
}  // namespace roadschool::map
