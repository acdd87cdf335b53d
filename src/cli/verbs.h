#pragma once
// The roadschool verbs. Each verb's file adds its subcommand and options to
// the app and returns what runs it; main() runs the one the user chose.

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

#include "roadschool/io/suite.h"
#include "roadschool/learn/student.h"

namespace roadschool::cli {

struct Verb {
  CLI::App* command = nullptr;
  std::function<int()> run;  // returns the exit code; InputError means exit 2
};

using io::DataFile;

/// --shard i/N into its index and count (eval_verbs.cc); "" leaves them; InputError otherwise.
void ParseShard(const std::string& text, int* index, int* count);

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
Verb AddTrain(CLI::App& app);        // train.cc
Verb AddDagger(CLI::App& app);       // dagger.cc
Verb AddImportCarlaRoutes(CLI::App& app);  // carla.cc
Verb AddEvalOpenLoop(CLI::App& app); // train.cc
Verb AddGail(CLI::App& app);         // gail.cc
Verb AddGailWorker(CLI::App& app);   // gail.cc

/// PATH without its extension + suffix (train.cc): OUT.pt -> OUT.csv beside it.
std::string Replace(const std::string& path, const std::string& suffix);

// train.cc: the training options every training verb shares, and a training
// run that prints progress with an ETA and writes OUT, its CSV log and loss curve
void AddTrainOptions(CLI::App* command, learn::TrainOptions* options);
/// After parsing: refuses an option of another method than --method's (InputError naming it) and
/// sets the method's defaults of the options not given.
void ResolveMethod(const CLI::App* command, learn::TrainOptions* options);
learn::TrainResult TrainWithReport(const learn::TrainOptions& options);

}  // namespace roadschool::cli
