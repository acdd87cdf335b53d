#pragma once
// The roadschool verbs. Each verb's file adds its subcommand and options to
// the app and returns what runs it; main() runs the one the user chose.

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace roadschool::cli {

struct Verb {
  CLI::App* command = nullptr;
  std::function<int()> run;  // returns the exit code; InputError means exit 2
};

/// Shipped data (suites) resolves from the working folder, then from the source tree.
std::string DataFile(const std::string& path);

Verb AddMaps(CLI::App& app);     // maps.cc
Verb AddSuites(CLI::App& app);   // maps.cc
Verb AddDrive(CLI::App& app);    // drive.cc
Verb AddBench(CLI::App& app);    // bench_verb.cc
Verb AddSnapshot(CLI::App& app); // snapshot.cc
Verb AddEval(CLI::App& app);         // eval_verbs.cc
Verb AddEvalWorker(CLI::App& app);   // eval_verbs.cc
Verb AddMerge(CLI::App& app);        // eval_verbs.cc
Verb AddLeaderboard(CLI::App& app);  // eval_verbs.cc
Verb AddRender(CLI::App& app);       // render_log.cc
Verb AddCollect(CLI::App& app);      // collect.cc

}  // namespace roadschool::cli
