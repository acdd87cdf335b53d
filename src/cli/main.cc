// roadschool: the command line. Each verb is a thin function over the library.

#include <iostream>
#include <vector>

#include "roadschool/core/kernels.h"
#include "roadschool/core/types.h"
#include "roadschool/learn/student.h"
#include "verbs.h"
#ifdef ROADSCHOOL_WITH_PYTHON
#include "roadschool/python/agents.h"
#endif

int main(int argc, char** argv) {
  using namespace roadschool;
  PinKernels();  // the same math kernels on every machine (core/kernels.h); may restart the program
  CLI::App app{"roadschool: a closed-loop driving benchmark for imitation learning (SUMO x Box2D)"};
  app.set_version_flag("--version", std::string("roadschool ") + ROADSCHOOL_VERSION + ", math kernels " + KernelsDescription());
  app.require_subcommand(1);
  learn::RegisterStudentAgents();  // student:MODEL.pt, student-aeb:MODEL.pt, torchscript:MODEL.pt
#ifdef ROADSCHOOL_WITH_PYTHON
  python::RegisterPythonAgents();  // python:package.module:ClassName (src/python/agent.cc)
#endif
  const std::vector<cli::Verb> verbs = {cli::AddMaps(app),         cli::AddSuites(app),
                                        cli::AddDrive(app),        cli::AddEval(app),
                                        cli::AddMerge(app),        cli::AddLeaderboard(app),
                                        cli::AddBench(app),        cli::AddEvalWorker(app),
                                        cli::AddSnapshot(app),     cli::AddRender(app),
                                        cli::AddCollect(app),      cli::AddTrain(app),
                                        cli::AddDagger(app),       cli::AddImportCarlaRoutes(app),
                                        cli::AddEvalOpenLoop(app), cli::AddGail(app),
                                        cli::AddGailWorker(app)};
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
    const std::string what = e.what();  // torch's errors carry a backtrace after the first line
    std::cerr << "roadschool: internal error: " << what.substr(0, what.find('\n')) << "\n";
    return 1;
  }
  return 0;
}
