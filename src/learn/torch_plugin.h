#pragma once
// The torch part of learn/ (model.cc, train.cc) is a plugin, libroadschool_torch.so, opened with
// dlopen the first time a student is trained or loaded: linked into every roadschool process,
// libtorch cost each 0.6 s at start and 88 MB (docs/bench.md). These are its entry points; the
// functions of roadschool/learn/student.h call them (torch_facade.cc).

#include <string>

#include "gail_learner.h"
#include "roadschool/learn/student.h"

extern "C" {
void roadschool_torch_set_threads(int n);
roadschool::learn::Policy* roadschool_torch_load_student(const std::string& path,
                                                         const roadschool::learn::SamplerSettings& settings);
roadschool::learn::Policy* roadschool_torch_load_torchscript(const std::string& path);
roadschool::learn::BevPolicy* roadschool_torch_load_bev_teacher(const std::string& path);
void roadschool_torch_train(const roadschool::learn::TrainOptions& options,
                            const roadschool::learn::TrainProgress& progress, roadschool::learn::TrainResult* out);
double roadschool_torch_measure_train(const roadschool::learn::StudentConfig& config, int batch, int steps,
                                      int threads);
void roadschool_torch_open_loop(const roadschool::learn::OpenLoopOptions& options,
                                roadschool::learn::OpenLoopResult* out);
roadschool::learn::GailLearner* roadschool_torch_gail_learner(const roadschool::learn::GailOptions& options,
                                                              const std::string& state);
roadschool::learn::Policy* roadschool_torch_gail_policy(const std::string& state, uint64_t seed,
                                                        roadschool::learn::Rollout* record);
void roadschool_torch_write_untrained(const roadschool::learn::StudentConfig& config, uint64_t seed,
                                      const std::string& path);
}
