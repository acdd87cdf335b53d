// Student checkpoints, inference, TorchScript models (torch).

#include <dlfcn.h>
#include <malloc.h>
#include <torch/script.h>

#include <filesystem>

#include "frames.h"
#include "net.h"
#include "torch_plugin.h"

namespace roadschool::learn {

void TorchSetThreads(int n) {
  torch::set_num_threads(std::max(1, n));
  // denormal floats (tiny gradients late in training) are slow on x86: flush them to zero
  at::globalContext().setFlushDenormal(true);
  // OpenBLAS runs its own pool under torch's: one thread of it per caller
  using SetBlas = void (*)(int);
  if (auto f = reinterpret_cast<SetBlas>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(1);
  // torch allocates and frees its activations every step; glibc hands such blocks back to the
  // kernel and takes them again, and each fresh page is a fault: 110k faults/s and a quarter of
  // the time in training. Freed blocks below 32 MB stay in the heap instead (2-4x faster
  // training, docs/students.md); the process keeps its peak memory until it exits
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

torch::Tensor Frames(const StudentInput& in, int width, int height) {
  const int64_t f = static_cast<int64_t>(in.frames.size());
  torch::Tensor t = torch::empty({1, f, height, width, 3}, torch::kUInt8);
  const size_t bytes = static_cast<size_t>(width) * height * 3;
  for (int64_t k = 0; k < f; ++k) std::memcpy(t.data_ptr<uint8_t>() + k * bytes, in.frames[k], bytes);
  return t.permute({0, 1, 4, 2, 3}).reshape({1, 3 * f, height, width}).contiguous();
}

namespace {

const char* const kFormat = "roadschool student 1";

std::map<std::string, std::string> ConfigStrings(const StudentConfig& c) {
  std::map<std::string, std::string> m = c.info;
  m["format"] = kFormat;
  m["method"] = c.method;
  m["history"] = std::to_string(c.history);
  m["history_gap"] = std::to_string(c.history_gap);
  m["width"] = std::to_string(c.width);
  m["height"] = std::to_string(c.height);
  m["channels"] = std::to_string(c.channels);
  m["aux"] = c.aux ? "1" : "0";
  m["speed_input"] = c.speed_input ? "1" : "0";
  m["bev_aux"] = c.bev_aux ? "1" : "0";
  m["radar"] = c.radar ? "1" : "0";
  m["tele"] = c.tele ? "1" : "0";
  m["modes"] = std::to_string(c.modes);
  m["head"] = c.head;
  m["latent"] = std::to_string(c.latent);
  m["kl_weight"] = std::to_string(c.kl_weight);
  m["diffusion_steps"] = std::to_string(c.diffusion_steps);
  if (!c.bev_layout.empty()) m["bev_layout"] = c.bev_layout;
  if (c.teacher_channels > 0) m["teacher_channels"] = std::to_string(c.teacher_channels);
  if (c.finetune_head) m["finetune_head"] = "1";
  return m;
}

int IntKey(const std::map<std::string, std::string>& m, const std::string& key, const std::string& path) {
  const auto it = m.find(key);
  if (it == m.end()) throw InputError(path + ": the checkpoint has no '" + key + "' (not a roadschool student?)");
  return std::stoi(it->second);
}

// the BEV teacher's keys: its layout (bev-teacher, and the students of one), the embedded teacher's width
void ReadTeacherKeys(const std::map<std::string, std::string>& m, const std::string& path, StudentConfig* c) {
  const bool taught = c->head == "bev-teacher" || c->head == "branched" || c->head == "latent" || c->head == "perception";
  if (!taught) return;
  c->bev_layout = m.count("bev_layout") ? m.at("bev_layout") : "";
  BevLayout layout;
  if (!ParseBevLayout(c->bev_layout, &layout)) {
    throw InputError(path + ": the checkpoint's BEV layout '" + c->bev_layout + "' is not one this roadschool reads "
                     "(made by a newer roadschool?)");
  }
  if (c->head == "latent" || c->head == "perception") {
    c->teacher_channels = IntKey(m, "teacher_channels", path);
    if (c->teacher_channels < 1 || c->teacher_channels > 512) {
      throw InputError(path + ": the checkpoint's teacher_channels is out of range (corrupt file?)");
    }
  }
  c->finetune_head = m.count("finetune_head") && m.at("finetune_head") == "1";
}

// a batch of one's logits [1, N] as probabilities
std::vector<double> Probabilities(const torch::Tensor& logits) {
  const torch::Tensor p = torch::softmax(logits, 1).to(torch::kFloat64).contiguous();
  return {p.data_ptr<double>(), p.data_ptr<double>() + p.numel()};
}

std::vector<Vec2> ToWaypoints(const torch::Tensor& out, const std::string& who) {
  const torch::Tensor w = out.to(torch::kFloat64).contiguous().view({-1});
  if (w.numel() < 2 || w.numel() % 2) throw InputError(who + ": the model must return waypoints [1, N, 2]");
  std::vector<Vec2> pts(static_cast<size_t>(w.numel() / 2));
  const double* p = w.data_ptr<double>();
  for (size_t i = 0; i < pts.size(); ++i) pts[i] = {p[2 * i], p[2 * i + 1]};
  return pts;
}

class StudentPolicy : public Policy {
 public:
  StudentPolicy(const std::string& path, const SamplerSettings& settings)
      : net_(LoadStudentNet(path, &config_)), settings_(settings) {
    if (config_.head == "bev-teacher") {
      throw InputError(path + ": a bev-teacher checkpoint (privileged: it drives from the BEV, which the sensors "
                       "track has not); drive it as --agent bev-teacher:" + path + " --track privileged");
    }
    CheckSamplerSettings(settings, config_, path);
    net_->eval();
  }
  const StudentConfig& config() const override { return config_; }
  void Reseed(uint64_t seed) override { net_->generator.set_current_seed(seed); }
  PolicyOutput Predict(const StudentInput& in) override {
    c10::InferenceMode inference;  // no autograd bookkeeping: less overhead a small op (the U-Net has many)
    float row[3 + kCommands + kRadarValues];
    MeasurementRow(in.speed_mps, in.target_point, in.command, config_.radar ? in.radar : nullptr, row);
    const torch::Tensor m = torch::from_blob(row, {1, MeasurementSize(config_)}, torch::kFloat32);
    torch::Tensor tele;
    if (config_.tele) {
      if (!in.tele) throw InputError("student: a tele student needs the tele camera's image");
      tele = torch::from_blob(const_cast<uint8_t*>(in.tele), {1, kTeleHeight, kTeleWidth, 3}, torch::kUInt8)
                 .permute({0, 3, 1, 2});
    }
    const torch::Tensor images = Frames(in, config_.width, config_.height);
    StudentOutput o;
    if (config_.head == "diffusion" || (config_.head == "gmm" && settings_.sample)) {
      // a draw of the sampler
      const StudentNetImpl::Features f = net_->Encoded(StudentNetImpl::Normalise(images), m,
                                                       tele.defined() ? StudentNetImpl::Normalise(tele) : tele);
      o.waypoints = net_->Samples(f, 1, settings_).select(1, 0);
      net_->AuxHeads(f.joint, &o);
    } else {
      o = net_->forward(images, m, tele);
    }
    PolicyOutput out;
    out.waypoints = ToWaypoints(o.waypoints, "student");
    if (o.modes.defined()) {
      for (int64_t k = 0; k < o.modes.size(1); ++k) out.modes.push_back(ToWaypoints(o.modes.select(1, k), "student"));
      out.probabilities = Probabilities(o.mode_logits);
    }
    if (o.light.defined()) out.light = Probabilities(o.light);
    return out;
  }

 private:
  StudentConfig config_;
  StudentNet net_;
  SamplerSettings settings_;
};

// the BEV teacher: packed BEV cells and measurements to every command's waypoints
class BevTeacherPolicy : public BevPolicy {
 public:
  explicit BevTeacherPolicy(const std::string& path) : net_(LoadStudentNet(path, &config_)) {
    if (config_.head != "bev-teacher") {
      throw InputError(path + ": a " + config_.method + " checkpoint, not a bev-teacher (train one with roadschool "
                       "train --method bev-teacher)");
    }
    ParseBevLayout(config_.bev_layout, &layout_);
    net_->eval();
  }
  const StudentConfig& config() const override { return config_; }
  PolicyOutput Predict(const BevTeacherInput& in) override {
    c10::InferenceMode inference;
    float row[3 + kCommands];
    MeasurementRow(in.speed_mps, in.target_point, in.command, nullptr, row);
    const torch::Tensor m = torch::from_blob(row, {1, 3 + kCommands}, torch::kFloat32);
    const torch::Tensor cells = torch::from_blob(const_cast<uint16_t*>(in.cells), {1, layout_.rows(), layout_.cols()},
                                                 torch::kInt16);
    const StudentOutput o = net_->FromBev(cells, m);
    PolicyOutput out;
    out.waypoints = ToWaypoints(o.waypoints, "bev-teacher");
    for (int64_t k = 0; k < kCommands; ++k) out.modes.push_back(ToWaypoints(o.branches.select(1, k), "bev-teacher"));
    return out;
  }

 private:
  StudentConfig config_;
  StudentNet net_;
  BevLayout layout_;
};

class TorchScriptPolicy : public Policy {
 public:
  explicit TorchScriptPolicy(const std::string& path) : path_(path) {
    if (!std::filesystem::is_regular_file(path)) throw InputError(path + ": no such TorchScript file");
    try {
      module_ = torch::jit::load(path);
    } catch (const c10::Error& e) {
      throw InputError(path + ": not a TorchScript module (export it with torch.jit.script(...).save)");
    }
    module_.eval();
    config_.method = "torchscript";
    config_.width = kCameraWidth, config_.height = kCameraHeight;
  }
  const StudentConfig& config() const override { return config_; }
  PolicyOutput Predict(const StudentInput& in) override {
    torch::NoGradGuard no_grad;
    const torch::Tensor image = Frames(in, config_.width, config_.height).to(torch::kFloat32).div(255.0);
    const torch::Tensor speed = torch::full({1, 1}, in.speed_mps);
    const torch::Tensor target = torch::tensor({in.target_point[0], in.target_point[1]}).view({1, 2});
    const torch::Tensor command = torch::full({1}, static_cast<int64_t>(in.command), torch::kInt64);
    torch::jit::IValue out;
    try {
      out = module_.forward({image, speed, target, command});
    } catch (const std::exception& e) {
      throw InputError(path_ + ": forward(image, speed, target_point, command) failed: " +
                       std::string(e.what()).substr(0, std::string(e.what()).find('\n')));
    }
    if (!out.isTensor()) throw InputError(path_ + ": forward must return a tensor of waypoints [1, N, 2]");
    PolicyOutput o;
    o.waypoints = ToWaypoints(out.toTensor(), path_);
    return o;
  }

 private:
  std::string path_;
  StudentConfig config_;
  torch::jit::script::Module module_;
};

}  // namespace

void WriteStudent(StudentNet& net, const StudentConfig& config, torch::serialize::OutputArchive* archive) {
  net->save(*archive);
  for (const auto& [k, v] : ConfigStrings(config)) archive->write("config." + k, torch::IValue(v));
}

void SaveStudent(StudentNet& net, const StudentConfig& config, const std::string& path) {
  torch::serialize::OutputArchive archive;
  WriteStudent(net, config, &archive);
  SaveArchive(archive, path, "the checkpoint");
}

void SaveArchive(torch::serialize::OutputArchive& archive, const std::string& path, const std::string& what) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  const std::string tmp = path + ".tmp";
  try {
    archive.save_to(tmp);
  } catch (const c10::Error&) {
    throw InputError(path + ": cannot write " + what + " (is the folder writable?)");
  }
  std::filesystem::rename(tmp, path);
}

StudentNet LoadStudentNet(const std::string& path, StudentConfig* config) {
  if (!std::filesystem::is_regular_file(path)) {
    throw InputError(path + ": no such student checkpoint (train one with roadschool train)");
  }
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error&) {
    throw InputError(path + ": not a roadschool student checkpoint (a TorchScript file? use torchscript:PATH)");
  }
  return ReadStudent(archive, path, config);
}

StudentNet ReadStudent(torch::serialize::InputArchive& archive, const std::string& path,
                       StudentConfig* config) {
  torch::IValue format;
  if (!archive.try_read("config.format", format) || !format.isString() || format.toStringRef() != kFormat) {
    throw InputError(path + ": not a roadschool student checkpoint (a TorchScript file? use torchscript:PATH)");
  }
  std::map<std::string, std::string> m;
  for (const std::string& key : archive.keys()) {
    if (key.rfind("config.", 0) != 0) continue;
    torch::IValue v;
    archive.read(key, v);
    if (v.isString()) m[key.substr(7)] = v.toStringRef();
  }
  StudentConfig c;
  c.method = m["method"];
  c.history = IntKey(m, "history", path);
  c.history_gap = IntKey(m, "history_gap", path);
  c.width = IntKey(m, "width", path);
  c.height = IntKey(m, "height", path);
  c.channels = IntKey(m, "channels", path);
  c.aux = IntKey(m, "aux", path) != 0;
  c.speed_input = !m.count("speed_input") || IntKey(m, "speed_input", path) != 0;
  c.bev_aux = m.count("bev_aux") && IntKey(m, "bev_aux", path) != 0;
  c.radar = m.count("radar") && IntKey(m, "radar", path) != 0;
  c.tele = m.count("tele") && IntKey(m, "tele", path) != 0;
  c.modes = m.count("modes") ? IntKey(m, "modes", path) : 1;
  if (c.modes < 1 || c.modes > kMaxModes) {
    throw InputError(path + ": the checkpoint's 'modes' is not in 1.." + std::to_string(kMaxModes) + " (corrupt file?)");
  }
  c.head = m.count("head") ? m["head"] : "regression";
  if (c.head != "regression" && c.head != "gmm" && c.head != "cvae" && c.head != "diffusion" &&
      c.head != "bev-teacher" && c.head != "branched" && c.head != "latent" && c.head != "perception") {
    throw InputError(path + ": the checkpoint's head '" + c.head + "' is none of regression, gmm, cvae, diffusion, "
                     "bev-teacher, branched, latent, perception (made by a newer roadschool?)");
  }
  ReadTeacherKeys(m, path, &c);
  if (c.head == "cvae") c.latent = IntKey(m, "latent", path);
  if (c.head == "cvae") c.kl_weight = m.count("kl_weight") ? std::stod(m["kl_weight"]) : 10.0;
  if (c.head == "diffusion") c.diffusion_steps = IntKey(m, "diffusion_steps", path);
  if (c.latent < 1 || c.latent > 1024 || c.diffusion_steps < 1 || c.diffusion_steps > 10000) {
    throw InputError(path + ": the checkpoint's latent or diffusion_steps is out of range (corrupt file?)");
  }
  for (const char* k : {"format", "method", "history", "history_gap", "width", "height", "channels", "aux",
                        "speed_input", "bev_aux", "radar", "tele", "modes", "head", "latent", "kl_weight",
                        "diffusion_steps", "bev_layout", "teacher_channels", "finetune_head"}) {
    m.erase(k);
  }
  c.info = m;
  StudentNet net(c);
  try {
    net->load(archive);
  } catch (const c10::Error&) {
    throw InputError(path + ": the checkpoint's parameters do not match its config (corrupt file?)");
  }
  *config = c;
  return net;
}

}  // namespace roadschool::learn

using namespace roadschool::learn;
void roadschool_torch_set_threads(int n) { TorchSetThreads(n); }
Policy* roadschool_torch_load_student(const std::string& path, const SamplerSettings& settings) {
  return new StudentPolicy(path, settings);
}
Policy* roadschool_torch_load_torchscript(const std::string& path) { return new TorchScriptPolicy(path); }
BevPolicy* roadschool_torch_load_bev_teacher(const std::string& path) { return new BevTeacherPolicy(path); }
