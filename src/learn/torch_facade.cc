// student.h's torch functions, forwarded to the plugin (torch_plugin.h), opened on first use.

#include <dlfcn.h>

#include "roadschool/core/types.h"
#include "torch_plugin.h"

namespace roadschool::learn {
namespace {

struct Plugin {
  decltype(&roadschool_torch_set_threads) set_threads;
  decltype(&roadschool_torch_load_student) load_student;
  decltype(&roadschool_torch_load_torchscript) load_torchscript;
  decltype(&roadschool_torch_train) train;
  decltype(&roadschool_torch_measure_train) measure_train;
  decltype(&roadschool_torch_write_untrained) write_untrained;
  decltype(&roadschool_torch_open_loop) open_loop;
  decltype(&roadschool_torch_load_bev_teacher) load_bev_teacher;
  decltype(&roadschool_torch_gail_learner) gail_learner;
  decltype(&roadschool_torch_gail_policy) gail_policy;
};

template <typename F>
void Bind(void* handle, const char* name, F* out) {
  *out = reinterpret_cast<F>(dlsym(handle, name));
  if (!*out) throw InputError(std::string(ROADSCHOOL_TORCH_PLUGIN) + ": no " + name + " (rebuild roadschool)");
}

const Plugin& Torch() {
  static const Plugin plugin = [] {
    void* h = dlopen(ROADSCHOOL_TORCH_PLUGIN, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      throw InputError(std::string("cannot open the torch plugin: ") + dlerror() +
                       " (build it: cmake --build build)");
    }
    Plugin p{};
    Bind(h, "roadschool_torch_set_threads", &p.set_threads);
    Bind(h, "roadschool_torch_load_student", &p.load_student);
    Bind(h, "roadschool_torch_load_torchscript", &p.load_torchscript);
    Bind(h, "roadschool_torch_train", &p.train);
    Bind(h, "roadschool_torch_measure_train", &p.measure_train);
    Bind(h, "roadschool_torch_write_untrained", &p.write_untrained);
    Bind(h, "roadschool_torch_open_loop", &p.open_loop);
    Bind(h, "roadschool_torch_load_bev_teacher", &p.load_bev_teacher);
    Bind(h, "roadschool_torch_gail_learner", &p.gail_learner);
    Bind(h, "roadschool_torch_gail_policy", &p.gail_policy);
    return p;  // never closed: policies made by it live as long as the process
  }();
  return plugin;
}

}  // namespace

void SetThreads(int n) { Torch().set_threads(n); }
std::unique_ptr<Policy> LoadStudent(const std::string& path, const SamplerSettings& settings) {
  return std::unique_ptr<Policy>(Torch().load_student(path, settings));
}
std::unique_ptr<BevPolicy> LoadBevTeacher(const std::string& path) {
  return std::unique_ptr<BevPolicy>(Torch().load_bev_teacher(path));
}
std::unique_ptr<Policy> LoadTorchScript(const std::string& path) {
  return std::unique_ptr<Policy>(Torch().load_torchscript(path));
}
TrainResult Train(const TrainOptions& options, const TrainProgress& progress) {
  TrainResult r;
  Torch().train(options, progress, &r);
  return r;
}
double MeasureTrainImagesPerSecond(const StudentConfig& config, int batch, int steps, int threads) {
  return Torch().measure_train(config, batch, steps, threads);
}
OpenLoopResult EvaluateOpenLoop(const OpenLoopOptions& options) {
  OpenLoopResult r;
  Torch().open_loop(options, &r);
  return r;
}
std::unique_ptr<GailLearner> MakeGailLearner(const GailOptions& options, const std::string& state) {
  return std::unique_ptr<GailLearner>(Torch().gail_learner(options, state));
}
std::unique_ptr<Policy> LoadGailRolloutPolicy(const std::string& state, uint64_t seed, Rollout* record) {
  return std::unique_ptr<Policy>(Torch().gail_policy(state, seed, record));
}
void WriteUntrainedStudent(const StudentConfig& config, uint64_t seed, const std::string& path) {
  Torch().write_untrained(config, seed, path);
}

}  // namespace roadschool::learn
