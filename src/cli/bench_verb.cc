// roadschool bench: throughput figures (docs/bench.md).

#include <filesystem>
#include <iostream>
#include <memory>

#include "roadschool/bench/bench.h"
#include "verbs.h"

namespace roadschool::cli {

Verb AddBench(CLI::App& app) {
  auto options = std::make_shared<bench::BenchOptions>();
  auto json = std::make_shared<bool>(false);
  options->suite_file = "scenarios/bench.yaml";
  Verb v;
  v.command = app.add_subcommand("bench", "measure throughput (co-simulation vs bare SUMO)");
  v.command->add_option("--suite", options->suite_file, "bench suite")->capture_default_str();
  v.command->add_option("--steps", options->steps, "timed steps per figure")->capture_default_str();
  v.command->add_flag("--json", *json, "print one JSON object on stdout (progress goes to stderr)");
  v.run = [options, json] {
    options->suite_file = DataFile(options->suite_file);
    options->exe = std::filesystem::canonical("/proc/self/exe").string();
    const std::string out = bench::RunBench(*options, *json ? std::cerr : std::cout);
    if (*json) std::cout << out << "\n";
    return 0;
  };
  return v;
}

}  // namespace roadschool::cli
