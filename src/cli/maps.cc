// roadschool maps, roadschool suites

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "roadschool/io/suite.h"
#include "roadschool/sim/world.h"
#include "verbs.h"

namespace roadschool::cli {
namespace fs = std::filesystem;

Verb AddMaps(CLI::App& app) {
  Verb v;
  v.command = app.add_subcommand("maps", "list the built maps");
  v.run = [] {
    const auto names = io::ListMaps();
    if (names.empty()) throw InputError("no maps in " + io::MapsDir() + "; build them with make");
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
  };
  return v;
}

Verb AddSuites(CLI::App& app) {
  Verb v;
  v.command = app.add_subcommand("suites", "list and validate suites (default: scenarios/*.yaml)");
  auto files = std::make_shared<std::vector<std::string>>();
  auto events = std::make_shared<bool>(false);
  auto all_errors = std::make_shared<bool>(false);
  v.command->add_option("files", *files, "suite files");
  v.command->add_flag("--all-errors", *all_errors,
                      "check every route and print the error of each that fails (exit 2 if any), not only the first");
  v.command->add_flag("--events", *events, "list the scenario event types a suite may give (docs/suites.md)");
  v.run = [files, events, all_errors] {
    if (*events) {
      for (const sim::ScenarioType& t : sim::ScenarioTypes()) {
        std::printf("%-31s %s%s%s\n", t.name, t.summary, *t.keys ? "; keys: " : "", t.keys);
      }
      return 0;
    }
    if (files->empty()) {
      std::error_code ec;
      for (const auto& entry : fs::directory_iterator(DataFile("scenarios"), ec)) {
        if (entry.path().extension() == ".yaml") files->push_back(entry.path().string());
      }
      std::sort(files->begin(), files->end());
    }
    std::vector<std::string> errors;
    for (const auto& file : *files) {
      const io::Suite suite = io::LoadSuite(DataFile(file), *all_errors ? &errors : nullptr);
      io::PrintWarnings(suite);
      std::printf("%s (%s): %zu routes%s%s\n", suite.name.c_str(), suite.file.c_str(), suite.routes.size(),
                  suite.description.empty() ? "" : " - ", suite.description.c_str());
      for (const auto& r : suite.routes) {
        const sim::WorldModel m = sim::BuildWorldModel(r, suite.NetworkOf(r));
        std::printf(
            "  %-27s %-17s %7.0f m %4zu junctions  traffic %-7s (%d)  pedestrians %-7s (%d)  %-13s seed %llu\n",
            r.id.c_str(), r.map.c_str(), m.path.length_m(), m.path.junctions().size(), r.traffic.c_str(),
            m.traffic.vehicles, r.pedestrians.c_str(), m.traffic.pedestrians, r.condition.c_str(),
            static_cast<unsigned long long>(r.seed));
        for (const sim::PlannedEvent& e : m.events) {
          std::printf("    event %-31s at %6.1f m, %s\n", e.spec.type.c_str(), e.at_m,
                      e.trigger_time_s >= 0 ? ("at t = " + std::to_string(e.trigger_time_s) + " s").c_str()
                                            : ("triggered at " + std::to_string(static_cast<int>(e.trigger_m)) + " m").c_str());
        }
      }
    }
    for (const std::string& e : errors) std::fprintf(stderr, "roadschool: %s\n", e.c_str());
    return errors.empty() ? 0 : 2;
  };
  return v;
}

}  // namespace roadschool::cli
