// roadschool: the command line. Each verb is a thin function over the library.

#include <iostream>
#include <vector>

#include "roadschool/core/types.h"
#include "verbs.h"

int main(int argc, char** argv) {
  using namespace roadschool;
  CLI::App app{"roadschool: a closed-loop driving benchmark for imitation learning (SUMO x Box2D)"};
  app.set_version_flag("--version", ROADSCHOOL_VERSION);
  app.require_subcommand(1);
  const std::vector<cli::Verb> verbs = {cli::AddMaps(app),       cli::AddSuites(app),
                                        cli::AddDrive(app),      cli::AddEval(app),
                                        cli::AddMerge(app),      cli::AddLeaderboard(app),
                                        cli::AddBench(app),      cli::AddEvalWorker(app),
                                        cli::AddSnapshot(app),   cli::AddRender(app),
                                        cli::AddCollect(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    for (const cli::Verb& v : verbs) {
      if (v.command->parsed()) return v.run();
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
