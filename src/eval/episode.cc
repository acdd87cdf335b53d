#include "roadschool/eval/episode.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "roadschool/core/process.h"
#include "roadschool/eval/runlog.h"
#include "roadschool/planner/style.h"

namespace roadschool::eval {
namespace fs = std::filesystem;

// the run log as a step observer: the state and the step's events (typed, from the criteria)
class RouteEpisode::RunLogRecorder : public agents::StepObserver {
 public:
  RunLogRecorder(const std::string& path, const RunLogHeader& header, const Criteria& criteria)
      : log_(path, header), criteria_(criteria) {}
  void OnStep(const agents::StepContext& step) override {
    const std::vector<Event>& ev = criteria_.events();
    log_.Write(step.state, ev.data() + criteria_.new_events_begin(), ev.size() - criteria_.new_events_begin());
  }
  void OnEnd(const agents::EpisodeEnd&) override { log_.Close(); }

 private:
  RunLogWriter log_;
  const Criteria& criteria_;
};

namespace {

RunLogHeader LogHeader(const io::Suite& suite, const sim::RouteSpec& spec, const RouteRun& run,
                       const sim::WorldModel& model) {
  RunLogHeader h;
  h.suite_file = suite.file;
  h.route = spec.id;
  h.repetition = run.repetition;
  h.seed = spec.seed;
  h.agent = run.agent;
  h.map = spec.map;
  h.condition = spec.condition;
  h.dt_s = model.dt_s;
  h.vehicle_length_m = model.vehicle.length_m;
  h.vehicle_width_m = model.vehicle.width_m;
  h.route_length_m = model.path.length_m();
  return h;
}

// the route as run: the repetition's seed, the run's density
sim::WorldModel RunModel(const io::Suite& suite, const RouteRun& run) {
  const sim::RouteSpec& spec0 = suite.routes.at(run.route_index);
  sim::RouteSpec spec = spec0;
  spec.seed = spec0.seed + static_cast<uint64_t>(run.repetition);
  if (!run.traffic.empty()) {
    spec.traffic = run.traffic;
    spec.vehicles = -1;
  }
  return sim::BuildWorldModel(spec, suite.NetworkOf(spec0));
}

}  // namespace

RouteEpisode::RouteEpisode(const io::Suite& suite, const RouteRun& run)
    : suite_(suite), run_(run), model_(RunModel(suite, run)),
      rules_(run.rules.empty() ? DefaultRules() : Rules(run.rules)) {
  ApplyRules(rules_, &model_);
  const sim::RouteSpec& spec = model_.route;
  RouteRecord& r = record_;
  r.index = run.index;
  r.route_id = RouteId(run.route_index, run.repetition);
  r.route_name = spec.id;
  r.repetition = run.repetition;
  r.town = spec.map;
  r.weather = spec.condition;
  r.route_length_m = model_.path.length_m();
  r.seed = spec.seed;
  r.run_log = run.run_log;
  r.video = run.video;
  r.scenarios = ScenarioRecords(model_, {});
  // the teacher's style this episode (a route's teacher_style), for the modes it drove in
  if (!spec.teacher_style.empty() && run.agent.rfind("teacher", 0) == 0) {
    r.teacher_style = planner::StyleName(planner::EpisodeStyle(model_));
  }
}

RouteEpisode::~RouteEpisode() = default;

RouteRecord RouteEpisode::SetupFailed(const std::string& message) const {
  const RouteRecord& r = record_;
  RouteRecord failed = FailedRecord(r.index, r.route_id, r.route_name, r.repetition, r.town, r.weather,
                                    r.route_length_m, "Agent couldn't be set up", wall_.Seconds());
  failed.seed = r.seed;
  failed.scenarios = r.scenarios;
  failed.failure_message = message;
  return failed;
}

void RouteEpisode::Start(agents::Agent* agent, const agents::Observers& observers) {
  if (sim_) throw std::logic_error("RouteEpisode::Start twice");
  agent_ = agent;
  sim_ = std::make_unique<sim::Simulation>(model_);
  driver_ = std::make_unique<agents::AgentDriver>(agent, model_);
  criteria_ = std::make_unique<Criteria>(model_, rules_);
  if (!run_.run_log.empty()) {
    log_ = std::make_unique<RunLogRecorder>(run_.run_log, LogHeader(suite_, model_.route, run_, model_), *criteria_);
    recorders_.push_back(log_.get());
  }
  recorders_.insert(recorders_.end(), observers.begin(), observers.end());
  for (agents::StepObserver* o : recorders_) o->OnStart(model_);
}

bool RouteEpisode::done() const { return !sim_ || sim_->done(); }

const sim::WorldState& RouteEpisode::state() const {
  if (!sim_) throw std::logic_error("RouteEpisode: not started");
  return sim_->state();
}

const agents::Observation& RouteEpisode::Observe() {
  const sim::WorldState& s = sim_->BeginStep();
  for (agents::StepObserver* o : recorders_) o->BeforeAct(model_, s);
  return driver_->Observe(model_, s);
}

void RouteEpisode::Act(const vehicle::Controls& controls) {
  sim_->EndStep(controls);
  const sim::WorldState& s = sim_->state();
  criteria_->Update(s);
  if (sim_->done()) criteria_->Finish(s);
  step_events_.clear();
  for (size_t i = criteria_->new_events_begin(); i < criteria_->events().size(); ++i) {
    step_events_.push_back(EventName(criteria_->events()[i].type));
  }
  const agents::StepContext step{model_, s, *agent_, driver_->last_measurements(), step_events_};
  for (agents::StepObserver* o : recorders_) o->OnStep(step);
}

Scores RouteEpisode::ScoresNow() const {
  return ScoreRoute(criteria_->events(), criteria_->route_completion(), rules_);
}

RouteRecord RouteEpisode::Finish(const std::string& failure_in, const std::string& failure_message_in) {
  if (!sim_) throw std::logic_error("RouteEpisode::Finish before Start");
  if (finished_) throw std::logic_error("RouteEpisode::Finish twice");
  finished_ = true;
  std::string failure = failure_in, failure_message = failure_message_in;
  const sim::WorldState& s = sim_->state();
  const agents::EpisodeEnd end{model_, s, failure};
  for (agents::StepObserver* o : recorders_) o->OnEnd(end);
  agent_->Destroy();

  if (failure.empty() && s.end == sim::EndReason::kEgoLost) {
    // SUMO dropped the ego: the rest of the run would have traffic blind to it
    failure = "Simulation crashed";
    char msg[160];
    std::snprintf(msg, sizeof msg, "SUMO removed the ego vehicle at t=%.2f s, (x=%.3f, y=%.3f)", s.time_s,
                  s.ego.pose.x, s.ego.pose.y);
    failure_message = msg;
  }
  // Bench2Drive's metric_info.json beside the run log: NAME.logs/<save_name>/metric_info.json
  if (!run_.run_log.empty()) {
    const fs::path dir = fs::path(run_.run_log).replace_extension("");
    WriteFileAtomic((dir / "metric_info.json").string(), MetricInfoJson(criteria_->motion()));
  }
  RouteRecord r = record_;
  const Criteria& criteria = *criteria_;
  r.events = criteria.events();
  r.scenarios = ScenarioRecords(model_, s.events);
  r.scores = ScoreRoute(r.events,
                        failure.empty() ? criteria.route_completion() : std::min(99.999, criteria.route_completion()),
                        rules_);
  r.duration_game_s = s.time_s;
  r.duration_system_s = wall_.Seconds();
  r.distance_m = s.distance_m;
  r.comfort = criteria.comfort();
  r.min_ttc_s = std::isfinite(criteria.min_ttc_s()) ? criteria.min_ttc_s() : -1.0;
  r.end_reason = failure.empty() ? sim::EndReasonName(s.end) : failure;
  r.steps = s.step;
  r.failure_message = failure_message;
  Finalize(&r, failure);
  return r;
}

}  // namespace roadschool::eval
