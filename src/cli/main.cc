// roadschool: the command line. Each verb is a thin function over the library.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "bench.h"
#include "roadschool/agents/builtin.h"
#include "roadschool/core/timer.h"
#include "roadschool/io/suite.h"
#include "roadschool/sim/world.h"

namespace fs = std::filesystem;
using namespace roadschool;

namespace {

// shipped data (suites) resolves from the working folder, then from the source tree
std::string DataFile(const std::string& path) {
  std::error_code ec;
  if (fs::exists(path, ec) || fs::path(path).is_absolute()) return path;
  const fs::path shipped = fs::path(ROADSCHOOL_SOURCE_DIR) / path;
  return fs::exists(shipped, ec) ? shipped.string() : path;
}

int Maps() {
  const auto names = io::ListMaps();
  if (names.empty()) {
    std::cerr << "roadschool: no maps in " << io::MapsDir() << "; build them with make\n";
    return 2;
  }
  std::printf("%-12s %7s %9s %6s %12s %12s  %s\n", "map", "edges", "junctions", "lights", "car lanes km",
              "sidewalk km", "file");
  for (const auto& name : names) {
    const std::string file = io::ResolveMap(name, ".");
    const auto net = map::RoadNetwork::Load(file);
    int edges = 0, lights = 0, junctions = 0;
    for (const auto& e : net.edges()) edges += e.function == map::EdgeFunction::kNormal;
    for (const auto& j : net.junctions()) {
      if (j.type == "internal" || j.type == "dead_end") continue;
      ++junctions;
      lights += j.type.rfind("traffic_light", 0) == 0;
    }
    std::printf("%-12s %7d %9d %6d %12.1f %12.1f  %s\n", name.c_str(), edges, junctions, lights,
                net.CarLaneLength_m() / 1000.0, net.SidewalkLength_m() / 1000.0, file.c_str());
  }
  return 0;
}

int Suites(std::vector<std::string> files) {
  if (files.empty()) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(DataFile("scenarios"), ec)) {
      if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
    }
    std::sort(files.begin(), files.end());
  }
  for (const auto& file : files) {
    const io::Suite suite = io::LoadSuite(DataFile(file));
    std::printf("%s (%s): %zu routes%s%s\n", suite.name.c_str(), suite.file.c_str(), suite.routes.size(),
                suite.description.empty() ? "" : " - ", suite.description.c_str());
    for (const auto& r : suite.routes) {
      const sim::WorldModel m = sim::BuildWorldModel(r, suite.NetworkOf(r));
      std::printf("  %-24s %-11s %7.0f m %4zu junctions  traffic %-7s (%d)  pedestrians %-7s (%d)  %-13s seed %llu\n",
                  r.id.c_str(), r.map.c_str(), m.path.length_m(), m.path.junctions().size(),
                  r.traffic.c_str(), m.traffic.vehicles, r.pedestrians.c_str(), m.traffic.pedestrians,
                  r.condition.c_str(), static_cast<unsigned long long>(r.seed));
    }
  }
  return 0;
}

int Drive(const std::string& suite_file, const std::string& route_id, const std::string& agent,
          int64_t max_steps, bool quiet) {
  const io::Suite suite = io::LoadSuite(DataFile(suite_file));
  const sim::RouteSpec* route = suite.FindRoute(route_id);
  if (!route) {
    std::string ids;
    for (const auto& r : suite.routes) ids += (ids.empty() ? "" : ", ") + r.id;
    throw InputError(suite.file + ": no route '" + route_id + "' (routes: " + ids + ")");
  }
  auto driver = agents::MakeDriver(agent);
  const sim::WorldModel model = sim::BuildWorldModel(*route, suite.NetworkOf(*route));
  sim::Simulation sim(model);
  Timer timer;
  sim.Run(*driver, max_steps);
  const double wall_s = timer.Seconds();
  const sim::WorldState& s = sim.state();
  if (quiet) return 0;
  const char* why = sim.done() ? sim::EndReasonName(s.end) : "step limit";
  std::printf("%s: %s - drove %.1f m in %.1f s, %d collision%s, route %.1f m (%.1f%% done); "
              "%lld steps in %.2f s (%.0f steps/s)\n",
              route->id.c_str(), why, s.distance_m, s.time_s, s.collisions, s.collisions == 1 ? "" : "s",
              model.path.length_m(), 100.0 * std::min(1.0, s.progress_m / model.path.length_m()),
              static_cast<long long>(s.step), wall_s, s.step / std::max(wall_s, 1e-9));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"roadschool: a closed-loop driving benchmark for imitation learning (SUMO x Box2D)"};
  app.set_version_flag("--version", ROADSCHOOL_VERSION);
  app.require_subcommand(1);

  app.add_subcommand("maps", "list the built maps");

  auto* suites = app.add_subcommand("suites", "list and validate suites (default: scenarios/*.yaml)");
  std::vector<std::string> suite_files;
  suites->add_option("files", suite_files, "suite files");

  auto* drive = app.add_subcommand("drive", "run one route with one agent and print a summary");
  std::string suite_file, route_id, agent = "idle";
  int64_t max_steps = 0;
  bool quiet = false;
  drive->add_option("--suite", suite_file, "suite file, e.g. scenarios/smoke.yaml")->required();
  drive->add_option("--route", route_id, "route id in the suite")->required();
  drive->add_option("--agent", agent, "idle | scripted:STEER,THROTTLE,BRAKE@SECONDS;...")
      ->capture_default_str();
  drive->add_option("--max-steps", max_steps, "stop after this many steps (0: run to the end)");
  drive->add_flag("--quiet", quiet, "print nothing");

  auto* bench = app.add_subcommand("bench", "measure throughput (co-simulation vs bare SUMO)");
  tools::BenchOptions bench_options;
  bool json = false;
  bench_options.suite_file = "scenarios/bench.yaml";
  bench->add_option("--suite", bench_options.suite_file, "bench suite")->capture_default_str();
  bench->add_option("--steps", bench_options.steps, "timed steps per figure")->capture_default_str();
  bench->add_flag("--json", json, "print one JSON object on stdout (progress goes to stderr)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    if (app.got_subcommand("maps")) return Maps();
    if (app.got_subcommand("suites")) return Suites(suite_files);
    if (app.got_subcommand("drive")) return Drive(suite_file, route_id, agent, max_steps, quiet);
    if (app.got_subcommand("bench")) {
      bench_options.suite_file = DataFile(bench_options.suite_file);
      bench_options.exe = fs::canonical("/proc/self/exe").string();
      const std::string out = tools::RunBench(bench_options, json ? std::cerr : std::cout);
      if (json) std::cout << out << "\n";
      return 0;
    }
  } catch (const InputError& e) {
    std::cerr << "roadschool: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "roadschool: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
