// roadschool collect: teacher demonstrations, one HDF5 file per episode plus a
// manifest (docs/datasets.md). Options here; the collection is learn::RunCollect.

#include <filesystem>
#include <memory>
#include <vector>

#include "roadschool/io/suite.h"
#include "roadschool/io/video.h"
#include "roadschool/learn/collect.h"
#include "verbs.h"

namespace roadschool::cli {
namespace {

struct CollectArgs {
  learn::CollectOptions o;
  std::string conditions, route, video;  // a worker's route and video
  std::string shard;                     // i/N
  int repetition = 0, parent = 0;        // a worker's repetition, and the collect that runs it
};

void AddCollectOptions(CLI::App* c, CollectArgs* a) {
  learn::CollectConfig& k = a->o.config;
  c->add_option("--suite", k.suite_file, "suite file, e.g. scenarios/train.yaml")->required();
  c->add_option("--agent", k.agent, "the demonstrator (teacher)")->capture_default_str();
  c->add_option("--out", a->o.out, "dataset folder, new or empty, e.g. data/train")->required();
  c->add_flag("--resume", a->o.resume,
              "finish a collect that was stopped: keep its finished episodes, redo the rest (same options)");
  c->add_option("--shard", a->shard,
                "collect the slice i/N of the episodes into the folder the other shards write into "
                "(a cluster's array job); then --merge");
  c->add_flag("--merge", a->o.merge,
              "write the manifest of a collect split into shards, once all are done (the shards' options)");
  c->add_option("--max-steps", k.max_steps, "at most this many steps a route (0: to its end)");
  c->add_option("--jobs", a->o.jobs, "worker processes at once (one episode each)")->capture_default_str();
  c->add_option("--repetitions", k.repetitions, "episodes of every route, seed + repetition as eval's")
      ->capture_default_str();
  c->add_option("--noise", k.noise,
                "probability a second of a 0.5-1.5 s perturbation of the executed controls (0: off); "
                "the labels stay the teacher's")
      ->capture_default_str();
  c->add_option("--conditions", a->conditions,
                "visual conditions, e.g. clear_noon,night,rain, cycled over the episodes (default: each route's own)");
  c->add_option("--driver", k.driver,
                "DAgger: this agent drives (e.g. student:models/bc.pt) while the teacher labels every step");
  c->add_option("--beta", k.beta, "DAgger: the teacher's share of the driving (drawn a second at a time)")
      ->capture_default_str();
  c->add_option("--beta-seed", k.beta_seed, "DAgger: seed of those draws (the round)")->capture_default_str();
  c->add_option("--videos", a->o.videos_dir, "also a video of every episode here (ROUTE_repK.mp4)");
  c->add_option("--route", a->route, "")->group("");            // a worker's route (collect runs it)
  c->add_option("--repetition", a->repetition, "")->group("");  // and its repetition
  c->add_option("--parent", a->parent, "")->group("");          // the collect that started the worker
  c->add_option("--video", a->video, "")->group("");            // the worker's video
}

void CheckCollectArgs(const CollectArgs& a) {
  const learn::CollectConfig& k = a.o.config;
  if (k.agent != "teacher") throw InputError("collect: --agent must be teacher (the only agent that gives labels)");
  if (a.o.jobs < 1 || a.o.jobs > 256) throw InputError("collect: --jobs must be in [1, 256]");
  if (k.repetitions < 1 || k.repetitions > 100000) throw InputError("collect: --repetitions must be in [1, 100000]");
  if (!(k.noise >= 0.0 && k.noise <= 1.0)) {
    throw InputError("collect: --noise must be a probability a second, in [0, 1] (0: off)");
  }
  if (a.repetition < 0 || a.repetition >= k.repetitions) {
    throw InputError("collect: --repetition must be in [0, --repetitions)");
  }
  if (!(k.beta >= 0.0 && k.beta <= 1.0)) throw InputError("collect: --beta must be in [0, 1]");
  if (a.o.merge && !a.shard.empty())
    throw InputError("collect: --merge joins all the shards: give it no --shard");
  if (!k.driver.empty() && a.route.empty()) {
    // refused here, before any worker starts: an unknown agent, a missing model, a privileged agent
    // (but the learned BEV teacher, whose DAgger the planner labels)
    const std::unique_ptr<agents::Agent> probe = agents::MakeAgent(k.driver);
    const bool bev_teacher = k.driver.rfind("bev-teacher:", 0) == 0;
    agents::CheckTrack(*probe, bev_teacher ? agents::Track::kPrivileged : agents::Track::kSensors, k.driver);
  }
}

}  // namespace

Verb AddCollect(CLI::App& app) {
  auto a = std::make_shared<CollectArgs>();
  Verb v;
  v.command = app.add_subcommand("collect", "record teacher demonstrations: HDF5 episodes and a manifest");
  AddCollectOptions(v.command, a.get());
  v.run = [a] {
    CheckCollectArgs(*a);
    ParseShard(a->shard, &a->o.shard_index, &a->o.shard_count);
    a->o.config.conditions = learn::ParseConditions(a->conditions);
    const io::Suite suite = io::LoadSuite(DataFile(a->o.config.suite_file));
    a->o.config.suite_file = suite.file;
    if (a->route.empty()) {
      io::PrintWarnings(suite);
      a->o.exe = std::filesystem::canonical("/proc/self/exe").string();
      return learn::RunCollect(suite, a->o);
    }
    // a worker: one episode, with its video if asked for
    std::unique_ptr<io::VideoRecorder> video;
    agents::Observers observers;
    if (!a->video.empty()) {
      const std::string& driver = a->o.config.driver;
      video = std::make_unique<io::VideoRecorder>(a->video, driver.empty() ? "teacher" : "teacher + " + driver);
      observers.push_back(video.get());
    }
    return learn::RunCollectWorker(suite, a->o, a->route, a->repetition, a->parent, observers);
  };
  return v;
}

}  // namespace roadschool::cli
