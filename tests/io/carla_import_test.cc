#include "roadschool/io/carla_import.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "roadschool/io/suite.h"
#include "roadschool/map/carla_routes.h"
#include "test_util.h"

namespace roadschool::io {
namespace {

namespace fs = std::filesystem;
using roadschool::testing::RunCli;

// the CARLA coordinates the test writes its route files in: network = (x + 120.5, 330.25 - y)
constexpr Vec2 kOffset{120.5, 330.25};

std::string Xy(Vec2 net_point) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "x=\"%.3f\" y=\"%.3f\" z=\"0.0\"", net_point.x - kOffset.x,
                kOffset.y - net_point.y);
  return buf;
}

// the CARLA yaw (degrees, clockwise) of a heading on the network (radians, anticlockwise)
double Yaw(double heading_rad) { return -heading_rad * 180.0 / 3.14159265358979323846; }

// a reference route on grid that is not the fastest from its start to its end: from W1 east, a
// block north round B2-C2 and back down to row 1, to E1
const sim::WorldModel& Reference() {
  static const sim::WorldModel model = [] {
    sim::RouteSpec r = roadschool::testing::Route("grid", "W1A1", "D1E1");
    sim::Place via;
    via.edge = "B2C2";
    r.waypoints.push_back(via);
    return sim::BuildWorldModel(r, roadschool::testing::Net("grid"));
  }();
  return model;
}

// the first position lies this far along the reference route: the imported route starts there
constexpr double kFirst_m = 1.0;

// the reference route's points every `step_m`, as CARLA <position>s (or 1.0 <waypoint>s with yaw)
std::string Positions(double step_m, bool leaderboard1) {
  const map::LanePath& path = Reference().path;
  std::string out = leaderboard1 ? "" : "<waypoints>\n";
  for (double s = kFirst_m;; s = std::min(s + step_m, path.length_m() - 1.0)) {
    double heading;
    const Vec2 p = path.PointAt(s, &heading);
    if (leaderboard1) {
      char yaw[64];
      std::snprintf(yaw, sizeof yaw, " pitch=\"0\" roll=\"0\" yaw=\"%.2f\"", Yaw(heading));
      out += "  <waypoint " + Xy(p) + yaw + "/>\n";
    } else {
      out += "  <position " + Xy(p) + "/>\n";
    }
    if (s >= path.length_m() - 1.0) break;
  }
  return leaderboard1 ? out : out + "</waypoints>\n";
}

// a <scenario> whose trigger point is the reference route's point at s (shifted `aside_m` left)
std::string Scenario(const std::string& name, const std::string& type, double s,
                     const std::string& params = "", double aside_m = 0.0) {
  double heading;
  Vec2 p = Reference().path.PointAt(s, &heading);
  p = p + aside_m * Vec2{-std::sin(heading), std::cos(heading)};
  char yaw[32];
  std::snprintf(yaw, sizeof yaw, " yaw=\"%.1f\"", Yaw(heading));
  return "<scenario name=\"" + name + "\" type=\"" + type + "\"><trigger_point " + Xy(p) + yaw + "/>" +
         params + "</scenario>\n";
}

// where the reference route meets its k-th signalled junction (0: the first)
double LightS(int k) {
  for (const map::JunctionEntry& j : Reference().path.junctions()) {
    if (j.control == map::Control::kTrafficLight && k-- == 0) return j.s_m;
  }
  return -1.0;
}

// where the reference route enters edge `id`
double EdgeStartS(const std::string& id) {
  const map::RoadNetwork& net = *roadschool::testing::Net("grid");
  for (const map::PathSegment& seg : Reference().path.segments()) {
    if (net.edges()[net.lanes()[seg.lane].edge].id == id) return seg.path_s0_m;
  }
  return -1.0;
}

struct Scratch {
  roadschool::testing::ScratchDir dir{"carla_import"};
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string file = (dir / name).string();
    std::ofstream(file) << text;
    return file;
  }
};

CarlaImportOptions Options(const Scratch& scratch, const std::string& routes_file) {
  CarlaImportOptions o;
  o.routes_file = routes_file;
  o.net = roadschool::testing::MapFile("grid");
  o.has_offset = true;
  o.offset = kOffset;
  o.town = "Town01";
  o.out = (scratch.dir / "suite.yaml").string();
  return o;
}

std::string ReadAll(const std::string& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// the route file of the main test: the reference route, a second route on another town, and
// scenarios of types we play, of types we do not, and one off the route
std::string MainRouteFile() {
  const double a2b2 = EdgeStartS("A2B2");
  std::string scenarios =
      Scenario("HardBreakRoute_1", "HardBreakRoute", 40.0) + Scenario("ControlLoss_1", "ControlLoss", 60.0) +
      Scenario("OppositeVehicleRunningRedLight_1", "OppositeVehicleRunningRedLight", LightS(3) - 20.0,
               "<direction value=\"left\"/>") +
      Scenario("Accident_1", "Accident", a2b2 - 25.0,
               "<distance value=\"40\"/><direction value=\"right\"/><speed value=\"50\"/>") +
      Scenario("ParkedObstacle_1", "ParkedObstacle", a2b2 + 20.0, "<distance value=\"20\"/>") +
      Scenario("HardBreakRoute_2", "HardBreakRoute", 300.0) +
      Scenario("DynamicObjectCrossing_1", "DynamicObjectCrossing", 300.0, "<direction value=\"left\"/>") +
      Scenario("HardBreakRoute_far", "HardBreakRoute", 250.0, "", 40.0) +
      Scenario("ParkingExit_1", "ParkingExit", 5.0, "<direction value=\"right\"/>");
  return "<?xml version=\"1.0\"?>\n<routes>\n<route id=\"7\" town=\"Town01\">\n"
         "<weathers><weather route_percentage=\"0\" cloudiness=\"5.0\"/></weathers>\n" +
         Positions(25.0, false) + "<scenarios>\n" + scenarios + "</scenarios>\n</route>\n" +
         "<route id=\"8\" town=\"Town02\">\n<waypoints><position x=\"1\" y=\"2\" z=\"0\"/><position x=\"3\" "
         "y=\"4\" z=\"0\"/>"
         "</waypoints>\n</route>\n</routes>\n";
}

TEST(CarlaImport, SnapsTheRouteToLanesAndFollowsItThroughFewWaypoints) {
  const Scratch scratch;
  const std::string routes = scratch.Write("routes.xml", MainRouteFile());
  const CarlaImport imp = ImportCarlaRoutes(Options(scratch, routes));
  ASSERT_EQ(imp.routes.size(), 1u);
  const CarlaImportedRoute& r = imp.routes[0];
  EXPECT_EQ(r.spec.id, "Town01_7");
  EXPECT_EQ(r.spec.start.edge, "W1A1");
  EXPECT_EQ(r.spec.end.edge, "D1E1");
  // positions every 25 m: dozens of them, of which the route needs one or two as waypoints
  EXPECT_GT(r.positions, 30u);
  EXPECT_GE(r.spec.waypoints.size(), 1u);
  EXPECT_LE(r.spec.waypoints.size(), 3u);
  EXPECT_LT(r.farthest_m, 0.5);  // the positions lie on the route's own centreline

  // the written suite loads, and its route is the reference's, edge for edge
  const Suite suite = LoadSuite(Options(scratch, routes).out);
  ASSERT_EQ(suite.routes.size(), 1u);
  const sim::WorldModel model = sim::BuildWorldModel(suite.routes[0], suite.NetworkOf(suite.routes[0]));
  EXPECT_EQ(model.route_edges, Reference().route_edges);
  EXPECT_NEAR(model.path.length_m(), Reference().path.length_m(), 2.0);

  // another town's route is listed, not dropped
  ASSERT_EQ(imp.skipped_routes.size(), 1u);
  EXPECT_NE(imp.skipped_routes[0].what.find("route 8 (town Town02"), std::string::npos);
}

TEST(CarlaImport, MapsTheScenariosWePlayAndListsTheRest) {
  const Scratch scratch;
  const std::string routes = scratch.Write("routes.xml", MainRouteFile());
  const CarlaImport imp = ImportCarlaRoutes(Options(scratch, routes));
  ASSERT_EQ(imp.routes.size(), 1u);
  const CarlaImportedRoute& r = imp.routes[0];
  std::map<std::string, const sim::ScenarioEvent*> events;
  for (const sim::ScenarioEvent& e : r.spec.events) events[e.type] = &e;
  // HardBreakRoute: at its trigger point, 40 m along the reference route
  const std::string report = ::testing::PrintToString(CarlaImportReport(imp));
  ASSERT_TRUE(events.count("HardBreakRoute")) << report;
  EXPECT_NEAR(events["HardBreakRoute"]->at_m, 40.0 - kFirst_m, 0.15);
  // Accident: `distance` 40 m past its trigger (25 m before edge A2B2), leaning right in CARLA:
  // passed on the left
  ASSERT_TRUE(events.count("Accident")) << report;
  EXPECT_NEAR(events["Accident"]->at_m, EdgeStartS("A2B2") + 15.0 - kFirst_m, 0.15);
  EXPECT_EQ(events["Accident"]->side, "left");
  // the red-light runner: at its trigger, from the left
  ASSERT_TRUE(events.count("OppositeVehicleRunningRedLight")) << report;
  EXPECT_NEAR(events["OppositeVehicleRunningRedLight"]->at_m, LightS(3) - 20.0 - kFirst_m, 0.15);
  EXPECT_EQ(events["OppositeVehicleRunningRedLight"]->side, "left");
  ASSERT_EQ(r.spec.events.size(), 3u) << report;
  EXPECT_EQ(r.spec.events[0].type, "HardBreakRoute");  // in route order
  EXPECT_EQ(r.spec.events[2].type, "OppositeVehicleRunningRedLight");

  // the rest, each with its reason
  std::map<std::string, std::string> skipped;
  for (const CarlaSkip& s : r.skipped) skipped[s.what.substr(9, s.what.find(' ', 9) - 9)] = s.why;
  ASSERT_EQ(skipped.size(), 6u) << report;
  EXPECT_EQ(skipped["ControlLoss_1"], "no roadschool event of this type");
  EXPECT_EQ(skipped["ParkingExit_1"], "no roadschool event of this type");
  EXPECT_NE(skipped["HardBreakRoute_far"].find("40.0 m from the route"), std::string::npos)
      << skipped["HardBreakRoute_far"];
  EXPECT_NE(skipped["DynamicObjectCrossing_1"].find("direction left"), std::string::npos);
  // one event at a time: the parked car stands where the accident is still being passed, and the
  // second leader would drive ahead of the ego from the start
  EXPECT_NE(skipped["ParkedObstacle_1"].find("Accident at"), std::string::npos)
      << skipped["ParkedObstacle_1"];
  EXPECT_NE(skipped["HardBreakRoute_2"].find("HardBreakRoute at 39.0 m acts on the route up to"),
            std::string::npos)
      << skipped["HardBreakRoute_2"];

  // the written file says so too, and its events are the ones loaded
  const std::string text = ReadAll(Options(scratch, routes).out);
  EXPECT_NE(text.find("#   skipped scenario ControlLoss_1 (ControlLoss, line"), std::string::npos) << text;
  EXPECT_NE(text.find("scenario types skipped (no roadschool event): ControlLoss (1), ParkingExit (1)"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("not mapped: speed"), std::string::npos) << text;
  const Suite suite = LoadSuite(Options(scratch, routes).out);
  ASSERT_EQ(suite.routes[0].events.size(), 3u);
  const sim::WorldModel model = sim::BuildWorldModel(suite.routes[0], suite.NetworkOf(suite.routes[0]));
  EXPECT_EQ(model.events.size(), 3u);
}

TEST(CarlaImport, ReadsTheLeaderboard1FormAndTheNetworksOwnOffsetAndTown) {
  const Scratch scratch;
  // a copy of grid named as a CARLA town, carrying the test's offset as its netOffset
  std::string net = ReadAll(roadschool::testing::MapFile("grid"));
  const std::string from = "netOffset=\"0.00,0.00\"";
  ASSERT_NE(net.find(from), std::string::npos);
  net.replace(net.find(from), from.size(), "netOffset=\"120.50,330.25\"");
  const std::string net_file = scratch.Write("Town01.net.xml", net);
  const std::string routes =
      scratch.Write("routes_1.xml", "<routes>\n<route id=\"0\" town=\"Town01\">\n" + Positions(40.0, true) +
                                        "</route>\n</routes>\n");
  CarlaImportOptions o = Options(scratch, routes);
  o.net = net_file;
  o.has_offset = false;
  o.town.clear();
  const CarlaImport imp = ImportCarlaRoutes(o);
  EXPECT_EQ(imp.town, "Town01");
  EXPECT_EQ(imp.offset_source, "the network's netOffset");
  EXPECT_DOUBLE_EQ(imp.offset.y, 330.25);
  EXPECT_EQ(imp.map, "Town01.net.xml");  // beside the suite
  ASSERT_EQ(imp.routes.size(), 1u);
  EXPECT_TRUE(imp.routes[0].leaderboard1);
  const Suite suite = LoadSuite(o.out);
  const sim::WorldModel model = sim::BuildWorldModel(suite.routes[0], suite.NetworkOf(suite.routes[0]));
  EXPECT_EQ(model.route_edges, Reference().route_edges);
  EXPECT_NE(CarlaImportReport(imp)[1].find("Leaderboard 1.0 form"), std::string::npos);
}

// the error of importing `text` (one line naming the file), "" if it imports; the suite file
// already there is never touched by a failed import
std::string ErrorOf(const std::string& text, double offset_y = kOffset.y) {
  const Scratch scratch;
  const std::string routes = scratch.Write("bad.xml", text);
  CarlaImportOptions o = Options(scratch, routes);
  o.offset.y = offset_y;
  std::ofstream(o.out) << "keep me\n";
  std::string error;
  try {
    ImportCarlaRoutes(o);
  } catch (const InputError& e) {
    error = e.what();
  }
  EXPECT_EQ(ReadAll(o.out), "keep me\n");
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  if (!error.empty()) {
    EXPECT_EQ(error.rfind(routes, 0), 0u) << error;
    return error.substr(routes.size());
  }
  return "";
}

TEST(CarlaImport, RefusesBadInputWithOneLineNamingFileLineAndElement) {
  const std::string good = Positions(25.0, false);
  auto route = [](const std::string& town, const std::string& body) {
    return "<routes>\n<route id=\"1\" town=\"" + town + "\">\n" + body + "</route>\n</routes>\n";
  };
  // unknown towns, and a file with no route on the network's town
  EXPECT_EQ(ErrorOf(route("Atlantis", good)).rfind(":2: <route>: route '1': unknown town 'Atlantis'", 0), 0u)
      << ErrorOf(route("Atlantis", good));
  EXPECT_NE(ErrorOf(route("Town02", good))
                .find("no route could be imported onto grid.net.xml (town Town01; the file's towns: Town02)"),
            std::string::npos)
      << ErrorOf(route("Town02", good));
  // malformed positions
  EXPECT_EQ(ErrorOf(route(
                "Town01",
                "<waypoints>\n<position x=\"1\" y=\"2\"/>\n<position x=\"abc\" y=\"2\"/>\n</waypoints>\n")),
            ":5: <position>: x=\"abc\" is not a number");
  EXPECT_EQ(ErrorOf(route("Town01",
                          "<waypoints>\n<position x=\"1\" y=\"2\"/>\n<position x=\"1\"/>\n</waypoints>\n")),
            ":5: <position>: missing attribute 'y' (a number)");
  EXPECT_EQ(ErrorOf(route(
                "Town01",
                "<waypoints>\n<position x=\"nan\" y=\"2\"/>\n<position x=\"1\" y=\"1\"/>\n</waypoints>\n")),
            ":4: <position>: x=\"nan\" is out of range (finite, |x| <= 1e7 m)");
  // an offset that puts the positions off the network
  EXPECT_NE(ErrorOf(route("Town01", good), kOffset.y + 1000.0).find(": <position>: CARLA ("),
            std::string::npos);
  EXPECT_NE(ErrorOf(route("Town01", good), kOffset.y + 1000.0)
                .find("is the offset right? (120.50,1330.25 from --offset"),
            std::string::npos)
      << ErrorOf(route("Town01", good), kOffset.y + 1000.0);
  // missing elements
  EXPECT_EQ(ErrorOf(route("Town01", "")),
            ":2: <route>: route '1' has 0 positions (needs <waypoints> with at least 2 <position x y z/>)");
  EXPECT_EQ(ErrorOf("<routes>\n<route town=\"Town01\">\n" + good + "</route>\n</routes>\n"),
            ":2: <route>: missing attribute 'id'");
  EXPECT_EQ(ErrorOf("<routes>\n<route id=\"1\">\n" + good + "</route>\n</routes>\n"),
            ":2: <route>: route '1': missing attribute 'town' (e.g. Town01)");
  EXPECT_EQ(
      ErrorOf(route(
          "Town01",
          good + "<scenarios>\n<scenario name=\"A_1\" type=\"Accident\">\n</scenario>\n</scenarios>\n")),
      ":" + std::to_string(4 + static_cast<int>(std::count(good.begin(), good.end(), '\n'))) +
          ": <scenario>: scenario 'A_1' has no <trigger_point x y z yaw/>");
  EXPECT_EQ(ErrorOf("<routes>\n</routes>\n"), ":1: <routes>: no <route> in it");
  EXPECT_EQ(ErrorOf("<routs/>\n").rfind(":1: not a CARLA route file", 0), 0u);
  const std::string broken =
      "<routes>\n<route id=\"1\" town=\"Town01\">\n<waypoints><position x=\"1\" y=\"2\"></waypoints>\n";
  EXPECT_EQ(ErrorOf(broken).rfind(":3: not valid XML (", 0), 0u) << ErrorOf(broken);
  const std::string twice = "<routes>\n<route id=\"1\" town=\"Town01\">\n" + good +
                            "</route>\n<route id=\"1\" town=\"Town01\">\n" + good + "</route>\n</routes>\n";
  EXPECT_NE(ErrorOf(twice).find(": <route>: route id '1' is given twice"), std::string::npos)
      << ErrorOf(twice);
  // a scenario parameter that is not a number
  EXPECT_NE(ErrorOf(route("Town01", good + "<scenarios>\n" +
                                        Scenario("A_1", "Accident", 20.0, "\n<distance value=\"far\"/>") +
                                        "</scenarios>\n"))
                .find(": <distance>: value \"far\" is not a number"),
            std::string::npos);
}

// the command: exit 2 and one line on bad input, the report on stdout, and a suite that drives
TEST(CarlaImport, CommandWritesASuiteThatDrives) {
  const Scratch scratch;
  const std::string routes = scratch.Write("routes.xml", MainRouteFile());
  const std::string out = (scratch.dir / "carla.yaml").string();
  const auto r = RunCli("import-carla-routes " + routes +
                        " --net grid --offset 120.5,330.25 --town Town01 --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("1 of 2 routes of routes.xml imported onto grid.net.xml (town Town01)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("  skipped scenario ControlLoss_1 (ControlLoss, line"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("skipped route 8 (town Town02"), std::string::npos) << r.out;
  const auto suites = RunCli("suites " + out);
  EXPECT_EQ(suites.code, 0) << suites.out;
  EXPECT_NE(suites.out.find("event HardBreakRoute"), std::string::npos) << suites.out;
  const auto drive = RunCli("drive --suite " + out + " --route Town01_7 --agent idle --max-steps 40");
  EXPECT_EQ(drive.code, 0) << drive.out;
  EXPECT_NE(drive.out.find("Town01_7:"), std::string::npos) << drive.out;

  for (const std::string& args :
       {"import-carla-routes " + routes + " --net grid --offset 120.5,1330.25 --town Town01 --out " + out,
        "import-carla-routes " + routes + " --net grid --offset 120.5 --town Town01 --out " + out,
        "import-carla-routes " + routes + " --net atlantis --out " + out,
        "import-carla-routes " + routes + " --net grid --out " + out}) {
    const auto bad = RunCli(args);
    EXPECT_EQ(bad.code, 2) << args << "\n" << bad.out;
    EXPECT_EQ(bad.out.find('\n'), bad.out.size() - 1) << "one line: " << bad.out;
    EXPECT_EQ(bad.out.rfind("roadschool: ", 0), 0u) << bad.out;
  }
}

}  // namespace
}  // namespace roadschool::io
