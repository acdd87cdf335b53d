#include "learn_bench.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>

#include "roadschool/agents/agent.h"
#include "roadschool/core/timer.h"
#include "roadschool/learn/gail.h"
#include "roadschool/learn/student.h"

namespace roadschool::bench {

namespace {

// the median and 99th percentile [ms] of `predict` over 100 calls after 20 of warm-up
std::pair<double, double> TimeInference(const std::function<void()>& predict) {
  std::vector<double> ms;
  for (int k = 0; k < 120; ++k) {
    Timer t;
    predict();
    if (k >= 20) ms.push_back(1e3 * t.Seconds());
  }
  std::sort(ms.begin(), ms.end());
  return {ms[ms.size() / 2], ms[ms.size() * 99 / 100]};
}

// learn.{bev_teacher, lbc, latent, perception}.infer_ms: the BEV teacher's step (the BEV packed,
// the network) and its camera students' (the shipped students' encoder), random parameters
void MeasureTaught(const std::string& path, nlohmann::json* out, std::ostream& log) {
  char line[200];
  for (const std::string method : {"bev-teacher", "lbc", "latent", "perception"}) {
    learn::StudentConfig c;
    c.method = method;
    c.head = method == "lbc" ? "branched" : method;
    c.bev_layout = "13x192x192/max2";  // the renderer's BEV, pooled 2 x 2 (the default)
    if (method == "bev-teacher") c.aux = false;
    if (method == "latent" || method == "perception") c.teacher_channels = c.channels;
    learn::WriteUntrainedStudent(c, 1, path);
    learn::SetThreads(1);
    std::pair<double, double> t;
    if (method == "bev-teacher") {
      const std::unique_ptr<learn::BevPolicy> policy = learn::LoadBevTeacher(path);
      std::vector<uint16_t> cells(96 * 96);
      for (size_t i = 0; i < cells.size(); ++i) cells[i] = static_cast<uint16_t>((i * 2654435761u) >> 19);
      learn::BevTeacherInput in;
      in.cells = cells.data();
      t = TimeInference([&] { policy->Predict(in); });
    } else {
      const std::unique_ptr<learn::Policy> policy = learn::LoadStudent(path);
      std::vector<uint8_t> frame(static_cast<size_t>(c.width) * c.height * 3);
      for (size_t i = 0; i < frame.size(); ++i) frame[i] = static_cast<uint8_t>((i * 13) % 251);
      learn::StudentInput in;
      in.frames = {frame.data()};
      t = TimeInference([&] { policy->Predict(in); });
    }
    const std::string key = method == "bev-teacher" ? "bev_teacher" : method;
    (*out)[key] = {{"infer_ms", t.first}, {"infer_ms_p99", t.second}};
    std::snprintf(line, sizeof line, "%-11s inference, batch 1, 1 thread   median %.2f ms  p99 %.2f ms\n",
                  method.c_str(), t.first, t.second);
    log << line << std::flush;
  }
}

}  // namespace

nlohmann::json MeasureLearn(const io::Suite& suite, std::ostream& log) {
  nlohmann::json out;
  const learn::StudentConfig config;  // the shipped students' architecture
  char line[200];
  const auto path = std::filesystem::temp_directory_path() / ("roadschool_bench_student_" + std::to_string(::getpid()) + ".pt");
  // each method's training speed and its inference a step (a diffusion student's: a replanning, its
  // default sampler), the same encoder; random parameters: speed does not depend on them
  for (const std::string method : {"bc", "gmm", "cvae", "diffusion"}) {
    learn::StudentConfig c = config;
    c.method = method;
    c.head = method == "bc" ? "regression" : method;
    if (method == "gmm") c.modes = 6;
    const double train = learn::MeasureTrainImagesPerSecond(c, 64, 20, 2);
    std::snprintf(line, sizeof line, "%-9s training, batch 64, 2 threads   %.0f images/s\n", method.c_str(), train);
    log << line << std::flush;
    learn::WriteUntrainedStudent(c, 1, path.string());
    learn::SetThreads(1);
    const std::unique_ptr<learn::Policy> policy = learn::LoadStudent(path.string());
    std::vector<uint8_t> frame(static_cast<size_t>(c.width) * c.height * 3);
    for (size_t i = 0; i < frame.size(); ++i) frame[i] = static_cast<uint8_t>((i * 13) % 251);
    learn::StudentInput in;
    in.frames.assign(static_cast<size_t>(c.frames()), frame.data());
    std::vector<double> ms;
    for (int k = 0; k < (method == "bc" ? 220 : 120); ++k) {
      Timer t;
      policy->Predict(in);
      if (k >= 20) ms.push_back(1e3 * t.Seconds());
    }
    std::sort(ms.begin(), ms.end());
    const double median = ms[ms.size() / 2], p99 = ms[ms.size() * 99 / 100];
    out[method] = {{"train_images_per_s", train}, {"infer_ms", median}, {"infer_ms_p99", p99}};
    if (method == "bc") out["train_images_per_s"] = train, out["infer_ms"] = median, out["infer_ms_p99"] = p99;
    std::snprintf(line, sizeof line, "%-9s inference, batch 1, 1 thread     median %.2f ms  p99 %.2f ms\n",
                  method.c_str(), median, p99);
    log << line << std::flush;
  }
  MeasureTaught(path.string(), &out, log);
  learn::WriteUntrainedStudent(config, 1, path.string());  // the closed loop drives BC's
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

nlohmann::json MeasureGail(const io::Suite& suite, const std::string& exe, std::ostream& log) {
  const learn::GailThroughput t = learn::MeasureGailThroughput(suite, "grid_regular", exe, 2, 1000);
  char line[200];
  std::snprintf(
      line, sizeof line,
      "gail iteration, grid regular, 2 workers  %.0f env steps/s (%lld steps: rollouts %.1f s, %.0f steps/s; "
      "update %.1f s)\n",
      t.env_steps_per_s, static_cast<long long>(t.env_steps), t.rollout_s, t.rollout_steps_per_s, t.update_s);
  log << line << std::flush;
  return {{"env_steps_per_s", t.env_steps_per_s},
          {"rollout_steps_per_s", t.rollout_steps_per_s},
          {"rollout_s", t.rollout_s},
          {"update_s", t.update_s},
          {"env_steps", t.env_steps},
          {"jobs", t.jobs}};
}

}  // namespace roadschool::bench
