// roadschool collect: teacher demonstrations, one HDF5 file per episode plus a
// manifest (docs/datasets.md).

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "roadschool/agents/builtin.h"
#include "roadschool/core/process.h"
#include "roadschool/core/timer.h"
#include "roadschool/io/suite.h"
#include "roadschool/learn/dataset.h"
#include "roadschool/render/bev.h"
#include "roadschool/render/renderer.h"
#include "verbs.h"

namespace roadschool::cli {
namespace {

namespace fs = std::filesystem;

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// the state of the next light of the route within 50 m: 0 none, 1 red, 2 amber, 3 green
int8_t LightAhead(const sim::WorldModel& m, const sim::WorldState& s) {
  const double front = s.route_s_m + 0.5 * m.vehicle.length_m;
  for (const map::JunctionEntry& j : m.path.junctions()) {
    if (j.control != map::Control::kTrafficLight || j.s_m < front - 0.5) continue;
    if (j.s_m - front > 50.0) return 0;
    const char c = sim::LinkState(s.lights, j.tl, j.link_index);
    return c == 'r' || c == 'u' ? 1 : (c == 'y' || c == 'Y') ? 2 : (c == 'g' || c == 'G') ? 3 : 0;
  }
  return 0;
}

// renders what the teacher sees, lets it act, and records the pair
class Recorder : public sim::Driver {
 public:
  Recorder(const sim::WorldModel& model, learn::EpisodeWriter* writer)
      : model_(model), renderer_(model), driver_(&teacher_, model), writer_(writer) {}
  vehicle::Controls Act(const sim::WorldModel& model, const sim::WorldState& s) override {
    renderer_.RenderCamera(s, 0, &camera_);
    renderer_.RenderBev(s, &bev_);
    const vehicle::Controls c = driver_.Act(model, s);
    const agents::Measurements& m = driver_.last_measurements();
    learn::Sample x;
    x.camera = camera_.rgb.data();
    x.bev = bev_.data.data();
    x.speed_mps = static_cast<float>(m.speed_mps);
    x.command = static_cast<int8_t>(m.command);
    x.target_point[0] = static_cast<float>(m.target_point.x);
    x.target_point[1] = static_cast<float>(m.target_point.y);
    x.light_ahead = LightAhead(model_, s);
    x.controls[0] = static_cast<float>(c.steer);
    x.controls[1] = static_cast<float>(c.throttle);
    x.controls[2] = static_cast<float>(c.brake);
    waypoints_.clear();
    for (const Vec2& w : teacher_.waypoints()) waypoints_.push_back(static_cast<float>(w.x)), waypoints_.push_back(static_cast<float>(w.y));
    waypoints_.resize(16, 0.0f);
    x.waypoints = waypoints_.data();
    x.reason = static_cast<int8_t>(teacher_.reason_code());
    writer_->Append(x);
    return c;
  }
  const render::Image& camera() const { return camera_; }
  const render::BevImage& bev() const { return bev_; }
  render::Renderer& renderer() { return renderer_; }

 private:
  const sim::WorldModel& model_;
  render::Renderer renderer_;
  agents::TeacherAgent teacher_;
  agents::AgentDriver driver_;
  learn::EpisodeWriter* writer_;
  render::Image camera_;
  render::BevImage bev_;
  std::vector<float> waypoints_;
};

struct EpisodeResult {
  int64_t frames = 0;
  std::string end;
};

// one route's episode into DIR/ROUTE_rep0.h5
EpisodeResult CollectEpisode(const io::Suite& suite, const sim::RouteSpec& route, const std::string& out,
                             const std::string& agent, int64_t max_steps) {
  const sim::WorldModel model = sim::BuildWorldModel(route, suite.NetworkOf(route));
  learn::EpisodeMeta meta;
  meta.suite = suite.name;
  meta.route = route.id;
  meta.map = route.map;
  meta.condition = route.condition;
  meta.agent = agent;
  meta.seed = route.seed;
  meta.dt_s = model.dt_s;
  // the sizes are the renderer's defaults (the Recorder renders with them)
  const render::RenderConfig views;
  meta.camera_width = views.cameras.front().width_px, meta.camera_height = views.cameras.front().height_px;
  meta.bev_channels = render::kBevChannelCount;
  meta.bev_height = views.bev.height_px, meta.bev_width = views.bev.width_px;
  meta.config_json = "{\"suite_file\": " + Quote(suite.file) + ", \"agent\": " + Quote(agent) +
                     ", \"max_steps\": " + std::to_string(max_steps) + "}";
  learn::EpisodeWriter writer((fs::path(out) / (route.id + "_rep0.h5")).string(), meta);
  Recorder rec(model, &writer);
  sim::Simulation sim(model);
  sim.Run(rec, max_steps);
  writer.Close();
  return {writer.steps(), sim::EndReasonName(sim.state().end)};
}

}  // namespace

Verb AddCollect(CLI::App& app) {
  struct Args {
    std::string suite, agent = "teacher", out, route;
    int64_t max_steps = 0;
    int jobs = 1;
  };
  auto a = std::make_shared<Args>();
  Verb v;
  v.command = app.add_subcommand("collect", "record teacher demonstrations: HDF5 episodes and a manifest");
  v.command->add_option("--suite", a->suite, "suite file, e.g. scenarios/train.yaml")->required();
  v.command->add_option("--agent", a->agent, "the demonstrator (teacher)")->capture_default_str();
  v.command->add_option("--out", a->out, "dataset folder, e.g. data/train")->required();
  v.command->add_option("--max-steps", a->max_steps, "at most this many steps a route (0: to its end)");
  v.command->add_option("--jobs", a->jobs, "worker processes at once (one route each)")->capture_default_str();
  v.command->add_option("--route", a->route, "")->group("");  // a worker's one route (collect runs it)
  v.run = [a] {
    if (a->agent != "teacher") throw InputError("collect: --agent must be teacher (the only agent that gives labels)");
    if (a->jobs < 1 || a->jobs > 256) throw InputError("collect: --jobs must be in [1, 256]");
    const io::Suite suite = io::LoadSuite(DataFile(a->suite));
    if (!a->route.empty()) {
      // worker: one episode, and a note of it for the manifest
      const sim::RouteSpec* route = suite.FindRoute(a->route);
      if (!route) throw InputError(suite.file + ": no route '" + a->route + "'");
      const EpisodeResult r = CollectEpisode(suite, *route, a->out, a->agent, a->max_steps);
      const fs::path note = fs::path(a->out) / (a->route + "_rep0.done");
      std::ofstream(note.string() + ".tmp") << r.frames << " " << r.end << "\n";
      fs::rename(note.string() + ".tmp", note);
      return 0;
    }
    if (fs::exists(fs::path(a->out) / "manifest.json")) {
      throw InputError(a->out + ": holds a dataset already; choose another --out");
    }
    fs::create_directories(a->out);
    // workers: one process a route (libsumo holds one simulation per process)
    const std::string exe = fs::canonical("/proc/self/exe").string();
    setenv("OPENBLAS_NUM_THREADS", "1", 1);
    setenv("LP_NUM_THREADS", "0", 1);
    Timer clock;
    size_t next = 0, done = 0;
    std::vector<std::pair<pid_t, size_t>> running;
    while (next < suite.routes.size() || !running.empty()) {
      while (next < suite.routes.size() && static_cast<int>(running.size()) < a->jobs) {
        std::vector<std::string> args = {exe, "collect", "--suite", suite.file, "--out", a->out, "--agent", a->agent,
                                         "--max-steps", std::to_string(a->max_steps), "--route",
                                         suite.routes[next].id};
        const pid_t pid = SpawnProcess(args);
        if (pid < 0) throw InputError(exe + ": cannot start a collect worker");
        running.push_back({pid, next++});
      }
      int status = 0;
      const pid_t pid = wait(&status);
      auto it = std::find_if(running.begin(), running.end(), [&](const auto& r) { return r.first == pid; });
      if (it == running.end()) continue;
      const std::string& id = suite.routes[it->second].id;
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        throw InputError("collect: the worker for route '" + id + "' failed (status " + std::to_string(status) + ")");
      }
      running.erase(it);
      ++done;
      const double per = clock.Seconds() / done;
      std::fprintf(stderr, "[%zu/%zu] %-28s ETA %.0f s\n", done, suite.routes.size(), id.c_str(),
                   per * static_cast<double>(suite.routes.size() - done) / a->jobs);
    }
    // the manifest, from the workers' notes, in suite order
    std::ostringstream episodes;
    int64_t frames = 0;
    for (size_t i = 0; i < suite.routes.size(); ++i) {
      const std::string& id = suite.routes[i].id;
      const fs::path note = fs::path(a->out) / (id + "_rep0.done");
      std::ifstream in(note);
      int64_t n = 0;
      std::string end;
      in >> n;
      std::getline(in >> std::ws, end);
      fs::remove(note);
      frames += n;
      episodes << (i ? ",\n    " : "") << "{\"file\": " << Quote(id + "_rep0.h5") << ", \"route\": " << Quote(id)
               << ", \"frames\": " << n << ", \"end\": " << Quote(end) << "}";
    }
    const std::string manifest = "{\n  \"format\": \"roadschool dataset 1\",\n  \"suite\": " + Quote(suite.name) +
                                 ",\n  \"suite_file\": " + Quote(suite.file) + ",\n  \"agent\": " + Quote(a->agent) +
                                 ",\n  \"episodes_count\": " + std::to_string(suite.routes.size()) +
                                 ",\n  \"frames\": " + std::to_string(frames) + ",\n  \"episodes\": [\n    " +
                                 episodes.str() + "\n  ]\n}\n";
    const std::string tmp = (fs::path(a->out) / "manifest.json.tmp").string();
    std::ofstream(tmp) << manifest;
    fs::rename(tmp, fs::path(a->out) / "manifest.json");
    std::printf("collect: %s: %zu episodes, %lld frames (%.1f s, %d worker%s)\n", a->out.c_str(),
                suite.routes.size(), static_cast<long long>(frames), clock.Seconds(), a->jobs,
                a->jobs == 1 ? "" : "s");
    return 0;
  };
  return v;
}

}  // namespace roadschool::cli
