#include "learn_bench.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "roadschool/agents/agent.h"
#include "roadschool/core/timer.h"
#include "roadschool/learn/student.h"

namespace roadschool::bench {

nlohmann::json MeasureLearn(const io::Suite& suite, std::ostream& log) {
  nlohmann::json out;
  const learn::StudentConfig config;  // the shipped students' architecture
  char line[200];
  const double train = learn::MeasureTrainImagesPerSecond(config, 64, 20, 2);
  std::snprintf(line, sizeof line, "student training, batch 64, 2 threads   %.0f images/s\n", train);
  log << line << std::flush;
  out["train_images_per_s"] = train;

  // inference and closed loop: the same network (random parameters: speed does not depend on them)
  const auto path = std::filesystem::temp_directory_path() / ("roadschool_bench_student_" + std::to_string(::getpid()) + ".pt");
  learn::WriteUntrainedStudent(config, 1, path.string());
  {
    learn::SetThreads(1);
    const std::unique_ptr<learn::Policy> policy = learn::LoadStudent(path.string());
    std::vector<uint8_t> frame(static_cast<size_t>(config.width) * config.height * 3);
    for (size_t i = 0; i < frame.size(); ++i) frame[i] = static_cast<uint8_t>((i * 13) % 251);
    learn::StudentInput in;
    in.frames.assign(static_cast<size_t>(config.frames()), frame.data());
    std::vector<double> ms;
    for (int k = 0; k < 220; ++k) {
      Timer t;
      policy->Predict(in);
      if (k >= 20) ms.push_back(1e3 * t.Seconds());
    }
    std::sort(ms.begin(), ms.end());
    out["infer_ms"] = ms[ms.size() / 2];
    out["infer_ms_p99"] = ms[ms.size() * 99 / 100];
    std::snprintf(line, sizeof line, "student inference, batch 1, 1 thread     median %.2f ms  p99 %.2f ms\n",
                  ms[ms.size() / 2], ms[ms.size() * 99 / 100]);
    log << line << std::flush;
  }
  learn::RegisterStudentAgents();
  std::unique_ptr<agents::Agent> agent = agents::MakeAgent("student:" + path.string());
  std::filesystem::remove(path);
  agent->Setup({});  // one torch thread, as in evaluation workers
  const sim::RouteSpec* grid = suite.FindRoute("grid_regular");
  const sim::WorldModel model = sim::BuildWorldModel(*grid, suite.NetworkOf(*grid));
  sim::Simulation sim(model);
  agents::AgentDriver driver(agent.get(), model);
  // the whole closed loop: the co-simulation, rendering the agent's camera, inference, control
  const int steps = 1000;
  Timer wall;
  sim.Run(driver, steps);
  const int64_t done = sim.state().step;
  const double steps_per_s = static_cast<double>(done) / wall.Seconds();
  out["closed_loop_steps_per_s"] = steps_per_s;
  out["closed_loop_steps"] = done;
  std::snprintf(line, sizeof line, "student closed loop, grid regular, 1 thread  %.0f steps/s (%lld steps)\n",
                steps_per_s, static_cast<long long>(done));
  log << line << std::flush;
  return out;
}

}  // namespace roadschool::bench
