// roadschool train: behaviour cloning of the teacher's waypoints (torch).

#include <chrono>
#include <cmath>
#include <future>
#include <numeric>
#include <random>

#include "batch.h"
#include "frames.h"
#include "net.h"
#include "roadschool/planner/control.h"
#include "torch_plugin.h"

namespace roadschool::learn {
namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// the methods that learn from the BEV teacher (stage 2: a --teacher), and the teacher itself
bool Taught(const std::string& head) { return head == "branched" || head == "latent" || head == "perception"; }
bool IsBevTeacher(const std::string& head) { return head == "bev-teacher"; }

// the teacher means to stop: its mean speed to the second waypoint is below the follower's stop speed
bool StopLabel(const float* waypoints) {
  return std::hypot(waypoints[2], waypoints[3]) / (2.0 * kWaypointDt_s) < planner::WaypointFollower{}.stop_mps;
}

}  // namespace

Batch MakeBatch(const FrameSet& d, const StudentConfig& c, const std::vector<int64_t>& idx, size_t begin,
                size_t end) {
  const int64_t b = static_cast<int64_t>(end - begin), f = c.frames();
  const size_t bytes = static_cast<size_t>(d.width) * d.height * 3;
  std::vector<uint8_t> scratch;  // a compressed frame's full size, before halving
  Batch out;
  const bool camera = d.compressed || !d.images.empty();  // the BEV teacher's training loads none
  torch::Tensor raw = torch::empty({camera ? b : 0, f, d.height, d.width, 3}, torch::kUInt8);
  const int row = MeasurementSize(c);
  out.measurements = torch::empty({b, row});
  out.waypoints = torch::empty({b, kWaypoints, 2});
  out.light = torch::empty({b}, torch::kInt64);
  out.reason = torch::empty({b}, torch::kInt64);
  out.stop = torch::empty({b});
  uint8_t* img = raw.data_ptr<uint8_t>();
  float* m = out.measurements.data_ptr<float>();
  float* w = out.waypoints.data_ptr<float>();
  for (int64_t k = 0; k < b; ++k) {
    const int64_t i = idx[begin + k];
    // frames oldest first: t - H*gap, ..., t (clamped to the episode's first frame)
    for (int64_t j = 0; camera && j < f; ++j) {
      const int64_t src = std::max(d.first[i], i - (f - 1 - j) * c.history_gap);
      d.Image(src, img + (k * f + j) * bytes, &scratch);
    }
    MeasurementRow(d.speed[i], &d.target[2 * i], d.command[i], c.radar ? &d.radar[kRadarValues * i] : nullptr,
                   m + k * row);
    std::memcpy(w + k * 2 * kWaypoints, &d.waypoints[2 * kWaypoints * i], sizeof(float) * 2 * kWaypoints);
    out.light.data_ptr<int64_t>()[k] = std::clamp<int64_t>(d.light[i], 0, kLights - 1);
    out.reason.data_ptr<int64_t>()[k] = std::clamp<int64_t>(d.reason[i], 0, kReasons - 1);
    out.stop.data_ptr<float>()[k] = StopLabel(&d.waypoints[2 * kWaypoints * i]) ? 1.0f : 0.0f;
  }
  if (!d.bev.empty()) {
    torch::Tensor bev = torch::empty({b, kBevTargets, kBevSize, kBevSize}, torch::kUInt8);
    for (int64_t k = 0; k < b; ++k) {
      std::memcpy(bev.data_ptr<uint8_t>() + k * kBevTargetBytes, d.bev_target(idx[begin + k]), kBevTargetBytes);
    }
    out.bev = bev.to(torch::kFloat32);
  }
  if (!d.bev_bits.empty()) {
    const BevLayout& l = d.teacher_bev;
    out.cells = torch::empty({b, l.rows(), l.cols()}, torch::kInt16);
    for (int64_t k = 0; k < b; ++k) {
      std::memcpy(out.cells.data_ptr<int16_t>() + k * l.cells(), d.bev_cells(idx[begin + k]), 2 * l.cells());
    }
  }
  if (camera) out.images = raw.permute({0, 1, 4, 2, 3}).reshape({b, 3 * f, d.height, d.width}).contiguous();
  if (c.tele) {
    torch::Tensor tele = torch::empty({b, kTeleHeight, kTeleWidth, 3}, torch::kUInt8);
    for (int64_t k = 0; k < b; ++k) {
      std::memcpy(tele.data_ptr<uint8_t>() + k * kTeleBytes, d.tele_image(idx[begin + k]), kTeleBytes);
    }
    out.tele = tele.permute({0, 3, 1, 2}).contiguous();
  }
  return out;
}

namespace {

// Winner-takes-all over a multimodal head's proposals (multiple-choice learning):
// the proposal nearest the teacher's waypoints (L1) takes the loss, the others a share of
// kRelax (so that none is left never learning), and the logits learn which proposal won
torch::Tensor MultimodalLoss(const StudentOutput& y, const Batch& x) {
  constexpr double kRelax = 0.05;
  const torch::Tensor d = (y.modes - x.waypoints.unsqueeze(1)).abs().mean({2, 3});  // [B, M]
  const int64_t m = d.size(1);
  const torch::Tensor winner = d.detach().argmin(1);
  const torch::Tensor weight =
      torch::one_hot(winner, m).to(torch::kFloat32) * (1.0 - kRelax - kRelax / (m - 1)) + kRelax / (m - 1);
  return (d * weight).sum(1).mean() + 0.5 * torch::cross_entropy_loss(y.mode_logits, winner);
}

// L1 of the waypoints [m] (or the multimodal head's loss), plus the auxiliary heads'
// cross-entropies when the net has them
// (the BEV teacher's students learn from the teacher instead: Distill)
torch::Tensor Loss(const StudentOutput& y, const Batch& x, bool taught) {
  torch::Tensor loss = taught               ? torch::zeros({})
                       : y.loss.defined()   ? y.loss
                       : y.modes.defined()  ? MultimodalLoss(y, x)
                                            : torch::l1_loss(y.waypoints, x.waypoints);
  if (y.stop.defined()) {
    loss = loss + 0.2 * torch::cross_entropy_loss(y.light, x.light) +
           0.2 * torch::cross_entropy_loss(y.reason, x.reason) +
           0.5 * torch::binary_cross_entropy_with_logits(y.stop, x.stop);
  }
  if (y.bev.defined()) {
    // the map's things are few of its cells: each set cell weighs 4
    static const torch::Tensor kPositive = torch::full({1}, 4.0f);
    loss = loss + 0.5 * torch::binary_cross_entropy_with_logits(y.bev, x.bev, {}, kPositive);
  }
  return loss;
}

// the options' ranges; throws InputError naming the flags and their bounds
void CheckOptions(const TrainOptions& o) {
  if (o.data.empty()) throw InputError("train: give at least one --data folder");
  if (o.out.empty()) throw InputError("train: --out is required (e.g. models/bc.pt)");
  if (o.epochs < 1 || o.batch < 1 || !(o.lr > 0) || o.frame_stride < 1 || o.student.history < 0 ||
      o.student.history_gap < 1 || o.val_fraction < 0 || o.val_fraction >= 1 || o.student.modes < 1 ||
      o.student.modes > kMaxModes) {
    throw InputError("train: --epochs, --batch, --frame-stride, --history-gap must be >= 1, --lr > 0, "
                     "--history >= 0, --val-fraction in [0, 1), --modes in 1.." + std::to_string(kMaxModes));
  }
  const StudentConfig& s = o.student;
  if (s.head != "regression" && s.head != "gmm" && s.head != "cvae" && s.head != "diffusion" &&
      !IsBevTeacher(s.head) && !Taught(s.head)) {
    throw InputError("train: unknown head '" + s.head +
                     "' (regression, gmm, cvae, diffusion, bev-teacher, branched, latent, perception)");
  }
  if (Taught(s.head) && o.teacher.empty()) {
    throw InputError("train: --method " + s.method + " learns from a BEV teacher: give --teacher M.pt (roadschool "
                     "train --method bev-teacher)");
  }
  if (!Taught(s.head) && !o.teacher.empty()) {
    throw InputError("train: --teacher applies to --method lbc, latent and perception, not " + s.method);
  }

  if (s.latent < 1 || s.latent > 1024 || !(s.kl_weight >= 0) || s.diffusion_steps < 2 || s.diffusion_steps > 1000) {
    throw InputError("train: --latent must be in 1..1024, --kl-weight >= 0, --diffusion-steps in 2..1000");
  }
}

// every frame_stride-th frame of each episode, in train or, for every k-th episode, in val
// (k = 1 / val_fraction; at least one episode of two or more)
void SplitFrames(const FrameSet& d, const TrainOptions& o, int64_t episodes, std::vector<int64_t>* train,
                 std::vector<int64_t>* val) {
  const int k = o.val_fraction > 0 ? std::max(2, std::min(static_cast<int>(std::lround(1.0 / o.val_fraction)),
                                                          static_cast<int>(episodes)))
                                   : 0;
  for (int64_t i = 0; i < d.size(); ++i) {
    if ((i - d.first[i]) % o.frame_stride) continue;
    const bool held = k > 0 && episodes >= k && d.episode[i] % k == k - 1;
    (held ? val : train)->push_back(i);
  }
}

// a freshly initialised net of `config`, replaced by the --init checkpoint's when given (which must
// have the same architecture; else InputError)
StudentNet MakeNet(const TrainOptions& o, const StudentConfig& config) {
  StudentNet net(config);
  if (!o.init.empty()) {
    StudentConfig init;
    net = LoadStudentNet(o.init, &init);
    if (init.head != config.head) {
      const auto name = [](const std::string& h) { return h == "regression" ? std::string("bc") : h; };
      throw InputError(o.init + ": --init checkpoint is a " + name(init.head) + " student; this training needs a " +
                       name(config.head) + " one (or no --init)");
    }
    if (init.width != config.width || init.height != config.height || init.history != config.history ||
        init.history_gap != config.history_gap || init.channels != config.channels ||
        init.speed_input != config.speed_input || init.bev_aux != config.bev_aux ||
        init.radar != config.radar || init.tele != config.tele || init.modes != config.modes ||
        init.latent != config.latent || init.diffusion_steps != config.diffusion_steps ||
        init.bev_layout != config.bev_layout || init.teacher_channels != config.teacher_channels) {
      if (init.bev_layout != config.bev_layout) {
        throw InputError(o.init + ": --init checkpoint reads the BEV as " + init.bev_layout + ", the teacher " +
                         (o.teacher.empty() ? std::string("asked for") : o.teacher) + " as " + config.bev_layout);
      }
      throw InputError(o.init + ": --init checkpoint has another architecture (resolution/history/channels/"
                       "speed input/BEV decoder/radar/tele/modes) than asked");
    }
  }
  return net;
}

// Diffusion Policy's normaliser: the training waypoints' range a coordinate (x, y) maps to [-1, 1]
void SetWaypointRange(const FrameSet& d, const std::vector<int64_t>& train, DiffusionHeadImpl* head) {
  float low[2] = {1e30f, 1e30f}, high[2] = {-1e30f, -1e30f};
  for (const int64_t i : train) {
    for (int k = 0; k < kWaypoints; ++k) {
      for (int c = 0; c < 2; ++c) {
        const float v = d.waypoints[static_cast<size_t>(2 * kWaypoints * i + 2 * k + c)];
        low[c] = std::min(low[c], v), high[c] = std::max(high[c], v);
      }
    }
  }
  for (int c = 0; c < 2; ++c) {
    if (high[c] - low[c] < 1e-3f) low[c] -= 1.0f, high[c] += 1.0f;  // a constant coordinate
  }
  torch::NoGradGuard no_grad;
  head->low.copy_(torch::tensor({low[0], low[1]}));
  head->high.copy_(torch::tensor({high[0], high[1]}));
}

// the --teacher of a stage-2 method: a bev-teacher checkpoint (InputError naming the file and what
// it is otherwise); its layout and width go into the student's config
StudentNet LoadLabeller(const TrainOptions& o, StudentConfig* student) {
  StudentConfig tc;
  StudentNet teacher = LoadStudentNet(o.teacher, &tc);
  if (!IsBevTeacher(tc.head)) {
    throw InputError(o.teacher + ": --teacher is a " + tc.method + " checkpoint, not a bev-teacher (train one with "
                     "roadschool train --method bev-teacher)");
  }
  student->bev_layout = tc.bev_layout;
  student->teacher_channels = tc.channels;
  student->info["teacher"] = o.teacher;
  teacher->eval();
  for (torch::Tensor& p : teacher->parameters()) p.set_requires_grad(false);
  return teacher;
}

// a latent or perception student's teacher inside: the --teacher's parameters and statistics,
// frozen (latent with --finetune-head: its head trains on)
void EmbedTeacher(StudentNetImpl* labeller, bool fresh, const StudentConfig& c, StudentNetImpl* net) {
  if (!net->teacher) return;
  torch::NoGradGuard no_grad;
  if (fresh) {
    auto dst = net->teacher->named_parameters(), dst_buffers = net->teacher->named_buffers();
    for (const auto& p : labeller->teacher->named_parameters()) dst[p.key()].copy_(p.value());
    for (const auto& b : labeller->teacher->named_buffers()) dst_buffers[b.key()].copy_(b.value());
  }
  for (torch::Tensor& p : net->teacher->parameters()) p.set_requires_grad(false);
  if (c.head == "latent" && c.finetune_head) {
    for (torch::Tensor& p : net->teacher->HeadParameters()) p.set_requires_grad(true);
  }
}

// what the epochs of one training run share
struct Trainer {
  const TrainOptions* o;
  const FrameSet* d;
  const StudentConfig* config;
  StudentNetImpl* net;  // the net being trained
  torch::optim::AdamW* opt;
  std::mt19937_64* rng;  // the shuffles
  double* batch_s;       // [s] accumulates the time waiting for the loader thread
  double* loader_s;      // [s] accumulates the loader thread's time assembling batches
  StudentNetImpl* labeller = nullptr;  // the BEV teacher of a stage-2 method (frozen)
  torch::Tensor bev_positive;          // perception: each channel's weight of its set cells [C, 1, 1]
};

// perception: the share of set cells a BEV channel over the training frames; the decoder's last
// biases start at its log-odds (so that a rare channel starts rare) and its set cells weigh
// sqrt(unset / set), within 1..10 (so that a channel of a few cells, a car or a light, still learns)
torch::Tensor PerceptionWeights(const FrameSet& d, const std::vector<int64_t>& train, bool fresh, StudentNetImpl* net) {
  const int channels = d.teacher_bev.channels;
  std::vector<double> set(static_cast<size_t>(channels), 0.0);
  for (const int64_t i : train) {
    const uint16_t* c = d.bev_cells(i);
    for (size_t k = 0; k < d.teacher_bev.cells(); ++k) {
      for (int ch = 0; c[k] && ch < channels; ++ch) set[static_cast<size_t>(ch)] += (c[k] >> ch) & 1;
    }
  }
  const double total = static_cast<double>(train.size() * d.teacher_bev.cells());
  torch::Tensor weight = torch::ones({channels, 1, 1}), bias = torch::zeros({channels});
  for (int ch = 0; ch < channels; ++ch) {
    const double p = std::clamp(set[static_cast<size_t>(ch)] / total, 1e-4, 1 - 1e-4);
    weight[ch] = std::clamp(std::sqrt((1 - p) / p), 1.0, 10.0);
    bias[ch] = std::log(p / (1 - p));
  }
  if (fresh) {
    torch::NoGradGuard no_grad;
    auto& last = *net->bev_predictor->decoder->children().back()->as<torch::nn::Conv2d>();
    last.bias.copy_(bias);
  }
  return weight;
}

// a step's figures: the waypoints' L1 [m] to the planner's and the distillation term (NaN: none)
struct StepLoss {
  double l1 = 0, match = std::nan("");
};

// the distillation term of a stage-2 method, against the BEV teacher on the frame's BEV (no
// gradient into it): lbc, every command's branch (L1, m); latent, the teacher's latent features
// (MSE; with --finetune-head also the branches' L1); perception, the BEV itself (binary
// cross-entropy a cell and channel, set cells weighted as PerceptionWeights says)
torch::Tensor Distill(const Trainer& t, const StudentOutput& y, const Batch& x) {
  const std::string& head = t.config->head;
  if (head == "perception") {
    return torch::binary_cross_entropy_with_logits(y.teacher_bev, UnpackBev(x.cells, t.net->teacher->channels), {},
                                                   t.bev_positive);
  }
  StudentOutput label;
  {
    torch::NoGradGuard no_grad;
    label = t.labeller->FromBev(x.cells, x.measurements);
  }
  if (head == "branched") return torch::l1_loss(y.branches, label.branches);
  torch::Tensor loss = torch::mse_loss(y.latent, label.latent);
  if (t.config->finetune_head) loss = loss + torch::l1_loss(y.branches, label.branches);
  return loss;
}

// a step's loss was not finite (thrown by Step, reported by TorchTrain with the epoch and step)
struct Diverged {
  int epoch = 0;
  int64_t step = 0;
};

// one optimiser step of the BEV teacher: the frame's command's branch against the planner's waypoints
StepLoss BevTeacherStep(const Trainer& t, const Batch& x) {
  t.opt->zero_grad();
  const StudentOutput y = t.net->FromBev(x.cells, x.measurements);
  const torch::Tensor loss = torch::l1_loss(y.waypoints, x.waypoints);
  const double value = loss.item<double>();
  if (!std::isfinite(value)) throw Diverged{};
  loss.backward();
  t.opt->step();
  return {value, std::nan("")};
}

// one optimiser step on batch x, its images photometrically augmented; returns the waypoints' L1 [m]
// (and a stage-2 method's distillation term)
StepLoss Step(const Trainer& t, const Batch& x) {
  if (IsBevTeacher(t.config->head)) return BevTeacherStep(t, x);
  t.opt->zero_grad();
  // photometric augmentation, a draw a sample: contrast 0.6-1.4, brightness -0.25..0.15, a colour
  // cast of +-0.05 a channel (the same for every frame of its history); the geometry stays
  const int64_t n = x.images.size(0);
  const torch::Tensor gain = torch::empty({n, 1, 1, 1}).uniform_(0.6, 1.4);
  const int64_t frames = t.config->frames();
  const torch::Tensor bias = torch::empty({n, 1, 1, 1}).uniform_(-0.25, 0.15) +
                             torch::empty({n, 3, 1, 1}).uniform_(-0.05, 0.05).repeat({1, frames, 1, 1});
  const torch::Tensor input = StudentNetImpl::Normalise(x.images).mul(gain).add(bias);
  // the tele sees the same light and air as the front camera
  const torch::Tensor tele =
      t.config->tele ? StudentNetImpl::Normalise(x.tele).mul(gain).add(bias.slice(1, 0, 3)) : torch::Tensor();
  const bool generative = t.config->head != "regression";
  const StudentOutput y = t.net->FromNormalised(input, x.measurements, tele, generative ? x.waypoints : torch::Tensor());
  const bool taught = Taught(t.config->head);
  const torch::Tensor match = taught ? Distill(t, y, x) : torch::Tensor();
  const torch::Tensor loss = taught ? Loss(y, x, true) + match : Loss(y, x, false);
  const double value = loss.item<double>();
  if (!std::isfinite(value)) throw Diverged{};
  loss.backward();
  t.opt->step();
  // the waypoints' L1 [m] where the step predicts them (a diffusion student's: its loss)
  StepLoss out;
  out.l1 = y.waypoints.defined() ? torch::l1_loss(y.waypoints, x.waypoints).item<double>() : y.loss.item<double>();
  if (taught) out.match = match.item<double>();
  return out;
}

// epoch e (of o.epochs) over the shuffled training frames at its cosine-scheduled learning rate;
// its train loss and speed
EpochLog TrainEpoch(const Trainer& t, int e, std::vector<int64_t>* train, const TrainProgress& progress) {
  const TrainOptions& o = *t.o;
  const int64_t steps_per_epoch = (static_cast<int64_t>(train->size()) + o.batch - 1) / o.batch;
  // cosine schedule over the epochs
  const double lr = o.lr * 0.5 * (1 + std::cos(kPi * (e - 1) / o.epochs));
  for (auto& g : t.opt->param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr);
  std::shuffle(train->begin(), train->end(), *t.rng);
  t.net->TrainMode();
  double sum = 0, match = 0;
  int64_t seen = 0;
  const double te = Now();
  // the loader thread assembles (and with compressed frames, inflates) the next batch while this
  // one trains
  const auto range = [&](int64_t s) {
    const size_t b = static_cast<size_t>(s * o.batch);
    return std::pair<size_t, size_t>(b, std::min(train->size(), b + o.batch));
  };
  const auto load = [&](int64_t s) {
    return std::async(std::launch::async, [&t, train, r = range(s)] {
      const double t0 = Now();
      Batch x = MakeBatch(*t.d, *t.config, *train, r.first, r.second);
      *t.loader_s += Now() - t0;  // one loader at a time: the next starts after this one is taken
      return x;
    });
  };
  std::future<Batch> next = load(0);
  for (int64_t s = 0; s < steps_per_epoch; ++s) {
    const auto [b, end] = range(s);
    if (end - b < 2) break;  // batch norm needs two samples
    const double tb = Now();
    const Batch x = next.get();
    *t.batch_s += Now() - tb;  // the wait for the loader
    if (s + 1 < steps_per_epoch) next = load(s + 1);
    try {
      const StepLoss l = Step(t, x);
      sum += l.l1 * static_cast<double>(end - b);
      match += l.match * static_cast<double>(end - b);
    } catch (Diverged& d) {
      d.epoch = e, d.step = s + 1;
      throw;
    }
    seen += static_cast<int64_t>(end - b);
    if (progress) progress(e, s + 1, steps_per_epoch, sum / seen);
  }
  EpochLog log;
  log.epoch = e;
  log.train_loss = sum / std::max<int64_t>(1, seen);
  log.train_match = match / std::max<int64_t>(1, seen);  // NaN unless a stage-2 method
  log.images_per_s = seen / std::max(1e-9, Now() - te);
  return log;
}

// the validation frames' mean waypoint L1 and stop accuracy into log (NaN without frames or stop head)
void Validate(const Trainer& t, const std::vector<int64_t>& val, EpochLog* log) {
  t.net->eval();
  t.net->generator.set_current_seed(t.o->seed);  // a diffusion student's samples: the same every run
  if (val.empty()) {
    log->val_loss = std::nan("");
    return;
  }
  torch::NoGradGuard no_grad;
  const bool taught = Taught(t.config->head), perception = t.config->head == "perception";
  double vs = 0, stop_right = 0, match = 0;
  torch::Tensor both, either;  // perception: cells predicted and set, predicted or set, a channel
  for (size_t b = 0; b < val.size(); b += 256) {
    const size_t end = std::min(val.size(), b + 256);
    const Batch x = MakeBatch(*t.d, *t.config, val, b, end);
    const StudentOutput y = IsBevTeacher(t.config->head) ? t.net->FromBev(x.cells, x.measurements)
                                                         : t.net->forward(x.images, x.measurements, x.tele);
    vs += torch::l1_loss(y.waypoints, x.waypoints).item<double>() * static_cast<double>(end - b);
    if (y.stop.defined()) {
      stop_right += (y.stop.gt(0) == x.stop.gt(0.5)).sum().item<double>();
    }
    if (taught) match += Distill(t, y, x).item<double>() * static_cast<double>(end - b);
    if (perception) {
      const torch::Tensor p = y.teacher_bev.gt(0), truth = UnpackBev(x.cells, t.net->teacher->channels).gt(0.5);
      const torch::Tensor i = (p & truth).sum({0, 2, 3}).to(torch::kFloat64), u = (p | truth).sum({0, 2, 3}).to(torch::kFloat64);
      both = both.defined() ? both + i : i, either = either.defined() ? either + u : u;
    }
  }
  log->val_loss = vs / static_cast<double>(val.size());
  log->val_stop_accuracy = t.config->aux ? stop_right / static_cast<double>(val.size()) : std::nan("");
  if (taught) log->val_match = match / static_cast<double>(val.size());
  log->val_iou.clear();
  for (int64_t c = 0; perception && c < both.size(0); ++c) {
    const double u = either[c].item<double>();
    log->val_iou.push_back(u > 0 ? both[c].item<double>() / u : std::nan(""));
  }
}

// the run's facts the checkpoint keeps in its info: data, sizes, options, final losses, time
void RecordInfo(const TrainOptions& o, const TrainResult& r, int64_t frames, StudentConfig* config) {
  std::string data;
  for (const std::string& f : o.data) data += (data.empty() ? "" : ",") + f;
  config->info["data"] = data;
  config->info["episodes"] = std::to_string(r.episodes);
  config->info["frames"] = std::to_string(frames);
  config->info["train_samples"] = std::to_string(r.train_samples);
  config->info["val_samples"] = std::to_string(r.val_samples);
  config->info["epochs"] = std::to_string(o.epochs);
  config->info["batch"] = std::to_string(o.batch);
  config->info["lr"] = std::to_string(o.lr);
  config->info["seed"] = std::to_string(o.seed);
  config->info["frame_stride"] = std::to_string(o.frame_stride);
  config->info["init"] = o.init;
  config->info["train_loss"] = std::to_string(r.epochs.back().train_loss);
  config->info["val_loss"] = std::to_string(r.epochs.back().val_loss);
  config->info["val_stop_accuracy"] = std::to_string(r.epochs.back().val_stop_accuracy);
  config->info["train_s"] = std::to_string(r.train_s);
  const EpochLog& last = r.epochs.back();
  if (std::isfinite(last.val_match)) config->info["val_match"] = std::to_string(last.val_match);
  std::string iou;
  for (const double v : last.val_iou) iou += (iou.empty() ? "" : ",") + std::to_string(v);
  if (!iou.empty()) config->info["val_iou"] = iou;
}

}  // namespace

TrainResult TorchTrain(const TrainOptions& o, const TrainProgress& progress) {
  CheckOptions(o);
  TorchSetThreads(o.threads);
  torch::manual_seed(o.seed);
  TrainResult r;
  StudentConfig config = o.student;
  // a stage-2 method's teacher (its layout is the data's BEV's and the student's)
  StudentNet labeller = Taught(config.head) ? LoadLabeller(o, &config) : StudentNet(nullptr);
  if (IsBevTeacher(config.head)) {
    if (o.bev_pool != 1 && o.bev_pool != 2 && o.bev_pool != 4) throw InputError("train: --bev-pool must be 1, 2 or 4");
    config.bev_layout = DataBevLayout(o.data, o.bev_pool).Text();
  }
  BevLayout layout;
  const bool bev_input = IsBevTeacher(config.head) || Taught(config.head);
  if (bev_input) ParseBevLayout(config.bev_layout, &layout);
  const double t0 = Now();
  FrameSet d;
  try {
    d = LoadFrames(o.data, o.max_frames, config.width, config.height, config.bev_aux, config.radar, config.tele,
                   o.compressed_frames, bev_input ? &layout : nullptr, !IsBevTeacher(config.head));
  } catch (const InputError& e) {
    if (!Taught(config.head)) throw;
    throw InputError(std::string(e.what()) + " [the teacher: " + o.teacher + "]");
  }
  r.load_s = Now() - t0;
  r.episodes = static_cast<int64_t>(d.episode_files.size());
  r.dataset_mb = (d.image_bytes() + d.tele.size() + d.bev.size() + 2.0 * d.bev_bits.size() +
                  4.0 * (d.speed.size() * 3 + d.waypoints.size())) /
                 1e6;

  std::vector<int64_t> train, val;
  SplitFrames(d, o, r.episodes, &train, &val);
  if (train.empty()) throw InputError("train: no training frames in " + o.data.front());
  r.train_samples = static_cast<int64_t>(train.size());
  r.val_samples = static_cast<int64_t>(val.size());

  StudentNet net = MakeNet(o, config);
  if (net->diffusion && o.init.empty()) SetWaypointRange(d, train, net->diffusion.get());
  if (labeller) EmbedTeacher(labeller.get(), o.init.empty(), config, net.get());
  torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(o.lr).weight_decay(1e-4));
  std::mt19937_64 rng(o.seed);
  Trainer t{&o, &d, &config, net.get(), &opt, &rng, &r.batch_s, &r.loader_s, labeller ? labeller.get() : nullptr, {}};
  if (net->bev_predictor) t.bev_positive = PerceptionWeights(d, train, o.init.empty(), net.get());
  if (labeller) Validate(t, val, &r.before);  // where a stage-2 student starts from
  const double t1 = Now();
  for (int e = 1; e <= o.epochs; ++e) {
    EpochLog log;
    try {
      log = TrainEpoch(t, e, &train, progress);
    } catch (const Diverged& dv) {
      throw InputError("train: the loss is not finite at epoch " + std::to_string(dv.epoch) + ", step " +
                       std::to_string(dv.step) + " (the run diverged: try a lower --lr); " +
                       (e > 1 ? o.out + " keeps epoch " + std::to_string(e - 1) + "'s model" : o.out + " was not written"));
    }
    Validate(t, val, &log);
    log.elapsed_s = Now() - t1;
    r.epochs.push_back(log);
    r.train_s = Now() - t1;
    // the last good model after every epoch (temp + rename), so that a run that diverges keeps it
    StudentConfig saved = config;
    RecordInfo(o, r, d.size(), &saved);
    SaveStudent(net, saved, o.out);
  }
  return r;
}

}  // namespace roadschool::learn

namespace roadschool::learn {

double TorchMeasureTrain(const StudentConfig& c, int batch, int steps, int threads) {
  TorchSetThreads(threads);
  torch::manual_seed(1);
  StudentNet net(c);
  net->train();
  torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(1e-3));
  const torch::Tensor images = torch::randint(0, 256, {batch, 3 * c.frames(), c.height, c.width}).to(torch::kUInt8);
  const torch::Tensor m = torch::rand({batch, MeasurementSize(c)}), w = torch::randn({batch, kWaypoints, 2});
  const torch::Tensor tele =
      c.tele ? torch::randint(0, 256, {batch, 3, kTeleHeight, kTeleWidth}).to(torch::kUInt8) : torch::Tensor();
  double t0 = 0;
  for (int s = -2; s < steps; ++s) {  // two warm-up steps
    if (s == 0) t0 = Now();
    opt.zero_grad();
    const bool generative = c.head != "regression";
    const StudentOutput y = net->FromNormalised(StudentNetImpl::Normalise(images), m,
                                                tele.defined() ? StudentNetImpl::Normalise(tele) : tele,
                                                generative ? w : torch::Tensor());
    (generative ? y.loss : torch::l1_loss(y.waypoints, w)).backward();
    opt.step();
  }
  return static_cast<double>(batch) * steps / (Now() - t0);
}

namespace {

// the open-loop metrics' sums over a batch: samples [B, n, K, 2] against the teacher's [B, K, 2]
void AddOpenLoop(const torch::Tensor& samples, const torch::Tensor& teacher, OpenLoopResult* r) {
  const torch::Tensor d = (samples - teacher.unsqueeze(1)).norm(2, 3);  // [B, n, K] metres
  const torch::Tensor ade = d.mean(2), fde = d.select(2, kWaypoints - 1);
  for (size_t i = 0; i < r->ks.size(); ++i) {
    const int64_t k = r->ks[i];
    r->min_ade_m[i] += std::get<0>(ade.slice(1, 0, k).min(1)).sum().item<double>();
    r->min_fde_m[i] += std::get<0>(fde.slice(1, 0, k).min(1)).sum().item<double>();
  }
}

}  // namespace

OpenLoopResult TorchOpenLoop(const OpenLoopOptions& o) {
  if (o.data.empty()) throw InputError("eval-open-loop: give at least one --data folder");
  if (o.ks.empty() || o.frame_stride < 1 || o.batch < 1) {
    throw InputError("eval-open-loop: --k needs at least one value, --frame-stride and --batch must be >= 1");
  }
  for (int k : o.ks) {
    if (k < 1 || k > 64) throw InputError("eval-open-loop: --k values must be in 1..64");
  }
  TorchSetThreads(o.threads);
  const double t0 = Now();
  std::string path;
  const SamplerSettings settings = ParseStudentSpec(o.model, &path);
  StudentConfig config;
  StudentNet net = LoadStudentNet(path, &config);
  CheckSamplerSettings(settings, config, path);
  net->eval();
  net->generator.set_current_seed(o.seed);
  // the BEV teacher reads the frames' BEV (and no camera)
  const bool bev = IsBevTeacher(config.head);
  BevLayout layout;
  if (bev) ParseBevLayout(config.bev_layout, &layout);
  const FrameSet d = LoadFrames(o.data, o.max_frames, config.width, config.height, false, config.radar, config.tele,
                                false, bev ? &layout : nullptr, !bev);
  std::vector<int64_t> frames;
  for (int64_t i = 0; i < d.size(); ++i) {
    if ((i - d.first[i]) % o.frame_stride == 0) frames.push_back(i);
  }
  if (frames.empty()) throw InputError("eval-open-loop: no frames in " + o.data.front());
  OpenLoopResult r;
  r.head = config.head;
  r.ks = o.ks;
  r.min_ade_m.assign(o.ks.size(), 0.0), r.min_fde_m.assign(o.ks.size(), 0.0);
  r.nll = config.head == "gmm" ? 0.0 : std::nan("");
  const int64_t kmax = *std::max_element(o.ks.begin(), o.ks.end());
  torch::NoGradGuard no_grad;
  for (size_t b = 0; b < frames.size(); b += static_cast<size_t>(o.batch)) {
    const Batch x = MakeBatch(d, config, frames, b, std::min(frames.size(), b + o.batch));
    if (bev) {
      AddOpenLoop(net->FromBev(x.cells, x.measurements).waypoints.unsqueeze(1).expand({-1, kmax, kWaypoints, 2}),
                  x.waypoints, &r);
      continue;
    }
    const StudentNetImpl::Features f = net->Encoded(StudentNetImpl::Normalise(x.images), x.measurements,
                                                    config.tele ? StudentNetImpl::Normalise(x.tele) : x.tele);
    AddOpenLoop(net->Samples(f, kmax, settings), x.waypoints, &r);
    if (net->gmm) {
      // the density of the scaled coordinates, in metres: log p_m(x) = log p(x / s) - 16 log s
      r.nll -= (net->gmm->LogLikelihood(f.joint, x.waypoints) - kWaypointValues * std::log(kWaypointScale_m))
                   .sum()
                   .item<double>();
    }
  }
  r.frames = static_cast<int64_t>(frames.size());
  for (size_t i = 0; i < o.ks.size(); ++i) r.min_ade_m[i] /= r.frames, r.min_fde_m[i] /= r.frames;
  r.nll /= static_cast<double>(r.frames);
  r.seconds = Now() - t0;
  return r;
}

void TorchWriteUntrained(const StudentConfig& c, uint64_t seed, const std::string& path) {
  torch::manual_seed(seed);
  StudentNet net(c);
  StudentConfig config = c;
  config.info["note"] = "untrained (random parameters)";
  SaveStudent(net, config, path);
}

}  // namespace roadschool::learn

using namespace roadschool::learn;
void roadschool_torch_train(const TrainOptions& options, const TrainProgress& progress, TrainResult* out) {
  *out = TorchTrain(options, progress);
}
double roadschool_torch_measure_train(const StudentConfig& config, int batch, int steps, int threads) {
  return TorchMeasureTrain(config, batch, steps, threads);
}
void roadschool_torch_open_loop(const OpenLoopOptions& options, OpenLoopResult* out) { *out = TorchOpenLoop(options); }
void roadschool_torch_write_untrained(const StudentConfig& config, uint64_t seed, const std::string& path) {
  TorchWriteUntrained(config, seed, path);
}
