// GAIL's torch part (the plugin): the policy (a BC student's head over its frozen image features,
// with a learned log-std), the value head and the discriminator; their state file; the update (D,
// then PPO on -log(1 - D)); a worker's sampling policy. The method: docs/students.md, "GAIL".

#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "batch.h"
#include "frames.h"
#include "gail_learner.h"
#include "net.h"
#include "roadschool/core/timer.h"
#include "torch_plugin.h"

namespace roadschool::learn {
namespace {

namespace nn = torch::nn;
namespace fs = std::filesystem;

const char* const kStateFormat = "roadschool gail 1";
const double kHalfLog2Pi = 0.5 * std::log(2.0 * kPi);

// Ho & Ermon's networks: two hidden layers of 100 tanh units (the value head and D)
nn::Sequential Mlp(int64_t in) {
  return nn::Sequential(nn::Linear(in, 100), nn::Tanh(), nn::Linear(100, 100), nn::Tanh(),
                        nn::Linear(100, 1));
}

// A BC student's parts as GAIL's policy: the camera's layers frozen (their features are what a
// worker records), the layers above them (measurements, head) trained, and a log-std a coordinate
struct PolicyNets {
  StudentConfig config;
  StudentNet net{nullptr};
  torch::Tensor log_std;          // [kGailAction] of the waypoints in metres
  nn::Sequential value{nullptr};  // V(s) from the features and the scaled measurements
  int features = 0, measurements = 0;

  void Sizes() {
    features =
        static_cast<int>(StudentNetImpl::kImageFeatures + (config.tele ? StudentNetImpl::kTeleFeatures : 0));
    measurements = MeasurementSize(config);
  }
  // the trained parameters of the student: the layers above its image features
  std::vector<torch::Tensor> HeadParameters() const {
    std::vector<torch::Tensor> p = net->measurement_fc->parameters();
    for (const torch::Tensor& t : net->head->parameters()) p.push_back(t);
    return p;
  }
  // what the value head and D read of a state: the features and the measurements as the student scales them
  torch::Tensor State(const torch::Tensor& f, const torch::Tensor& m) const {
    return torch::cat({f, m * net->measurement_scale}, 1);
  }
  // the policy's mean [B, kGailAction] in metres
  torch::Tensor Mean(const torch::Tensor& f, const torch::Tensor& m) {
    StudentOutput o;
    net->RegressionHead(net->Joint(f, m), &o);
    return o.waypoints.reshape({-1, kGailAction});
  }
  torch::Tensor Value(const torch::Tensor& f, const torch::Tensor& m) {
    return value->forward(State(f, m)).squeeze(1);
  }
  torch::Tensor LogProb(const torch::Tensor& actions, const torch::Tensor& mean) const {
    const torch::Tensor z = (actions - mean) * torch::exp(-log_std);
    return (-0.5 * z * z - log_std - kHalfLog2Pi).sum(1);
  }
  // of the diagonal Gaussian [nats]
  torch::Tensor Entropy() const { return (log_std + 0.5 + kHalfLog2Pi).sum(); }
};

// refuses an --init that is not a BC camera student
void CheckInit(const StudentConfig& c, const std::string& path) {
  if (c.head == "bev-teacher") {
    throw InputError(path +
                     ": --init is a bev-teacher checkpoint (privileged: it drives from the BEV); GAIL's "
                     "policy is a camera student: give a bc student (roadschool train --method bc)");
  }
  if (c.head != "regression" || c.modes != 1) {
    throw InputError(
        path + ": --init is a " + c.method + " student (head " + c.head +
        (c.modes > 1 ? ", " + std::to_string(c.modes) + " modes" : std::string()) +
        "); GAIL's policy is a Gaussian over a bc student's waypoints: give one (roadschool train "
        "--method bc, or dagger)");
  }
}

// a GAIL state file's archive; InputError naming the file when it is not one
void OpenState(const std::string& path, torch::serialize::InputArchive* a) {
  if (!fs::is_regular_file(path)) throw InputError(path + ": no such GAIL state");
  try {
    a->load_from(path);
  } catch (const c10::Error&) {
    throw InputError(path + ": not a GAIL state (roadschool gail writes it)");
  }
  torch::IValue format;
  if (!a->try_read("gail.format", format) || !format.isString() || format.toStringRef() != kStateFormat) {
    throw InputError(path + ": not a GAIL state (roadschool gail writes it)");
  }
}

// the policy of a state (its student, log-std and value head), in eval mode
PolicyNets ReadPolicy(torch::serialize::InputArchive& a, const std::string& path) {
  PolicyNets p;
  torch::serialize::InputArchive student, value;
  a.read("student", student);
  p.net = ReadStudent(student, path, &p.config);
  CheckInit(p.config, path);
  p.Sizes();
  a.read("log_std", p.log_std);
  p.value = Mlp(p.features + p.measurements);
  a.read("value", value);
  p.value->load(value);
  p.net->eval();
  return p;
}

torch::Tensor Floats(const std::vector<float>& v, int64_t rows, int64_t cols) {
  return torch::from_blob(const_cast<float*>(v.data()), {rows, cols}, torch::kFloat32).clone();
}
std::vector<float> Values(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().to(torch::kFloat32).contiguous();
  return {c.data_ptr<float>(), c.data_ptr<float>() + c.numel()};
}

// A worker's policy: the student's waypoints sampled from the Gaussian, every step recorded
class RolloutPolicy : public Policy {
 public:
  RolloutPolicy(const std::string& path, uint64_t seed, Rollout* record)
      : record_(record), generator_(at::detail::createCPUGenerator(seed)) {
    torch::serialize::InputArchive a;
    OpenState(path, &a);
    p_ = ReadPolicy(a, path);
    record_->feature_size = p_.features;
    record_->measurement_size = p_.measurements;
  }
  const StudentConfig& config() const override { return p_.config; }
  PolicyOutput Predict(const StudentInput& in) override {
    c10::InferenceMode inference;
    std::vector<float> row(static_cast<size_t>(p_.measurements));
    MeasurementRow(in.speed_mps, in.target_point, in.command, p_.config.radar ? in.radar : nullptr,
                   row.data());
    const torch::Tensor m = torch::from_blob(row.data(), {1, p_.measurements}, torch::kFloat32);
    torch::Tensor tele;
    if (p_.config.tele) {
      if (!in.tele) throw InputError("gail: a tele student needs the tele camera's image");
      tele = StudentNetImpl::Normalise(
          torch::from_blob(const_cast<uint8_t*>(in.tele), {1, kTeleHeight, kTeleWidth, 3}, torch::kUInt8)
              .permute({0, 3, 1, 2}));
    }
    const torch::Tensor images = StudentNetImpl::Normalise(Frames(in, p_.config.width, p_.config.height));
    // the frozen features, the mean and a draw of the Gaussian about it
    const torch::Tensor f = p_.net->ImageFeatures(p_.net->Encode(images), tele);
    StudentOutput o;
    const torch::Tensor joint = p_.net->Joint(f, m);
    p_.net->RegressionHead(joint, &o);
    p_.net->AuxHeads(joint, &o);
    const torch::Tensor mean = o.waypoints.reshape({1, kGailAction});
    const torch::Tensor action = mean + torch::exp(p_.log_std) * torch::randn({1, kGailAction}, generator_);
    const std::vector<float> a = Values(action), fv = Values(f);
    Rollout& r = *record_;
    r.features.insert(r.features.end(), fv.begin(), fv.end());
    r.measurements.insert(r.measurements.end(), row.begin(), row.end());
    r.actions.insert(r.actions.end(), a.begin(), a.end());
    r.log_probs.push_back(p_.LogProb(action, mean).item<float>());
    r.values.push_back(p_.Value(f, m).item<float>());
    PolicyOutput out;
    for (int k = 0; k < kWaypoints; ++k) out.waypoints.push_back({a[2 * k], a[2 * k + 1]});
    if (o.light.defined()) {
      const std::vector<float> light = Values(torch::softmax(o.light, 1));
      out.light.assign(light.begin(), light.end());
    }
    return out;
  }

 private:
  Rollout* record_;
  PolicyNets p_;
  torch::Generator generator_;
};

// An iteration's rollouts as tensors, and where each episode lies in them
struct Steps {
  torch::Tensor features, measurements, actions, log_probs, values, penalties;  // [N, ...]
  struct Episode {
    int64_t begin, steps;
    bool truncated;
  };
  std::vector<Episode> episodes;
  int64_t size() const { return features.size(0); }
};

Steps Gather(const std::vector<Rollout>& rollouts, int features, int measurements) {
  Steps s;
  std::vector<float> f, m, a, lp, v, pen;
  int64_t n = 0;
  for (const Rollout& r : rollouts) {
    const int64_t t = r.steps();
    if (t == 0) continue;
    if (r.feature_size != features || r.measurement_size != measurements) {
      throw InputError("gail: a rollout of " + r.route + " has features of another student (" +
                       std::to_string(r.feature_size) + " + " + std::to_string(r.measurement_size) + ")");
    }
    s.episodes.push_back({n, t, r.truncated});
    n += t;
    f.insert(f.end(), r.features.begin(), r.features.end());
    m.insert(m.end(), r.measurements.begin(), r.measurements.end());
    a.insert(a.end(), r.actions.begin(), r.actions.end());
    lp.insert(lp.end(), r.log_probs.begin(), r.log_probs.end());
    v.insert(v.end(), r.values.begin(), r.values.end());
    for (int64_t k = 0; k < t; ++k)
      pen.push_back(k < static_cast<int64_t>(r.penalties.size()) ? r.penalties[k] : 0.0f);
  }
  s.features = Floats(f, n, features);
  s.measurements = Floats(m, n, measurements);
  s.actions = Floats(a, n, kGailAction);
  s.log_probs = Floats(lp, n, 1).view({n});
  s.values = Floats(v, n, 1).view({n});
  s.penalties = Floats(pen, n, 1).view({n});
  return s;
}

// the loss is a number, else the run stops with one line (its last iteration kept)
void CheckFinite(const torch::Tensor& loss, const char* what) {
  if (!std::isfinite(loss.item<double>())) {
    throw InputError(std::string("gail: the ") + what +
                     " loss is not finite (the run diverged: try a lower --lr or "
                     "--d-lr); OUT and the state keep the last iteration");
  }
}

class TorchGailLearner : public GailLearner {
 public:
  TorchGailLearner(const GailOptions& o, const std::string& state) : o_(o) {
    TorchSetThreads(o.threads);
    torch::serialize::InputArchive a;
    if (state.empty()) {
      // a fresh run: the BC student, a log-std of init_std_m, new value head and D (seeded)
      p_.net = LoadStudentNet(o.init, &p_.config);
      CheckInit(p_.config, o.init);
      p_.Sizes();
      torch::manual_seed(o.seed);
      p_.log_std = torch::full({kGailAction}, std::log(o.init_std_m));
      p_.value = Mlp(p_.features + p_.measurements);
      disc_ = Mlp(p_.features + p_.measurements + kGailAction);
      // VecNormalize's running variance of the discounted returns: mean, var, count (epsilon 1e-4)
      return_rms_ = torch::tensor({0.0, 1.0, 1e-4}, torch::kFloat64);
    } else {
      OpenState(state, &a);
      p_ = ReadPolicy(a, state);
      disc_ = Mlp(p_.features + p_.measurements + kGailAction);
      torch::serialize::InputArchive d;
      a.read("disc", d);
      disc_->load(d);
      a.read("return_rms", return_rms_);
      for (const std::string& key : a.keys()) {
        if (key.rfind("meta.", 0) != 0) continue;
        torch::IValue v;
        a.read(key, v);
        if (v.isString()) meta_[key.substr(5)] = v.toStringRef();
      }
    }
    p_.net->eval();
    for (torch::Tensor& t : p_.net->parameters()) t.set_requires_grad(false);
    const std::vector<torch::Tensor> head = p_.HeadParameters();
    for (torch::Tensor t : head) t.set_requires_grad(true);
    p_.log_std.set_requires_grad(true);
    std::vector<torch::Tensor> rest = p_.value->parameters();
    rest.push_back(p_.log_std);
    // Stable-Baselines3's PPO optimiser (Adam, eps 1e-5); the student's pretrained head at a rate of
    // its own (docs/students.md: at --lr, a step of Adam moved its mean by ~0.7 sigma); D: Adam's
    // defaults but the rate
    std::vector<torch::optim::OptimizerParamGroup> groups;
    auto head_options = std::make_unique<torch::optim::AdamOptions>(o.head_lr);
    head_options->eps(1e-5);
    groups.emplace_back(head, std::move(head_options));
    auto rest_options = std::make_unique<torch::optim::AdamOptions>(o.lr);
    rest_options->eps(1e-5);
    groups.emplace_back(rest, std::move(rest_options));
    policy_opt_ =
        std::make_unique<torch::optim::Adam>(std::move(groups), torch::optim::AdamOptions(o.lr).eps(1e-5));
    disc_opt_ = std::make_unique<torch::optim::Adam>(disc_->parameters(), torch::optim::AdamOptions(o.d_lr));
    if (!state.empty()) {
      torch::serialize::InputArchive po, dopt;
      a.read("policy_opt", po);
      a.read("disc_opt", dopt);
      policy_opt_->load(po);
      disc_opt_->load(dopt);
    }
  }

  const StudentConfig& student() const override { return p_.config; }
  int feature_size() const override { return p_.features; }
  int measurement_size() const override { return p_.measurements; }
  int64_t expert_size() const override { return expert_in_.defined() ? expert_in_.size(0) : 0; }
  const std::map<std::string, std::string>& meta() const override { return meta_; }

  void LoadExpert(const GailOptions& o, const std::string& cache) override {
    if (!cache.empty() && fs::is_regular_file(cache)) {
      torch::serialize::InputArchive a;
      a.load_from(cache);
      torch::Tensor f, m, w;
      a.read("features", f), a.read("measurements", m), a.read("actions", w);
      SetExpertTensors(f, m, w);
      return;
    }
    const std::vector<std::string> files = EpisodeFiles(o.data);
    std::vector<torch::Tensor> feats, ms, ws;
    int64_t total = 0;
    const Timer clock;
    c10::InferenceMode inference;
    for (size_t i = 0; i < files.size(); ++i) {
      if (o.max_expert_frames > 0 && total >= o.max_expert_frames) break;
      FrameSet d;
      try {
        d = LoadFrames({files[i]}, 0, p_.config.width, p_.config.height, false, p_.config.radar,
                       p_.config.tele, true);
      } catch (const InputError& e) {
        throw InputError(std::string(e.what()) + " [gail's --data, for the --init student " + o.init + "]");
      }
      std::vector<int64_t> idx;
      for (int64_t k = 0; k < d.size(); ++k) {
        const bool room =
            o.max_expert_frames <= 0 || total + static_cast<int64_t>(idx.size()) < o.max_expert_frames;
        if ((k - d.first[k]) % o.expert_stride == 0 && room) idx.push_back(k);
      }
      for (size_t b = 0; b < idx.size(); b += 64) {
        const Batch x = MakeBatch(d, p_.config, idx, b, std::min(idx.size(), b + 64));
        const torch::Tensor tele = p_.config.tele ? StudentNetImpl::Normalise(x.tele) : x.tele;
        feats.push_back(
            p_.net->ImageFeatures(p_.net->Encode(StudentNetImpl::Normalise(x.images)), tele).clone());
        ms.push_back(x.measurements);
        ws.push_back(x.waypoints.reshape({-1, kGailAction}));
      }
      total += static_cast<int64_t>(idx.size());
      const double t = clock.Seconds();
      std::fprintf(
          stderr, "gail: the expert's pairs: episode %zu/%zu, %lld pairs, %s elapsed, ETA %s\n", i + 1,
          files.size(), static_cast<long long>(total), DurationText(t).c_str(),
          DurationText(t / static_cast<double>(i + 1) * static_cast<double>(files.size() - i - 1)).c_str());
    }
    if (total == 0) throw InputError("gail: no expert frames in " + o.data.front());
    SetExpertTensors(torch::cat(feats), torch::cat(ms), torch::cat(ws));
    if (cache.empty()) return;
    torch::serialize::OutputArchive a;
    a.write("features", expert_f_), a.write("measurements", expert_m_), a.write("actions", expert_a_);
    SaveArchive(a, cache, "the expert's features");
  }

  void SetExpert(const Rollout& e) override {
    const int64_t n = static_cast<int64_t>(e.actions.size() / kGailAction);
    SetExpertTensors(Floats(e.features, n, p_.features), Floats(e.measurements, n, p_.measurements),
                     Floats(e.actions, n, kGailAction));
  }

  void Act(Rollout* r, uint64_t seed) override {
    torch::NoGradGuard no_grad;
    const int64_t n = static_cast<int64_t>(r->features.size() / p_.features);
    const torch::Tensor f = Floats(r->features, n, p_.features),
                        m = Floats(r->measurements, n, p_.measurements);
    torch::Generator gen = at::detail::createCPUGenerator(seed);
    const torch::Tensor mean = p_.Mean(f, m);
    const torch::Tensor a = mean + torch::exp(p_.log_std) * torch::randn({n, kGailAction}, gen);
    r->actions = Values(a);
    r->log_probs = Values(p_.LogProb(a, mean));
    r->values = Values(p_.Value(f, m));
    r->feature_size = p_.features, r->measurement_size = p_.measurements;
    r->penalties.resize(static_cast<size_t>(n), 0.0f);
  }

  std::vector<float> Mean(const Rollout& r) override {
    torch::NoGradGuard no_grad;
    const int64_t n = static_cast<int64_t>(r.features.size() / p_.features);
    return Values(p_.Mean(Floats(r.features, n, p_.features), Floats(r.measurements, n, p_.measurements)));
  }

  void Update(const std::vector<Rollout>& rollouts, uint64_t seed, GailIterationLog* log) override {
    if (!expert_in_.defined()) throw std::logic_error("gail: Update before the expert's pairs");
    // small networks: one thread is as fast as two, and a parallel region's spinning threads lose
    // much time when another process takes a core (an update measured 20x slower so)
    TorchSetThreads(1);
    const Steps s = Gather(rollouts, p_.features, p_.measurements);
    if (s.size() < 2)
      throw InputError("gail: an iteration of fewer than 2 steps (are the episodes ending at once?)");
    torch::Generator gen = at::detail::createCPUGenerator(seed);
    const torch::Tensor policy_in = DiscInput(s.features, s.measurements, s.actions);
    TrainDiscriminator(policy_in, gen, log);
    torch::Tensor rewards;
    {
      torch::NoGradGuard no_grad;
      // D's accuracies after its update: this iteration's pairs, as many of the expert's
      log->d_acc_policy = disc_->forward(policy_in).lt(0).to(torch::kFloat64).mean().item<double>();
      const torch::Tensor e = expert_in_.index_select(0, torch::randint(expert_in_.size(0), {s.size()}, gen));
      log->d_acc_expert = disc_->forward(e).gt(0).to(torch::kFloat64).mean().item<double>();
      // the reward -log(1 - D(s, a)) = softplus(logit), and the infractions' cost
      rewards = torch::softplus(disc_->forward(policy_in).squeeze(1));
      log->mean_reward = rewards.mean().item<double>();
      rewards = rewards - o_.env_reward * s.penalties;
    }
    torch::Tensor advantages, returns;
    Advantages(s, NormaliseRewards(s, rewards), &advantages, &returns);
    Ppo(s, advantages, returns, gen, log);
  }

  void Save(const std::string& path, const std::map<std::string, std::string>& meta) override {
    torch::serialize::OutputArchive a, student, value, disc, po, dopt;
    a.write("gail.format", torch::IValue(std::string(kStateFormat)));
    WriteStudent(p_.net, p_.config, &student);
    a.write("student", student);
    a.write("log_std", p_.log_std.detach());
    p_.value->save(value);
    a.write("value", value);
    disc_->save(disc);
    a.write("disc", disc);
    policy_opt_->save(po);
    a.write("policy_opt", po);
    disc_opt_->save(dopt);
    a.write("disc_opt", dopt);
    a.write("return_rms", return_rms_);
    for (const auto& [k, v] : meta) a.write("meta." + k, torch::IValue(v));
    SaveArchive(a, path, "the GAIL state");
  }

  void SaveStudent(const std::string& path, const std::map<std::string, std::string>& info) override {
    StudentConfig c = p_.config;
    c.method = "gail";
    c.info = info;
    learn::SaveStudent(p_.net, c, path);
  }

 private:
  void SetExpertTensors(const torch::Tensor& f, const torch::Tensor& m, const torch::Tensor& a) {
    if (f.size(1) != p_.features || m.size(1) != p_.measurements) {
      throw InputError("gail: the expert's pairs have features of another student");
    }
    expert_f_ = f, expert_m_ = m, expert_a_ = a;
    torch::NoGradGuard no_grad;
    expert_in_ = DiscInput(f, m, a);
  }

  // D's input: the state as the value head reads it and the waypoints in the heads' units
  torch::Tensor DiscInput(const torch::Tensor& f, const torch::Tensor& m, const torch::Tensor& a) const {
    return torch::cat({p_.State(f, m), a / kWaypointScale_m}, 1).detach();
  }

  // binary cross-entropy, expert 1 and policy 0 (Kostrikov's GAIL: the sum of both means), with
  // a gradient penalty on points between them (Gulrajani et al.'s, as Kostrikov's); more epochs in
  // the first iterations (Kostrikov's warm-up)
  void TrainDiscriminator(const torch::Tensor& policy_in, torch::Generator& gen, GailIterationLog* log) {
    const int64_t n = policy_in.size(0);
    double sum = 0;
    int64_t count = 0;
    const bool warmup = log->env_steps - log->steps < o_.d_warmup_steps;  // the steps before this iteration's
    const int epochs = warmup ? o_.d_warmup_epochs : o_.d_epochs;
    for (int e = 0; e < epochs; ++e) {
      const torch::Tensor perm = torch::randperm(n, gen);
      for (int64_t b = 0; b < n; b += o_.d_batch) {
        const torch::Tensor idx = perm.slice(0, b, std::min(n, b + o_.d_batch));
        const torch::Tensor p = policy_in.index_select(0, idx);
        const torch::Tensor x =
            expert_in_.index_select(0, torch::randint(expert_in_.size(0), {idx.size(0)}, gen));
        const torch::Tensor lp = disc_->forward(p), lx = disc_->forward(x);
        const torch::Tensor bce = torch::binary_cross_entropy_with_logits(lx, torch::ones_like(lx)) +
                                  torch::binary_cross_entropy_with_logits(lp, torch::zeros_like(lp));
        torch::Tensor loss = bce;
        if (o_.grad_penalty > 0) {
          const torch::Tensor alpha = torch::rand({idx.size(0), 1}, gen);
          const torch::Tensor mix = (alpha * x + (1 - alpha) * p).requires_grad_(true);
          const torch::Tensor out = disc_->forward(mix);
          const torch::Tensor g = torch::autograd::grad({out}, {mix}, {torch::ones_like(out)}, true, true)[0];
          loss = loss + o_.grad_penalty * (g.norm(2, 1) - 1).pow(2).mean();
        }
        CheckFinite(loss, "discriminator's");
        disc_opt_->zero_grad();
        loss.backward();
        disc_opt_->step();
        sum += bce.item<double>();
        ++count;
      }
    }
    log->d_loss = count ? sum / static_cast<double>(count) : 0.0;
  }

  // Stable-Baselines3's VecNormalize of rewards: each divided by the running standard deviation of
  // the discounted returns (updated with this iteration's); not clipped to +-10 as there: the
  // reward -log(1 - D) is positive, and where its returns vary little (short episodes) the clip
  // made every reward 10 and the advantages nothing
  torch::Tensor NormaliseRewards(const Steps& s, const torch::Tensor& rewards) {
    const torch::Tensor r = rewards.to(torch::kFloat64).contiguous();
    const double* rp = r.data_ptr<double>();
    std::vector<double> g(static_cast<size_t>(s.size()));
    for (const Steps::Episode& e : s.episodes) {
      double ret = 0;
      for (int64_t t = e.begin; t < e.begin + e.steps; ++t)
        g[static_cast<size_t>(t)] = ret = ret * o_.gamma + rp[t];
    }
    double mean = 0, m2 = 0;
    for (const double v : g) mean += v;
    mean /= static_cast<double>(g.size());
    for (const double v : g) m2 += (v - mean) * (v - mean);
    const double batch_var = m2 / static_cast<double>(g.size()), n = static_cast<double>(g.size());
    // RunningMeanStd.update_from_moments (Chan et al.'s parallel variance)
    double* rms = return_rms_.data_ptr<double>();
    const double delta = mean - rms[0], total = rms[2] + n;
    const double new_mean = rms[0] + delta * n / total;
    const double m = rms[1] * rms[2] + batch_var * n + delta * delta * rms[2] * n / total;
    rms[0] = new_mean, rms[1] = m / total, rms[2] = total;
    return rewards / std::sqrt(rms[1] + 1e-8);
  }

  // GAE(gamma, lambda) within each episode: its end is terminal, unless it was cut at max_steps
  // (then its last value stands for the next state's)
  void Advantages(const Steps& s, const torch::Tensor& rewards, torch::Tensor* advantages,
                  torch::Tensor* returns) {
    const torch::Tensor r = rewards.to(torch::kFloat32).contiguous(), v = s.values.contiguous();
    const float* rp = r.data_ptr<float>();
    const float* vp = v.data_ptr<float>();
    *advantages = torch::zeros({s.size()});
    float* ap = advantages->data_ptr<float>();
    for (const Steps::Episode& e : s.episodes) {
      const int64_t last = e.begin + e.steps - 1;
      double gae = 0;
      for (int64_t t = last; t >= e.begin; --t) {
        const double next = t < last ? vp[t + 1] : e.truncated ? vp[last] : 0.0;
        gae = rp[t] + o_.gamma * next - vp[t] + o_.gamma * o_.gae_lambda * gae;
        ap[t] = static_cast<float>(gae);
      }
    }
    *returns = *advantages + v;
  }

  // PPO's clipped surrogate, the value loss and the entropy bonus, ppo_epochs over the steps in
  // minibatches (advantages normalised a minibatch), gradients clipped to max_grad_norm
  void Ppo(const Steps& s, const torch::Tensor& advantages, const torch::Tensor& returns,
           torch::Generator& gen, GailIterationLog* log) {
    const int64_t n = s.size();
    std::vector<torch::Tensor> params;
    for (const auto& g : policy_opt_->param_groups())
      params.insert(params.end(), g.params().begin(), g.params().end());
    double pl_sum = 0, vl_sum = 0, kl_sum = 0, clip_sum = 0;
    int64_t count = 0;
    bool stop = false;  // Stable-Baselines3's target_kl: the update ends past 1.5 x target
    for (int e = 0; e < o_.ppo_epochs && !stop; ++e) {
      const torch::Tensor perm = torch::randperm(n, gen);
      for (int64_t b = 0; b < n && !stop; b += o_.minibatch) {
        const torch::Tensor idx = perm.slice(0, b, std::min(n, b + o_.minibatch));
        if (idx.size(0) < 2) continue;
        const torch::Tensor f = s.features.index_select(0, idx), m = s.measurements.index_select(0, idx);
        torch::Tensor adv = advantages.index_select(0, idx);
        adv = (adv - adv.mean()) / (adv.std() + 1e-8);
        const torch::Tensor log_ratio =
            p_.LogProb(s.actions.index_select(0, idx), p_.Mean(f, m)) - s.log_probs.index_select(0, idx);
        const torch::Tensor ratio = log_ratio.exp();
        const double kl = ((ratio - 1) - log_ratio).mean().item<double>();
        if (o_.target_kl > 0 && kl > 1.5 * o_.target_kl) {
          stop = true;
          break;
        }
        const torch::Tensor policy_loss =
            -torch::min(ratio * adv, ratio.clamp(1 - o_.clip, 1 + o_.clip) * adv).mean();
        const torch::Tensor value_loss = torch::mse_loss(p_.Value(f, m), returns.index_select(0, idx));
        const torch::Tensor loss = policy_loss + o_.value_coef * value_loss - o_.entropy_coef * p_.Entropy();
        CheckFinite(loss, "policy's");
        policy_opt_->zero_grad();
        loss.backward();
        torch::nn::utils::clip_grad_norm_(params, o_.max_grad_norm);
        policy_opt_->step();
        torch::NoGradGuard no_grad;
        pl_sum += policy_loss.item<double>(), vl_sum += value_loss.item<double>();
        kl_sum += kl;
        clip_sum += (ratio - 1).abs().gt(o_.clip).to(torch::kFloat64).mean().item<double>();
        ++count;
      }
    }
    const double c = static_cast<double>(std::max<int64_t>(1, count));
    log->policy_loss = pl_sum / c, log->value_loss = vl_sum / c;
    log->approx_kl = kl_sum / c, log->clip_fraction = clip_sum / c;
    torch::NoGradGuard no_grad;
    log->entropy = p_.Entropy().item<double>();
    log->std_m = p_.log_std.exp().mean().item<double>();
  }

  GailOptions o_;
  PolicyNets p_;
  nn::Sequential disc_{nullptr};
  std::unique_ptr<torch::optim::Adam> policy_opt_, disc_opt_;
  torch::Tensor return_rms_;  // float64 [3]: mean, var, count
  torch::Tensor expert_f_, expert_m_, expert_a_, expert_in_;
  std::map<std::string, std::string> meta_;
};

}  // namespace
}  // namespace roadschool::learn

using namespace roadschool::learn;
GailLearner* roadschool_torch_gail_learner(const GailOptions& options, const std::string& state) {
  return new TorchGailLearner(options, state);
}
Policy* roadschool_torch_gail_policy(const std::string& state, uint64_t seed, Rollout* record) {
  return new RolloutPolicy(state, seed, record);
}
