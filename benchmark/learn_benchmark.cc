// Google Benchmark view of the students (the figures `roadschool bench`
// prints as learn.*): a training step of the student network at batch 64 on
// two threads, and one inference on one thread, as an evaluation worker runs
// it. Run: build/benchmark/learn_benchmark

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "roadschool/learn/student.h"

namespace {

using namespace roadschool;

// args: threads, history frames
void BM_TrainImages(benchmark::State& state) {
  learn::StudentConfig config;
  config.history = static_cast<int>(state.range(1));
  double rate = 0;
  for (auto _ : state) rate = learn::MeasureTrainImagesPerSecond(config, 64, 10, static_cast<int>(state.range(0)));
  state.counters["images_per_s"] = rate;
}
BENCHMARK(BM_TrainImages)->Args({1, 0})->Args({2, 0})->Args({2, 1})->Iterations(1)->Unit(benchmark::kSecond);

void BM_Inference(benchmark::State& state) {
  learn::StudentConfig config;
  config.history = static_cast<int>(state.range(0));
  const auto path = std::filesystem::temp_directory_path() / ("roadschool_bm_" + std::to_string(::getpid()) + ".pt");
  learn::WriteUntrainedStudent(config, 1, path.string());
  learn::SetThreads(1);
  const std::unique_ptr<learn::Policy> policy = learn::LoadStudent(path.string());
  std::filesystem::remove(path);
  std::vector<uint8_t> frame(static_cast<size_t>(config.width) * config.height * 3, 128);
  learn::StudentInput in;
  in.frames.assign(static_cast<size_t>(config.frames()), frame.data());
  for (auto _ : state) benchmark::DoNotOptimize(policy->Predict(in));
}
BENCHMARK(BM_Inference)->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
