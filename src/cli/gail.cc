// roadschool gail (and the hidden gail-worker): GAIL's options, its CSV log and learning curve
// beside OUT. The run is learn::RunGail (docs/students.md, "GAIL").

#include "roadschool/learn/gail.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "roadschool/core/timer.h"
#include "roadschool/io/image.h"
#include "verbs.h"

namespace roadschool::cli {
namespace fs = std::filesystem;

namespace {

// OUT.csv (every iteration so far) and OUT.curve.png: DS and D's accuracies [%] against env steps
void WriteGailReport(const std::string& out, const std::vector<learn::GailIterationLog>& logs) {
  const std::string csv = Replace(out, ".csv"), png = Replace(out, ".curve.png");
  {
    std::ofstream f(csv + ".tmp");
    f << learn::GailCsv(logs);
    if (!f) throw InputError(csv + ": cannot write the GAIL log");
  }
  fs::rename(csv + ".tmp", csv);
  io::Series ds{"mean DS", {}, {}}, expert{"D acc. expert %", {}, {}}, policy{"D acc. policy %", {}, {}};
  for (const learn::GailIterationLog& l : logs) {
    const double x = static_cast<double>(l.env_steps);
    ds.x.push_back(x), ds.y.push_back(l.mean_ds);
    expert.x.push_back(x), expert.y.push_back(100.0 * l.d_acc_expert);
    policy.x.push_back(x), policy.y.push_back(100.0 * l.d_acc_policy);
  }
  io::WriteLineChart(png, "GAIL: " + fs::path(out).filename().string(), "environment steps",
                     {ds, expert, policy});
}

}  // namespace

Verb AddGail(CLI::App& app) {
  auto o = std::make_shared<learn::GailOptions>();
  Verb v;
  v.command = app.add_subcommand("gail",
                                 "GAIL: the policy drives in closed loop, a discriminator tells its "
                                 "(state, action) pairs from the teacher's, PPO improves it");
  CLI::App* c = v.command;
  c->add_option("--suite", o->suite_file, "the suite whose routes the policy drives (cycled)")
      ->capture_default_str();
  c->add_option("--data", o->data,
                "the teacher's demonstrations: roadschool collect folder(s) or .h5 episodes");
  c->add_option("--init", o->init, "the BC student the policy starts from (roadschool train --method bc)");
  c->add_option("--out", o->out, "the student checkpoint, after every iteration (e.g. models/gail.pt)");
  c->add_option("--work", o->work,
                "the run's folder: its state and rollouts (default: OUT without .pt + _gail)");
  c->add_flag("--resume", o->resume,
              "refuse to start unless the work folder holds a run (one is resumed anyway when it does)");
  c->add_option("--env-steps", o->env_steps, "stop once the rollouts have driven this many steps")
      ->capture_default_str();
  c->add_option("--iterations", o->iterations, "stop after this many iterations (0: no limit)")
      ->capture_default_str();
  c->add_option("--episodes", o->episodes,
                "rollout episodes an iteration (routes cycled, a new seed each round)")
      ->capture_default_str();
  c->add_option("--max-steps", o->max_steps, "steps an episode at most (0: to its route's end)")
      ->capture_default_str();
  c->add_option("--jobs", o->jobs, "rollout worker processes at once")->capture_default_str();
  c->add_option("--env-reward", o->env_reward,
                "W: the reward also has -W x each step's infractions (the Leaderboard's penalties; 0: off)")
      ->capture_default_str();
  c->add_option("--init-std", o->init_std_m,
                "the policy's standard deviation a waypoint coordinate at the start [m]")
      ->capture_default_str();
  c->add_option("--gamma", o->gamma, "PPO: discount a step (20 Hz)")->capture_default_str();
  c->add_option("--gae-lambda", o->gae_lambda, "PPO: GAE's lambda")->capture_default_str();
  c->add_option("--clip", o->clip, "PPO: the ratio's clip range")->capture_default_str();
  c->add_option("--lr", o->lr, "PPO: Adam's learning rate of the value head and the log-std")
      ->capture_default_str();
  c->add_option("--head-lr", o->head_lr, "PPO: Adam's learning rate of the student's head (pretrained by BC)")
      ->capture_default_str();
  c->add_option("--ppo-epochs", o->ppo_epochs, "PPO: passes over an iteration's steps")
      ->capture_default_str();
  c->add_option("--minibatch", o->minibatch, "PPO: steps a gradient step")->capture_default_str();
  c->add_option("--value-coef", o->value_coef, "PPO: the value loss's weight")->capture_default_str();
  c->add_option("--entropy-coef", o->entropy_coef, "PPO: the entropy bonus's weight")->capture_default_str();
  c->add_option("--max-grad-norm", o->max_grad_norm, "PPO: gradients clipped to this norm")
      ->capture_default_str();
  c->add_option("--target-kl", o->target_kl,
                "PPO: an update stops once a minibatch's approximate KL passes 1.5 x this (0: never)")
      ->capture_default_str();
  c->add_option("--d-lr", o->d_lr, "discriminator: Adam's learning rate")->capture_default_str();
  c->add_option("--d-epochs", o->d_epochs, "discriminator: passes over an iteration's steps")
      ->capture_default_str();
  c->add_option(
       "--d-warmup-steps", o->d_warmup_steps,
       "discriminator: the iterations that start before this many env steps train it --d-warmup-epochs")
      ->capture_default_str();
  c->add_option("--d-warmup-epochs", o->d_warmup_epochs, "discriminator: its epochs in those iterations")
      ->capture_default_str();
  c->add_option("--d-batch", o->d_batch, "discriminator: policy (and as many expert) pairs a step")
      ->capture_default_str();
  c->add_option("--grad-penalty", o->grad_penalty, "discriminator: the gradient penalty's weight (0: none)")
      ->capture_default_str();
  c->add_option("--expert-stride", o->expert_stride,
                "every n-th frame of the demonstrations is an expert pair")
      ->capture_default_str();
  c->add_option("--max-expert-frames", o->max_expert_frames, "at most this many expert pairs (0: all)")
      ->capture_default_str();
  c->add_option("--seed", o->seed, "the policy's noise and the minibatches")->capture_default_str();
  c->add_option("--threads", o->threads,
                "torch threads computing the expert's features (the updates use one)")
      ->capture_default_str();
  v.run = [o] {
    o->exe = fs::canonical("/proc/self/exe").string();
    o->suite_file = DataFile(o->suite_file);
    const Timer clock;
    const int rc = learn::RunGail(
        *o, [o](const std::vector<learn::GailIterationLog>& logs) { WriteGailReport(o->out, logs); });
    std::printf("gail: %.0f s; the student: %s (drive it as student:%s), log %s, curve %s\n", clock.Seconds(),
                o->out.c_str(), o->out.c_str(), Replace(o->out, ".csv").c_str(),
                Replace(o->out, ".curve.png").c_str());
    return rc;
  };
  return v;
}

Verb AddGailWorker(CLI::App& app) {
  auto o = std::make_shared<learn::GailWorkerOptions>();
  Verb v;
  v.command = app.add_subcommand("gail-worker", "");  // empty description: hidden, gail runs it
  v.command->add_option("--suite", o->suite_file)->required();
  v.command->add_option("--state", o->state)->required();
  v.command->add_option("--out", o->out)->required();
  v.command->add_option("--route-index", o->route_index)->required();
  v.command->add_option("--repetition", o->repetition)->required();
  v.command->add_option("--index", o->index)->required();
  v.command->add_option("--max-steps", o->max_steps);
  v.command->add_option("--seed", o->noise_seed)->required();
  v.run = [o] { return learn::RunGailWorker(*o); };
  return v;
}

}  // namespace roadschool::cli
