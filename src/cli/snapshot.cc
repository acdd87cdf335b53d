// roadschool snapshot: pictures of what a route's agent sees at given steps
// (BEV, cameras), and a mosaic of every visual condition.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "roadschool/agents/builtin.h"
#include "roadschool/io/image.h"
#include "roadschool/io/suite.h"
#include "roadschool/render/renderer.h"
#include "roadschool/sim/world.h"
#include "verbs.h"

namespace roadschool::cli {

namespace {
namespace fs = std::filesystem;

struct SnapshotOptions {
  std::string suite_file, route_id, agent = "idle", steps = "0", views = "bev,camera", out_dir;
  std::string cameras = "front", condition, mosaic;
};

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  for (std::string& item : SplitCommas(text)) {
    if (!item.empty()) out.push_back(std::move(item));
  }
  return out;
}

int Snapshot(const SnapshotOptions& o) {
  const io::Suite suite = io::LoadSuite(DataFile(o.suite_file));
  const sim::RouteSpec* route = suite.FindRoute(o.route_id);
  if (!route) throw InputError(suite.file + ": no route '" + o.route_id + "'");
  std::vector<int64_t> steps;
  for (const auto& s : SplitList(o.steps)) {
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (!end || *end || v < 0)
      throw InputError("--steps: '" + s + "' is not a step number >= 0 (e.g. 0,50,100)");
    steps.push_back(v);
  }
  if (steps.empty()) throw InputError("--steps: give at least one step, e.g. 0,50,100");
  std::sort(steps.begin(), steps.end());
  bool bev = false, camera = false, tensor = false;
  for (const auto& v : SplitList(o.views)) {
    if (v == "bev") {
      bev = true;
    } else if (v == "camera") {
      camera = true;
    } else if (v == "bev_tensor") {
      tensor = true;
    } else {
      throw InputError("--views: unknown view '" + v + "' (bev, camera, bev_tensor)");
    }
  }
  render::RenderConfig rc;
  rc.cameras = render::ParseCameraRig(o.cameras);
  rc.condition = o.condition;
  if (!o.condition.empty()) render::FindCondition(o.condition);  // InputError before SUMO starts
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (!fs::is_directory(o.out_dir, ec)) throw InputError("--out: cannot create the folder " + o.out_dir);

  auto agent = agents::MakeAgent(o.agent);
  const sim::WorldModel model = sim::BuildWorldModel(*route, suite.NetworkOf(*route));
  agents::AgentDriver driver(agent.get(), model);
  sim::Simulation sim(model);
  render::Renderer renderer(model, rc);
  render::BevImage bev_image;
  render::Image bev_rgb;
  std::vector<render::Image> cams;
  int written = 0;
  for (int64_t target : steps) {
    while (sim.state().step < target && !sim.done()) sim.Step(driver);
    if (sim.state().step < target) {
      std::printf("the episode ended (%s) at step %lld, before step %lld\n",
                  sim::EndReasonName(sim.state().end), static_cast<long long>(sim.state().step),
                  static_cast<long long>(target));
      break;
    }
    char stem[64];
    std::snprintf(stem, sizeof stem, "%s_%05lld", route->id.c_str(), static_cast<long long>(target));
    const fs::path base = fs::path(o.out_dir) / stem;
    if (bev || tensor || !o.mosaic.empty()) renderer.RenderBev(sim.state(), &bev_image);
    if (bev) {
      render::BevToRgb(bev_image, &bev_rgb);
      io::WritePng(base.string() + "_bev.png", bev_rgb);
      ++written;
    }
    if (tensor) {
      io::WriteNpy(base.string() + "_bev.npy", bev_image.data,
                   {bev_image.channels, bev_image.height, bev_image.width});
      ++written;
    }
    if (camera) {
      renderer.RenderCameras(sim.state(), &cams);
      for (size_t i = 0; i < cams.size(); ++i) {
        io::WritePng(base.string() + "_" + rc.cameras[i].name + ".png", cams[i]);
        ++written;
      }
    }
  }
  if (!o.mosaic.empty()) {
    // every condition at the last step reached: camera and BEV side by side
    render::BevToRgb(bev_image, &bev_rgb);
    std::vector<render::Image> pairs;
    std::vector<std::string> labels;
    render::Image cam;
    for (const auto& c : render::Conditions()) {
      renderer.SetCondition(c.name);
      renderer.RenderCamera(sim.state(), 0, &cam);
      pairs.push_back(io::SideBySide({cam, bev_rgb}, 180));
      labels.push_back(c.name);
    }
    io::WritePng(o.mosaic, io::Mosaic(pairs, labels, 2));
    ++written;
  }
  std::printf("%s: %d file%s in %s%s%s\n", route->id.c_str(), written, written == 1 ? "" : "s",
              o.out_dir.c_str(), o.mosaic.empty() ? "" : ", mosaic ", o.mosaic.c_str());
  return 0;
}

}  // namespace

Verb AddSnapshot(CLI::App& app) {
  auto o = std::make_shared<SnapshotOptions>();
  Verb v;
  v.command = app.add_subcommand("snapshot", "write the BEV and camera pictures of a route at given steps");
  v.command->add_option("--suite", o->suite_file, "suite file, e.g. scenarios/smoke.yaml")->required();
  v.command->add_option("--route", o->route_id, "route id in the suite")->required();
  v.command->add_option("--steps", o->steps, "comma-separated step numbers (0: the start)")
      ->capture_default_str();
  v.command->add_option("--views", o->views, "bev, camera, bev_tensor (a [C,H,W] .npy)")
      ->capture_default_str();
  std::string rig;
  for (const std::string& name : render::CameraNames()) rig += (rig.empty() ? "" : ", ") + name;
  v.command->add_option("--cameras", o->cameras, "camera rig: " + rig)->capture_default_str();
  v.command->add_option("--condition", o->condition, "visual condition (default: the route's)");
  v.command->add_option("--agent", o->agent, "idle | scripted:STEER,THROTTLE,BRAKE@SECONDS;...")
      ->capture_default_str();
  v.command->add_option("--mosaic", o->mosaic, "also write a PNG of every condition at the last step");
  v.command->add_option("--out", o->out_dir, "output folder")->required();
  v.run = [o] { return Snapshot(*o); };
  return v;
}

}  // namespace roadschool::cli
