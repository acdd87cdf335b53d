// The renderer on hand-built world states (no SUMO): what lands on which BEV
// pixels, what the camera sees, the conditions, and golden images of a fixed
// scene. Regenerate the goldens with ROADSCHOOL_UPDATE_GOLDEN=1 (then look at
// them: tests/render/golden/*.png).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "roadschool/io/image.h"
#include "roadschool/render/renderer.h"
#include "roadschool/sim/scenario.h"
#include "test_util.h"

namespace roadschool::render {
namespace {

using roadschool::testing::Net;
using roadschool::testing::Route;

// the grid's straight route east through four signals, with no SUMO behind it
const sim::WorldModel& GridModel() {
  static const sim::WorldModel model = sim::BuildWorldModel(Route("grid", "W1A1", "D1E1"), Net("grid"));
  return model;
}

// one renderer for most tests (building one costs ~50 ms)
Renderer& GridRenderer() {
  static Renderer renderer(GridModel());
  return renderer;
}

// the ego on the route, `before_m` before its first signalised stop line
sim::WorldState StateBeforeFirstSignal(const sim::WorldModel& m, double before_m,
                                       const map::JunctionEntry** entry) {
  const map::JunctionEntry* first = nullptr;
  for (const auto& j : m.path.junctions()) {
    if (j.control == map::Control::kTrafficLight) {
      first = &j;
      break;
    }
  }
  EXPECT_NE(first, nullptr);
  if (entry) *entry = first;
  sim::WorldState s;
  double heading = 0.0;
  const Vec2 p = m.path.PointAt(first->s_m - before_m, &heading);
  s.ego.pose = {p.x, p.y, heading};
  return s;
}

// every light of the network with every link in one state
std::vector<LightState> AllLights(const map::RoadNetwork& net, Light state) {
  std::map<std::string, int> links;
  for (const auto& c : net.connections()) {
    if (!c.tl.empty()) links[c.tl] = std::max(links[c.tl], c.link_index + 1);
  }
  std::vector<LightState> out;
  for (const auto& [id, n] : links) out.push_back({id, std::vector<Light>(n, state), 0.0});
  return out;
}

Actor Car(ActorHandle h, const Pose2& ego, Vec2 body, double dyaw, double length = 4.5, double width = 1.8) {
  Actor a;
  a.handle = h;
  a.kind = ActorKind::kVehicle;
  const Vec2 w = ego.ToWorld(body);
  a.pose = {w.x, w.y, ego.yaw_rad + dyaw};
  a.length_m = length;
  a.width_m = width;
  return a;
}

TEST(Bev, TensorHasTheDocumentedShapeAndChannels) {
  BevImage bev;
  sim::WorldState s = StateBeforeFirstSignal(GridModel(), 20.0, nullptr);
  GridRenderer().RenderBev(s, &bev);
  EXPECT_EQ(bev.channels, kBevChannelCount);
  EXPECT_EQ(bev.height, 192);
  EXPECT_EQ(bev.width, 192);
  ASSERT_EQ(bev.data.size(), static_cast<size_t>(kBevChannelCount) * 192 * 192);
  EXPECT_EQ(BevChannelNames().size(), static_cast<size_t>(kBevChannelCount));
  EXPECT_STREQ(BevChannelNames()[kBevVehicle], "vehicle");
  // every value is a mask value
  for (uint8_t v : bev.data) ASSERT_TRUE(v == 0 || v == 255);
  // the ego sits at its fixed pixel, on the road and on its route
  const Vec2 px = BevConfig{}.BodyToPixel({0, 0});
  const int row = static_cast<int>(px.y), col = static_cast<int>(px.x);
  EXPECT_EQ(row, 144);
  EXPECT_EQ(col, 96);
  EXPECT_EQ(bev.At(kBevEgo, row, col), 255);
  EXPECT_EQ(bev.At(kBevRoad, row, col), 255);
  EXPECT_EQ(bev.At(kBevRoute, row, col), 255);
  // lane markings exist, and no actor is drawn without actors
  size_t solid = 0, dashed = 0, vehicles = 0;
  for (int r = 0; r < 192; ++r) {
    for (int c = 0; c < 192; ++c) {
      solid += bev.At(kBevLaneSolid, r, c) != 0;
      dashed += bev.At(kBevLaneDashed, r, c) != 0;
      vehicles += bev.At(kBevVehicle, r, c) != 0;
    }
  }
  EXPECT_GT(solid, 100u);
  EXPECT_GT(dashed, 20u);
  EXPECT_EQ(vehicles, 0u);
}

TEST(Bev, AVehicleLandsOnItsFootprint) {
  sim::WorldState s = StateBeforeFirstSignal(GridModel(), 40.0, nullptr);
  const Pose2 ego = s.ego.pose;
  // 12 m ahead, 3.2 m left, turned 0.4 rad
  const Actor car = Car(7, ego, {12.0, 3.2}, 0.4);
  s.actors.push_back(car);
  BevImage bev;
  GridRenderer().RenderBev(s, &bev);
  const BevConfig cfg;
  int inside = 0, outside = 0, wrong = 0;
  for (int r = 0; r < bev.height; ++r) {
    for (int c = 0; c < bev.width; ++c) {
      // the pixel centre in the car's frame
      const Vec2 body{(cfg.ego_row_fraction * bev.height - (r + 0.5)) / cfg.pixels_per_m,
                      (cfg.ego_col_fraction * bev.width - (c + 0.5)) / cfg.pixels_per_m};
      const Vec2 local = car.pose.ToBody(ego.ToWorld(body));
      const double margin = 1.0 / cfg.pixels_per_m;  // a pixel of slack at the edges
      const bool in =
          std::abs(local.x) < car.length_m / 2 - margin && std::abs(local.y) < car.width_m / 2 - margin;
      const bool out =
          std::abs(local.x) > car.length_m / 2 + margin || std::abs(local.y) > car.width_m / 2 + margin;
      const bool set = bev.At(kBevVehicle, r, c) != 0;
      if (in) {
        ++inside;
        wrong += !set;
      } else if (out) {
        ++outside;
        wrong += set;
      }
    }
  }
  EXPECT_GT(inside, 100);  // 4.5 x 1.8 m at 5 px/m is ~200 px
  EXPECT_EQ(wrong, 0) << inside << " inside, " << outside << " outside";
  // a pedestrian shows as at least a 1 m square, in its own channel
  Actor ped;
  ped.handle = 9;
  ped.kind = ActorKind::kPedestrian;
  const Vec2 w = ego.ToWorld({5.0, -6.0});
  ped.pose = {w.x, w.y, 0.0};
  ped.length_m = 0.3;
  ped.width_m = 0.5;
  s.actors = {ped};
  GridRenderer().RenderBev(s, &bev);
  const Vec2 px = cfg.BodyToPixel({5.0, -6.0});
  EXPECT_EQ(bev.At(kBevPedestrian, static_cast<int>(px.y), static_cast<int>(px.x)), 255);
  EXPECT_EQ(bev.At(kBevVehicle, static_cast<int>(px.y), static_cast<int>(px.x)), 0);
}

TEST(Bev, ALightFillsItsChannelAtItsStopLine) {
  const sim::WorldModel& m = GridModel();
  const map::JunctionEntry* entry = nullptr;
  sim::WorldState s = StateBeforeFirstSignal(m, 15.0, &entry);
  const map::Connection& conn = m.net->connections()[entry->connection];
  const map::Lane& lane = m.net->lanes()[conn.from_lane];
  // the bar lies in the last metre of the from-lane
  double heading = 0.0;
  const Vec2 end = lane.PointAt(lane.shape_s.back(), &heading);
  const Vec2 bar_centre = end - 0.5 * Vec2{std::cos(heading), std::sin(heading)};
  const Vec2 px = BevConfig{}.BodyToPixel(s.ego.pose.ToBody(bar_centre));
  const int row = static_cast<int>(px.y), col = static_cast<int>(px.x);
  ASSERT_TRUE(row >= 0 && row < 192 && col >= 0 && col < 192);
  BevImage bev;
  const auto count = [&](int channel) {
    int n = 0;
    for (int r = std::max(0, row - 8); r < std::min(192, row + 8); ++r) {
      for (int c = std::max(0, col - 12); c < std::min(192, col + 12); ++c) n += bev.At(channel, r, c) != 0;
    }
    return n;
  };
  s.lights = AllLights(*m.net, Light::kRed);
  GridRenderer().RenderBev(s, &bev);
  EXPECT_EQ(bev.At(kBevLightRed, row, col), 255);
  EXPECT_GT(count(kBevLightRed), 20);
  EXPECT_EQ(count(kBevLightGreen), 0);
  EXPECT_EQ(count(kBevLightAmber), 0);
  s.lights = AllLights(*m.net, Light::kGreenPriority);
  GridRenderer().RenderBev(s, &bev);
  EXPECT_EQ(bev.At(kBevLightGreen, row, col), 255);
  EXPECT_EQ(count(kBevLightRed), 0);
  s.lights = AllLights(*m.net, Light::kAmber);
  GridRenderer().RenderBev(s, &bev);
  EXPECT_EQ(bev.At(kBevLightAmber, row, col), 255);
  // only this link amber, the rest red: the bar of this connection is amber
  s.lights = AllLights(*m.net, Light::kRed);
  for (auto& l : s.lights) {
    if (l.id == conn.tl) l.state[conn.link_index] = Light::kAmber;
  }
  GridRenderer().RenderBev(s, &bev);
  EXPECT_GT(count(kBevLightAmber), 0);
  EXPECT_GT(count(kBevLightRed), 0);
  // no light states known: no bars
  s.lights.clear();
  GridRenderer().RenderBev(s, &bev);
  EXPECT_EQ(count(kBevLightRed) + count(kBevLightGreen) + count(kBevLightAmber), 0);
}

TEST(Bev, StopLinesAndCrossingsAreWhereTheMapHasThem) {
  // the suburb has stop signs (state 's') and crossings
  const auto net = Net("suburb");
  const sim::WorldModel m = sim::BuildWorldModel(Route("suburb", "WJ1", "J3E"), net);
  Renderer renderer(m);
  BevImage bev;
  const BevConfig cfg;
  // a stop line: view from 10 m before the end of a lane whose connection has state 's'
  int stop_lane = -1;
  for (const auto& c : net->connections()) {
    if (c.state == 's' && net->lanes()[c.from_lane].allows_car &&
        net->edges()[net->lanes()[c.from_lane].edge].function == map::EdgeFunction::kNormal) {
      stop_lane = c.from_lane;
      break;
    }
  }
  ASSERT_GE(stop_lane, 0);
  const map::Lane& lane = net->lanes()[stop_lane];
  double heading = 0.0;
  const Vec2 end = lane.PointAt(lane.shape_s.back(), &heading);
  const Vec2 at = lane.PointAt(lane.shape_s.back() - 10.0);
  sim::WorldState s;
  s.ego.pose = {at.x, at.y, heading};
  renderer.RenderBev(s, &bev);
  const Vec2 line_px =
      cfg.BodyToPixel(s.ego.pose.ToBody(end - 0.25 * Vec2{std::cos(heading), std::sin(heading)}));
  EXPECT_EQ(bev.At(kBevStopLine, static_cast<int>(line_px.y), static_cast<int>(line_px.x)), 255);
  // a crossing: its centre is in the crossing channel and on the road
  for (const auto& e : net->edges()) {
    if (e.function != map::EdgeFunction::kCrossing) continue;
    const map::Lane& cl = net->lanes()[e.lanes[0]];
    const Vec2 mid = cl.PointAt(cl.shape_s.back() / 2);
    s.ego.pose = {mid.x - 5.0, mid.y, 0.0};
    renderer.RenderBev(s, &bev);
    const Vec2 px = cfg.BodyToPixel(s.ego.pose.ToBody(mid));
    EXPECT_EQ(bev.At(kBevCrossing, static_cast<int>(px.y), static_cast<int>(px.x)), 255) << e.id;
    break;
  }
}

double MeanBrightness(const Image& im) {
  double s = 0.0;
  for (uint8_t v : im.rgb) s += v;
  return s / im.rgb.size();
}

TEST(Camera, SeesACarTwentyMetresAheadInTheMiddle) {
  sim::WorldState s = StateBeforeFirstSignal(GridModel(), 60.0, nullptr);
  Image empty, with_car;
  GridRenderer().RenderCamera(s, 0, &empty);
  EXPECT_EQ(empty.width, 256);
  EXPECT_EQ(empty.height, 144);
  s.actors.push_back(Car(3, s.ego.pose, {20.0, 0.0}, 0.0));
  GridRenderer().RenderCamera(s, 0, &with_car);
  int changed = 0, central = 0, min_c = 999, max_c = -1, min_r = 999, max_r = -1;
  for (int r = 0; r < empty.height; ++r) {
    for (int c = 0; c < empty.width; ++c) {
      int d = 0;
      for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(empty.At(r, c)[k] - with_car.At(r, c)[k]));
      if (d <= 12) continue;
      ++changed;
      central += c > empty.width / 3 && c < 2 * empty.width / 3;
      min_c = std::min(min_c, c);
      max_c = std::max(max_c, c);
      min_r = std::min(min_r, r);
      max_r = std::max(max_r, r);
    }
  }
  // a 1.8 m wide car at 20 m is ~11 px wide through a 90 deg lens 256 px wide (plus its shadow)
  EXPECT_GT(changed, 60);
  EXPECT_EQ(central, changed) << "the car changed pixels outside the central third";
  EXPECT_NEAR(0.5 * (min_c + max_c), empty.width / 2.0, 6.0);
  EXPECT_LT(max_c - min_c, 30);
  EXPECT_GT(0.5 * (min_r + max_r), empty.height * 0.4);  // below the horizon-ish middle: on the road
}

// A signal head's lamps show their colour to the approach they face and not to the side (the
// visor): the route's first signal seen from 20 m at angles off the heads' axis.
TEST(Camera, ALitLampIsSeenFromInFrontOfItsHeadAndNotFromTheSide) {
  const sim::WorldModel& m = GridModel();
  const map::RoadNetwork& net = *m.net;
  const map::JunctionEntry* first = nullptr;
  StateBeforeFirstSignal(m, 22.0, &first);
  ASSERT_NE(first, nullptr);
  const map::Lane& lane = net.lanes()[net.connections()[first->connection].from_lane];
  // only the links of the route's approach lit red; every other light off
  std::vector<LightState> off = AllLights(net, Light::kOff), red = off;
  for (auto& l : red) {
    for (const auto& c : net.connections()) {
      if (c.tl == l.id && net.lanes()[c.from_lane].edge == lane.edge) l.state[c.link_index] = Light::kRed;
    }
  }
  // the head over the route's lane, where the scene places it (beyond the junction, facing back)
  double heading = 0.0;
  const Vec2 end = lane.PointAt(lane.shape_s.back(), &heading);
  const Vec2 dir{std::cos(heading), std::sin(heading)};
  const Vec2 centre = net.junctions()[net.FindJunction(first->junction)].position;
  const Vec2 head = end + (std::clamp(2.0 * Dot(centre - end, dir), 8.0, 60.0) + 1.5) * dir;
  const auto red_pixels = [&](double off_axis_deg) {
    const double a = heading + kPi + off_axis_deg * kPi / 180.0;
    sim::WorldState s;
    const Vec2 cam = head + 20.0 * Vec2{std::cos(a), std::sin(a)};
    s.ego.pose = {cam.x, cam.y, a + kPi};
    Image dark, lit;
    s.lights = off;
    GridRenderer().RenderCamera(s, 0, &dark);
    s.lights = red;
    GridRenderer().RenderCamera(s, 0, &lit);
    int n = 0;
    for (size_t i = 0; i < lit.rgb.size(); i += 3) n += lit.rgb[i] - dark.rgb[i] > 60;
    return n;
  };
  EXPECT_GT(red_pixels(0.0), 0);
  EXPECT_GT(red_pixels(20.0), 0);
  EXPECT_GT(red_pixels(-20.0), 0);
  EXPECT_EQ(red_pixels(60.0), 0);
  EXPECT_EQ(red_pixels(-60.0), 0);
}

TEST(Camera, TheRigRendersEveryCameraAtItsSize) {
  RenderConfig rc;
  rc.cameras = ParseCameraRig("front,left,right,rear");
  rc.cameras[1].width_px = 128;
  rc.cameras[1].height_px = 96;
  Renderer renderer(GridModel(), rc);
  sim::WorldState s = StateBeforeFirstSignal(GridModel(), 30.0, nullptr);
  std::vector<Image> images;
  renderer.RenderCameras(s, &images);
  ASSERT_EQ(images.size(), 4u);
  EXPECT_EQ(images[1].width, 128);
  EXPECT_EQ(images[1].height, 96);
  // different mounts see different pictures
  for (size_t i = 1; i < images.size(); ++i) {
    if (images[i].rgb.size() == images[0].rgb.size()) {
      EXPECT_NE(images[i].rgb, images[0].rgb) << i;
    }
  }
  EXPECT_THROW(ParseCameraRig("front,fisheye"), InputError);
  EXPECT_THROW(NamedCamera(""), InputError);
}

TEST(Render, SameStateSamePixelsAcrossFramesAndRenderers) {
  sim::WorldState s = StateBeforeFirstSignal(GridModel(), 25.0, nullptr);
  s.actors.push_back(Car(1, s.ego.pose, {15.0, 0.0}, 0.0));
  s.lights = AllLights(*GridModel().net, Light::kRed);
  Renderer other(GridModel());
  Image a, b, c;
  BevImage ba, bb;
  GridRenderer().RenderCamera(s, 0, &a);
  GridRenderer().RenderCamera(s, 0, &b);
  other.RenderCamera(s, 0, &c);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.rgb, c.rgb);
  GridRenderer().RenderBev(s, &ba);
  other.RenderBev(s, &bb);
  EXPECT_EQ(ba.data, bb.data);
}

TEST(Conditions, EveryRouteConditionRendersAndLooksItsPart) {
  sim::WorldState s = StateBeforeFirstSignal(GridModel(), 40.0, nullptr);
  s.actors.push_back(Car(1, s.ego.pose, {15.0, 0.0}, 0.0));
  s.lights = AllLights(*GridModel().net, Light::kRed);
  Renderer renderer(GridModel());
  std::map<std::string, Image> images;
  for (const char* name : sim::kConditions) {
    EXPECT_EQ(FindCondition(name).name, name);
    renderer.SetCondition(name);
    renderer.RenderCamera(s, 0, &images[name]);
  }
  EXPECT_EQ(Conditions().size(), std::size(sim::kConditions));
  EXPECT_THROW(FindCondition("blizzard"), InputError);
  EXPECT_THROW(renderer.SetCondition("blizzard"), InputError);
  // every pair of conditions looks different
  for (const auto& [a, ia] : images) {
    for (const auto& [b, ib] : images) {
      if (a < b) {
        EXPECT_TRUE(ia.rgb != ib.rgb) << a << " and " << b << " look the same";
      }
    }
  }
  // night is dark, fog is flat (little contrast), rain is darker than noon
  const double noon = MeanBrightness(images["clear_noon"]);
  EXPECT_LT(MeanBrightness(images["night"]), 0.35 * noon);
  // contrast of the upper half (the distance: buildings, signals, sky)
  const auto contrast = [](const Image& im) {
    const size_t n = im.rgb.size() / 2;
    double mean = 0.0, v = 0.0;
    for (size_t i = 0; i < n; ++i) mean += im.rgb[i];
    mean /= n;
    for (size_t i = 0; i < n; ++i) v += (im.rgb[i] - mean) * (im.rgb[i] - mean);
    return std::sqrt(v / n);
  };
  EXPECT_LT(contrast(images["fog"]), 0.6 * contrast(images["clear_noon"]));
  EXPECT_LT(MeanBrightness(images["rain"]), noon);
  // the route's condition is the default
  sim::RouteSpec r = Route("grid", "W1A1", "D1E1");
  r.condition = "night";
  const sim::WorldModel night_model = sim::BuildWorldModel(r, Net("grid"));
  Renderer night(night_model);
  EXPECT_EQ(night.condition().name, "night");
}

TEST(Scene, IsTheSameForTheSameMapAndHasItsParts) {
  const auto a = GridRenderer().stats();
  Renderer again(GridModel());
  const auto b = again.stats();
  EXPECT_EQ(a.camera_triangles, b.camera_triangles);
  EXPECT_EQ(a.buildings, b.buildings);
  EXPECT_GT(a.buildings, 50u);              // the grid's blocks fill with buildings
  EXPECT_EQ(a.light_heads, 16u * 4u * 3u);  // 16 signals x 4 approaches x 3 car lanes
  EXPECT_GT(a.light_bars, a.light_heads);   // a lane with several links has several bars
  // the highway's signals: its 4 ramp terminals, each with 3 one-lane approaches (2 crossroad, 1 ramp)
  const sim::WorldModel hw = sim::BuildWorldModel(Route("highway", "ASfAS", "EB2"), Net("highway"));
  EXPECT_EQ(Renderer(hw).stats().light_heads, 4u * 3u);
}

// ------------------------------------------------------------- golden images

// the fixed scene: 22 m before the first signal, traffic around, lights red and green
sim::WorldState GoldenState() {
  sim::WorldState s = StateBeforeFirstSignal(GridModel(), 22.0, nullptr);
  const Pose2 e = s.ego.pose;
  s.time_s = 12.5;
  // the ego is in the rightmost of three lanes (a left-turn bay opens on the left);
  // the other carriageway's lanes are 9.6 and 12.8 m to its left, the sidewalk 2.6 m right
  s.actors.push_back(Car(1, e, {11.0, 0.0}, 0.0));
  s.actors.push_back(Car(2, e, {7.0, 3.2}, 0.0));
  s.actors.push_back(Car(3, e, {30.0, 9.6}, kPi));                   // oncoming
  s.actors.push_back(Car(4, e, {40.0, -14.0}, kPi / 2, 11.0, 2.5));  // a bus on the cross street
  Actor ped;
  ped.handle = 5;
  ped.kind = ActorKind::kPedestrian;
  const Vec2 p = e.ToWorld({14.0, -2.7});
  ped.pose = {p.x, p.y, e.yaw_rad + kPi / 2};
  ped.length_m = 0.3;
  ped.width_m = 0.5;
  s.actors.push_back(ped);
  s.lights = AllLights(*GridModel().net, Light::kRed);
  for (auto& l : s.lights) {
    for (size_t i = 0; i < l.state.size(); ++i) l.state[i] = i % 3 == 0 ? Light::kGreenPriority : i % 3 == 1 ? Light::kRed : Light::kAmber;
  }
  return s;
}

// compares with the stored golden (or writes it): a pixel differs if a channel
// is off by more than `tolerance`; at most `max_fraction` of them may
void ExpectGolden(const Image& image, const std::string& name, int tolerance = 24,
                  double max_fraction = 0.01) {
  const std::string path = roadschool::testing::Source("tests/render/golden/" + name + ".png");
  if (const char* update = std::getenv("ROADSCHOOL_UPDATE_GOLDEN"); update && *update == '1') {
    io::WritePng(path, image);
    GTEST_SKIP() << "wrote " << path;
  }
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " is missing: run with ROADSCHOOL_UPDATE_GOLDEN=1";
  const Image golden = io::ReadImage(path);
  ASSERT_EQ(golden.width, image.width);
  ASSERT_EQ(golden.height, image.height);
  int differ = 0;
  for (size_t i = 0; i < image.rgb.size(); i += 3) {
    int d = 0;
    for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(image.rgb[i + k] - golden.rgb[i + k]));
    differ += d > tolerance;
  }
  const double fraction = static_cast<double>(differ) / (image.width * image.height);
  EXPECT_LE(fraction, max_fraction)
      << name << ": " << differ << " pixels differ by more than " << tolerance
      << " (regenerate with ROADSCHOOL_UPDATE_GOLDEN=1 if the change is intended)";
}

TEST(Golden, Bev) {
  BevImage bev;
  GridRenderer().RenderBev(GoldenState(), &bev);
  Image rgb;
  BevToRgb(bev, &rgb);
  ExpectGolden(rgb, "bev");
}

TEST(Golden, FrontCameraAtNoon) {
  Renderer renderer(GridModel(), RenderConfig{});
  renderer.SetCondition("clear_noon");
  Image im;
  renderer.RenderCamera(GoldenState(), 0, &im);
  ExpectGolden(im, "front_clear_noon");
}

TEST(Golden, FrontCameraAtNight) {
  Renderer renderer(GridModel(), RenderConfig{});
  renderer.SetCondition("night");
  Image im;
  renderer.RenderCamera(GoldenState(), 0, &im);
  ExpectGolden(im, "front_night");
}

TEST(Golden, RightCameraInRain) {
  RenderConfig rc;
  rc.cameras = {NamedCamera("right")};
  rc.condition = "rain";
  Renderer renderer(GridModel(), rc);
  Image im;
  renderer.RenderCamera(GoldenState(), 0, &im);
  ExpectGolden(im, "right_rain");
}

}  // namespace
}  // namespace roadschool::render
