#pragma once
// The student network (learn/ internal; includes torch: keep it to model.cc
// and train.cc). An encoder in the style of the Nature DQN (8x8/4, 4x4/2,
// 3x3/2 convolutions with batch norm, and one more 3x3/2 on the full camera) over the frames, a small MLP
// over speed, target point and command, with the tele camera an encoder of its own (finer: the
// lights are a few pixels), and a head that regresses the waypoints (or proposes several, each
// with a logit). Inputs are normalised inside forward(), so callers pass raw uint8 images and SI
// measurements.

#include <torch/torch.h>

#include "frames.h"
#include "heads.h"
#include "privileged.h"
#include "roadschool/learn/dataset.h"
#include "roadschool/learn/student.h"

namespace roadschool::learn {

/// What the network says of a batch: the waypoints and, with auxiliary heads,
/// logits of the light ahead (4: none, red, amber, green), the teacher's reason
/// (kReasons) and whether the teacher means to stop (1).
/// And, in training with the BEV decoder, its logits [B, kBevTargets, kBevSize, kBevSize].
/// A multimodal head's proposals [B, M, K, 2] and their logits [B, M] (undefined with one mode);
/// then `waypoints` is the most probable proposal.
/// In training with the teacher's waypoints given, a generative head's loss (`loss`: gmm's
/// negative log-likelihood a value, cvae's L1 + KL, diffusion's noise MSE); then a diffusion
/// student's `waypoints` are undefined (they would need sampling).
/// The BEV teacher and its students: every command's waypoints [B, kCommands, K, 2] (`branches`,
/// of which `waypoints` is the sample's command's), a latent student's predicted teacher features
/// [B, kTeacherLatent] (`latent`), a perception student's BEV logits [B, C, rows, cols] (`teacher_bev`).
struct StudentOutput {
  torch::Tensor waypoints, light, reason, stop, bev, modes, mode_logits, loss, branches, latent, teacher_bev;
};
/// The measurements row the BEV teacher reads (speed, target point, command one-hot).
inline constexpr int kTeacherMeasurements = 3 + kCommands;
inline constexpr int kReasons = 8;

/// The measurements row's length: speed, target point, command one-hot, and the radar if the
/// student sees it.
inline int MeasurementSize(const StudentConfig& c) { return 3 + kCommands + (c.radar ? kRadarValues : 0); }

struct StudentNetImpl : torch::nn::Module {
  explicit StudentNetImpl(const StudentConfig& c) {
    namespace nn = torch::nn;
    head_kind = c.head;
    if (c.head == "bev-teacher") {  // the BEV teacher alone: no camera
      teacher = register_module("teacher", BevTeacher(Layout(c), c.channels, kTeacherMeasurements));
      return;
    }
    const int w = c.channels;
    // the first convolution sees one frame at a time (3 channels, shared weights); its outputs of
    // the frames go side by side into the second ("late fusion": over more than 8 input channels,
    // the first convolution is 4-6x slower in Debian's libtorch, docs/students.md)
    nn::Sequential layers(nn::Conv2d(nn::Conv2dOptions(3, w, 8).stride(4).padding(2)), nn::BatchNorm2d(w), nn::ReLU(),
                          nn::Conv2d(nn::Conv2dOptions(c.frames() * w, 2 * w, 4).stride(2).padding(1)),
                          nn::BatchNorm2d(2 * w), nn::ReLU(),
                          nn::Conv2d(nn::Conv2dOptions(2 * w, 4 * w, 3).stride(2).padding(1)),
                          nn::BatchNorm2d(4 * w), nn::ReLU());
    // the full camera (256 x 144) gets one more 3x3/2 convolution: its features are then as many as
    // half's (128 x 5 x 8), and so is the first dense layer (without it: 4.7 M parameters, 19 MB)
    if (c.width > kHalfWidth) {
      layers->push_back(nn::Conv2d(nn::Conv2dOptions(4 * w, 4 * w, 3).stride(2).padding(1)));
      layers->push_back(nn::BatchNorm2d(4 * w));
      layers->push_back(nn::ReLU());
    }
    layers->push_back(nn::Flatten());
    encoder = register_module("encoder", layers);
    frames = c.frames();
    const int64_t features = Encode(torch::zeros({1, 3 * c.frames(), c.height, c.width})).size(1);
    image_fc = register_module("image_fc", nn::Linear(features, kImageFeatures));
    register_module("dropout", dropout);
    measurement_fc = register_module("measurement_fc", nn::Linear(MeasurementSize(c), 64));
    int64_t joint = kImageFeatures + 64;
    if (c.tele) {
      // 128 x 72: 5x5/2 (a light's few pixels survive the first layer), then 3x3/2 three times: 8 x 5
      nn::Sequential t;
      const int in[] = {3, w / 2, w, 2 * w}, out[] = {w / 2, w, 2 * w, 2 * w};
      for (int i = 0; i < 4; ++i) {
        const int k = i == 0 ? 5 : 3;
        t->push_back(nn::Conv2d(nn::Conv2dOptions(in[i], out[i], k).stride(2).padding(k / 2)));
        t->push_back(nn::BatchNorm2d(out[i]));
        t->push_back(nn::ReLU());
      }
      t->push_back(nn::Flatten());
      tele_encoder = register_module("tele_encoder", t);
      const int64_t tele_features = tele_encoder->forward(torch::zeros({1, 3, kTeleHeight, kTeleWidth})).size(1);
      tele_fc = register_module("tele_fc", nn::Linear(tele_features, kTeleFeatures));
      joint += kTeleFeatures;
    }
    if (c.head == "latent" || c.head == "perception") {
      // the BEV teacher inside: its head (latent) or all of it (perception) drives
      teacher = register_module("teacher", BevTeacher(Layout(c), c.teacher_channels, kTeacherMeasurements));
      if (c.head == "latent") {
        latent_fc = register_module("latent_fc", nn::Sequential(nn::Linear(joint, 256), nn::ReLU(),
                                                                nn::Linear(256, kTeacherLatent)));
      } else {
        bev_predictor = register_module("bev_predictor", BevDecoder(joint, Layout(c)));
      }
    } else if (c.head == "gmm") {
      gmm = register_module("gmm", GmmHead(joint, c.modes));
    } else if (c.head == "cvae") {
      const int64_t map_channels = 4 * w;
      cvae = register_module("cvae", CvaeHead(joint, map_channels, features / map_channels, joint - 256, c.latent));
      kl_weight = c.kl_weight;
    } else if (c.head == "diffusion") {
      diffusion = register_module("diffusion", DiffusionHead(joint, c.diffusion_steps));
      sampler_steps = std::min(SamplerSettings{}.steps, c.diffusion_steps);
    } else {
      // M proposals of K waypoints, and with more than one, a logit each (lbc: a branch a command)
      modes = c.modes;
      const int64_t outputs =
          c.head == "branched" ? kCommands * 2 * kWaypoints : modes * 2 * kWaypoints + (modes > 1 ? modes : 0);
      head = register_module("head", nn::Sequential(nn::Linear(joint, 256), nn::ReLU(), nn::Linear(256, outputs)));
    }
    if (c.aux) aux = register_module("aux", nn::Linear(joint, kLights + kReasons + 1));
    if (c.bev_aux) {
      // joint features -> 32 x 6 x 6 -> three times (2x nearest upsampling, 3x3 conv) -> 48 x 48
      bev_fc = register_module("bev_fc", nn::Linear(joint, 32 * 6 * 6));
      nn::Sequential up;
      const int widths[] = {32, 16, 16, 8};
      for (int i = 0; i < 3; ++i) {
        up->push_back(
            nn::Upsample(nn::UpsampleOptions().scale_factor(std::vector<double>{2, 2}).mode(torch::kNearest)));
        up->push_back(nn::Conv2d(nn::Conv2dOptions(widths[i], widths[i + 1], 3).padding(1)));
        up->push_back(nn::BatchNorm2d(widths[i + 1]));
        up->push_back(nn::ReLU());
      }
      up->push_back(nn::Conv2d(nn::Conv2dOptions(widths[3], kBevTargets, 1)));
      bev_decoder = register_module("bev_decoder", up);
    }
    // the radar's values come normalised (MeasurementRow)
    if (c.radar) measurement_scale = torch::cat({measurement_scale, torch::ones({kRadarValues})});
    if (!c.speed_input) measurement_scale[0] = 0.0f;  // the speed's input is zero: the net never sees it
  }

  /// Normalised frames [B, 3F, H, W] to image features [B, D].
  torch::Tensor Encode(const torch::Tensor& x) {
    const int64_t b = x.size(0);
    torch::Tensor h = x.reshape({b * frames, 3, x.size(2), x.size(3)});
    int i = 0;
    for (auto& m : *encoder) {
      if (i++ == 3) h = h.reshape({b, -1, h.size(2), h.size(3)});  // frames side by side, oldest first
      h = m.forward(h);
    }
    return h;
  }

  /// uint8 images [B, 3F, H, W] to the network's input range, [-0.5, 0.5].
  static torch::Tensor Normalise(const torch::Tensor& images) { return images.to(torch::kFloat32).div(255.0).sub(0.5); }

  /// images: uint8 [B, 3F, H, W]; measurements: float [B, MeasurementSize] (speed m/s, target
  /// x, y m, command one-hot, the radar's normalised values); tele: uint8 [B, 3, kTeleHeight,
  /// kTeleWidth] (a tele student's; undefined otherwise). Returns waypoints [B, K, 2] in metres.
  StudentOutput forward(const torch::Tensor& images, const torch::Tensor& measurements,
                        const torch::Tensor& tele = {}) {
    return FromNormalised(Normalise(images), measurements, tele.defined() ? Normalise(tele) : tele);
  }
  /// What the heads see: the joint features [B, J] (image, measurements, tele), the image's last
  /// feature map [B, C, HW] and the joint features without the image's [B, J - 256].
  struct Features {
    torch::Tensor joint, map, extra, measurements;  // measurements: as given (unscaled)
  };
  Features Encoded(const torch::Tensor& x, const torch::Tensor& measurements, const torch::Tensor& tele) {
    Features out;
    out.measurements = measurements;
    const torch::Tensor e = Encode(x);
    if (cvae) out.map = e.view({e.size(0), cvae->map_proj->weight.size(1), -1});
    out.joint = Joint(ImageFeatures(e, tele), measurements, &out.extra);
    return out;
  }
  /// The camera's features from the encoder's output e (and the tele's, after them): what the
  /// layers above read of the pictures [B, kImageFeatures (+ kTeleFeatures)]. GAIL keeps them frozen.
  torch::Tensor ImageFeatures(const torch::Tensor& e, const torch::Tensor& tele) {
    const torch::Tensor f = dropout->forward(torch::relu(image_fc->forward(e)));
    if (!tele_encoder) return f;
    TORCH_CHECK(tele.defined(), "a tele student needs the tele camera");
    return torch::cat({f, dropout->forward(torch::relu(tele_fc->forward(tele_encoder->forward(tele))))}, 1);
  }
  /// ImageFeatures and the measurements to the joint features (the camera's, the measurements',
  /// the tele's); `extra`: those without the camera's.
  torch::Tensor Joint(const torch::Tensor& image, const torch::Tensor& measurements,
                      torch::Tensor* extra = nullptr) {
    torch::Tensor rest = torch::relu(measurement_fc->forward(measurements * measurement_scale));
    if (tele_encoder) rest = torch::cat({rest, image.slice(1, kImageFeatures)}, 1);
    if (extra) *extra = rest;
    return torch::cat({image.slice(1, 0, kImageFeatures), rest}, 1);
  }
  static constexpr int64_t kImageFeatures = 256, kTeleFeatures = 128;

  /// `teacher` [B, K, 2] (training): also the generative head's loss into `loss`.
  StudentOutput FromNormalised(const torch::Tensor& x, const torch::Tensor& measurements,
                               const torch::Tensor& tele = {}, const torch::Tensor& teacher = {}) {
    const Features feats = Encoded(x, measurements, tele);
    const torch::Tensor& joint = feats.joint;
    StudentOutput out;
    if (head_kind == "branched" || head_kind == "latent" || head_kind == "perception") {
      TeacherStudentHead(joint, measurements, &out);
    } else if (head_kind != "regression") {
      GenerativeHead(feats, teacher, &out);
    } else {
      RegressionHead(joint, &out);
    }
    AuxHeads(joint, &out);
    return out;
  }

  /// The BEV teacher alone: packed BEV cells int16 [B, rows, cols] and the measurements [B, 9] to
  /// its branches, its latent features and the waypoints of each sample's command.
  StudentOutput FromBev(const torch::Tensor& cells, const torch::Tensor& measurements) {
    StudentOutput out;
    const torch::Tensor m = measurements.slice(1, 0, kTeacherMeasurements);
    out.latent = teacher->Latent(UnpackBev(cells, teacher->channels));
    out.branches = teacher->Branches(out.latent, m * teacher_scale);
    out.waypoints = SelectCommand(out.branches, m);
    return out;
  }

  // lbc: a branch a command from the camera's features; latent: the teacher's features predicted,
  // through its head; perception: the BEV predicted, through the whole teacher (on its
  // probabilities)
  void TeacherStudentHead(const torch::Tensor& joint, const torch::Tensor& measurements, StudentOutput* out) {
    const torch::Tensor m = measurements.slice(1, 0, kTeacherMeasurements);
    if (head_kind == "branched") {
      out->branches = head->forward(joint).mul(10.0).view({-1, kCommands, kWaypoints, 2});
    } else if (head_kind == "latent") {
      out->latent = latent_fc->forward(joint);
      out->branches = teacher->Branches(torch::relu(out->latent), m * teacher_scale);
    } else {
      out->teacher_bev = bev_predictor->forward(joint);
      out->branches = teacher->Branches(teacher->Latent(torch::sigmoid(out->teacher_bev)), m * teacher_scale);
    }
    out->waypoints = SelectCommand(out->branches, m);
  }

  /// train() but the embedded teacher's batch norms stay in eval mode (frozen statistics)
  void TrainMode() {
    train();
    if (teacher && head_kind != "bev-teacher") teacher->eval();
  }

  static BevLayout Layout(const StudentConfig& c) {
    BevLayout l;
    if (!ParseBevLayout(c.bev_layout, &l)) throw InputError("bev layout '" + c.bev_layout + "' is not one this roadschool reads");
    return l;
  }

  void RegressionHead(const torch::Tensor& joint, StudentOutput* o) {
    StudentOutput& out = *o;
    const torch::Tensor h = head->forward(joint);
    if (modes == 1) {
      out.waypoints = h.mul(10.0).view({-1, kWaypoints, 2});
    } else {
      out.modes = h.slice(1, 0, modes * 2 * kWaypoints).mul(10.0).view({-1, modes, kWaypoints, 2});
      out.mode_logits = h.slice(1, modes * 2 * kWaypoints);
      const torch::Tensor best = out.mode_logits.argmax(1).view({-1, 1, 1, 1}).expand({-1, 1, kWaypoints, 2});
      out.waypoints = out.modes.gather(1, best).squeeze(1);
    }
  }

  // gmm: the likeliest component's mean drives; cvae: z = 0 (with the teacher's chunk: the
  // posterior's z, reparametrised, for the loss); diffusion: a sample of the default sampler
  void GenerativeHead(const Features& f, const torch::Tensor& teacher, StudentOutput* out) {
    if (gmm) {
      const auto [mean, log_sigma, logits] = gmm->forward(f.joint);
      out->modes = mean.mul(kWaypointScale_m);
      out->mode_logits = logits;
      const torch::Tensor best = logits.argmax(1).view({-1, 1, 1, 1}).expand({-1, 1, kWaypoints, 2});
      out->waypoints = out->modes.gather(1, best).squeeze(1);
      if (teacher.defined()) out->loss = -gmm->LogLikelihood(f.joint, teacher).mean() / kWaypointValues;
    } else if (cvae) {
      if (!teacher.defined()) {
        out->waypoints = cvae->Decode(torch::zeros({f.joint.size(0), cvae->latent}), f.map, f.extra);
        return;
      }
      // ACT's loss: L1 of the chunk (scaled units) + kl_weight x KL(q(z | a, o) || N(0, I)), summed over z
      const auto [mu, logvar] = cvae->Posterior(f.joint, teacher);
      const torch::Tensor z = mu + torch::exp(0.5 * logvar) * torch::randn_like(mu);
      out->waypoints = cvae->Decode(z, f.map, f.extra);
      const torch::Tensor kl = (-0.5 * (1 + logvar - mu * mu - logvar.exp())).sum(1).mean();
      out->loss = torch::l1_loss(out->waypoints, teacher) / kWaypointScale_m + kl_weight * kl;
    } else if (teacher.defined()) {
      out->loss = diffusion->Loss(teacher, f.joint);
    } else {
      out->waypoints = diffusion->Sample(f.joint, "ddim", sampler_steps, generator);
    }
  }

  /// k trajectories for each of the batch [B, k, K, 2] in metres: a regression's prediction (or its
  /// k likeliest proposals), a mixture's k likeliest means (sample: k draws), ACT's decoding of z = 0
  /// and then of z ~ N(0, I), k samples of the diffusion's sampler. Draws from `generator`.
  torch::Tensor Samples(const Features& f, int64_t k, const SamplerSettings& s) {
    const int64_t b = f.joint.size(0);
    StudentOutput o;
    if (head_kind == "branched" || head_kind == "latent" || head_kind == "perception") {
      TeacherStudentHead(f.joint, f.measurements, &o);
      return o.waypoints.unsqueeze(1).expand({b, k, kWaypoints, 2});
    }
    if (head_kind == "regression" || (gmm && !s.sample)) {
      if (head) RegressionHead(f.joint, &o);
      if (gmm) GenerativeHead(f, {}, &o);
      if (!o.modes.defined()) return o.waypoints.unsqueeze(1).expand({b, k, kWaypoints, 2});
      const int64_t m = o.modes.size(1);
      torch::Tensor order = o.mode_logits.argsort(1, true);  // likeliest first
      if (k > m) order = torch::cat({order, order.slice(1, m - 1, m).expand({b, k - m})}, 1);
      return o.modes.gather(1, order.slice(1, 0, k).view({b, k, 1, 1}).expand({b, k, kWaypoints, 2}));
    }
    if (gmm) {
      const auto [mean, log_sigma, logits] = gmm->forward(f.joint);
      const torch::Tensor pick = torch::multinomial(torch::softmax(logits, 1), k, true, generator);  // [B, k]
      const auto idx = pick.view({b, k, 1, 1}).expand({b, k, kWaypoints, 2});
      const torch::Tensor mu = mean.gather(1, idx), sigma = log_sigma.gather(1, idx).exp();
      return (mu + sigma * torch::randn(mu.sizes(), generator)).mul(kWaypointScale_m);
    }
    const auto repeat = [&](const torch::Tensor& t) { return t.repeat_interleave(k, 0); };
    if (cvae) {
      torch::Tensor z = torch::randn({b, k, cvae->latent}, generator);
      z.select(1, 0).zero_();
      return cvae->Decode(z.view({b * k, -1}), repeat(f.map), repeat(f.extra)).view({b, k, kWaypoints, 2});
    }
    return diffusion->Sample(repeat(f.joint), s.sampler, s.steps, generator).view({b, k, kWaypoints, 2});
  }

  void AuxHeads(const torch::Tensor& joint, StudentOutput* o) {
    StudentOutput& out = *o;
    if (aux) {
      const torch::Tensor a = aux->forward(joint);
      out.light = a.slice(1, 0, kLights);
      out.reason = a.slice(1, kLights, kLights + kReasons);
      out.stop = a.slice(1, kLights + kReasons, kLights + kReasons + 1).view({-1});
    }
    if (bev_decoder && is_training()) {
      out.bev = bev_decoder->forward(torch::relu(bev_fc->forward(joint)).view({-1, 32, 6, 6}));
    }
  }

  torch::nn::Sequential encoder{nullptr}, head{nullptr}, bev_decoder{nullptr}, tele_encoder{nullptr};
  GmmHead gmm{nullptr};
  CvaeHead cvae{nullptr};
  DiffusionHead diffusion{nullptr};
  BevTeacher teacher{nullptr};  // bev-teacher: the net; latent, perception: the teacher inside
  torch::nn::Sequential latent_fc{nullptr};
  BevDecoder bev_predictor{nullptr};
  // the BEV teacher's measurement scale (its own: a student without the speed input gives it the speed)
  torch::Tensor teacher_scale = torch::tensor({0.1f, 0.05f, 0.05f, 1.f, 1.f, 1.f, 1.f, 1.f, 1.f});
  std::string head_kind = "regression";
  double kl_weight = 10.0;
  int sampler_steps = 4;                                                   // diffusion: DDIM steps in forward()
  torch::Generator generator = at::detail::createCPUGenerator(1);  // the samplers' draws
  int64_t frames = 1, modes = 1;
  // speed /10, target /20, command one-hot as is (a constant, not a parameter: not in checkpoints)
  torch::Tensor measurement_scale = torch::tensor({0.1f, 0.05f, 0.05f, 1.f, 1.f, 1.f, 1.f, 1.f, 1.f});
  torch::nn::Linear image_fc{nullptr}, measurement_fc{nullptr}, aux{nullptr}, bev_fc{nullptr}, tele_fc{nullptr};
  torch::nn::Dropout dropout{torch::nn::DropoutOptions(0.3)};  // no parameters: old checkpoints load
};
TORCH_MODULE(StudentNet);

/// Measurements row: speed, target (clamped to +-60 m), command one-hot; with `radar` (null:
/// the student has none), each sector's nearness 1 - range / 60 m (0: nothing) and closing speed
/// / 10 m/s (clamped to +-3).
inline void MeasurementRow(float speed, const float target[2], int command, const float* radar, float* row) {
  row[0] = speed;
  row[1] = std::clamp(target[0], -60.0f, 60.0f);
  row[2] = std::clamp(target[1], -60.0f, 60.0f);
  for (int k = 0; k < kCommands; ++k) row[3 + k] = k == command ? 1.0f : 0.0f;
  if (!radar) return;
  for (int k = 0; k < kRadarValues / 2; ++k) {
    row[3 + kCommands + 2 * k] = 1.0f - std::clamp(radar[2 * k] / 60.0f, 0.0f, 1.0f);
    row[3 + kCommands + 2 * k + 1] = std::clamp(radar[2 * k + 1] / 10.0f, -3.0f, 3.0f);
  }
}

/// torch's and OpenBLAS's threads (student.h's SetThreads, inside the plugin).
void TorchSetThreads(int n);

/// Checkpoints: the network's parameters and buffers, and the config as strings.
void SaveStudent(StudentNet& net, const StudentConfig& config, const std::string& path);
StudentNet LoadStudentNet(const std::string& path, StudentConfig* config);
/// The same into or from an archive (a student inside another file: GAIL's state); `path` names
/// the file in errors.
void WriteStudent(StudentNet& net, const StudentConfig& config, torch::serialize::OutputArchive* archive);
StudentNet ReadStudent(torch::serialize::InputArchive& archive, const std::string& path,
                       StudentConfig* config);
/// Writes `archive` to a temporary beside `path`, then renames it; InputError naming the path
/// (and `what` it is) when it cannot.
void SaveArchive(torch::serialize::OutputArchive& archive, const std::string& path, const std::string& what);
/// A step's frames (oldest first), width x height x 3 each, as uint8 [1, 3F, H, W].
torch::Tensor Frames(const StudentInput& in, int width, int height);

}  // namespace roadschool::learn
