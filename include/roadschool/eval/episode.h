#pragma once
// One route of a run a step at a time: what eval::RunRoute does, opened for a caller that
// chooses the controls itself (the Python Env). RunRoute is this class driven by its agent:
//
//   RouteEpisode episode(suite, run);
//   episode.Start(agent, observers);
//   while (!episode.done()) episode.Act(agent->RunStep(episode.Observe(), ...));
//   RouteRecord record = episode.Finish();
//
// so an episode stepped from outside is scored and recorded as RunRoute scores and records it.

#include <memory>
#include <string>
#include <vector>

#include "roadschool/agents/agent.h"
#include "roadschool/agents/observer.h"
#include "roadschool/core/timer.h"
#include "roadschool/eval/criteria.h"
#include "roadschool/eval/results.h"
#include "roadschool/eval/runner.h"
#include "roadschool/io/suite.h"

namespace roadschool::eval {

class RouteEpisode {
 public:
  /// The route's model (seed = the route's seed + the repetition; the run's density and rule
  /// set) and the record's fixed fields. Throws InputError for a bad route or rule set.
  RouteEpisode(const io::Suite& suite, const RouteRun& run);
  ~RouteEpisode();
  RouteEpisode(const RouteEpisode&) = delete;
  RouteEpisode& operator=(const RouteEpisode&) = delete;

  const sim::WorldModel& model() const { return model_; }
  const RuleSet& rules() const { return rules_; }
  /// The route spec as run (its seed is the repetition's).
  const sim::RouteSpec& spec() const { return model_.route; }

  /// Starts the simulation for `agent` (not owned: its sensors decide the observation; Finish
  /// calls its Destroy), with the run log (RouteRun::run_log) and then `observers` (not owned,
  /// called in this order).
  void Start(agents::Agent* agent, const agents::Observers& observers = {});
  bool started() const { return sim_ != nullptr; }
  bool done() const;
  /// The next step up to its act phase: the observers' BeforeAct, then the observation the
  /// agent acts on (valid until the next Observe).
  const agents::Observation& Observe();
  /// The rest of the step with the agent's controls, then the criteria (and their end-of-route
  /// events after the last step) and the record phase (the observers' OnStep).
  void Act(const vehicle::Controls& controls);
  /// The events of the last step, by name (EventName), and where they start in events().
  const std::vector<std::string>& step_events() const { return step_events_; }
  const Criteria& criteria() const { return *criteria_; }
  const sim::WorldState& state() const;
  sim::Simulation& simulation() { return *sim_; }
  agents::AgentDriver& driver() { return *driver_; }
  /// The scores so far: the events until now and the route completion now.
  Scores ScoresNow() const;

  /// Ends the episode: the observers' OnEnd, the agent's Destroy, the run's metric_info.json,
  /// and its record. `failure` is "" or what crashed ("Agent crashed", "Simulation crashed").
  RouteRecord Finish(const std::string& failure = "", const std::string& failure_message = "");
  /// The record of a run whose agent could not be set up (before Start).
  RouteRecord SetupFailed(const std::string& message) const;

 private:
  class RunLogRecorder;
  Timer wall_;
  const io::Suite& suite_;
  RouteRun run_;
  sim::WorldModel model_;
  const RuleSet& rules_;
  RouteRecord record_;  // the fields known before the run
  agents::Agent* agent_ = nullptr;
  std::unique_ptr<sim::Simulation> sim_;
  std::unique_ptr<agents::AgentDriver> driver_;
  std::unique_ptr<Criteria> criteria_;
  std::unique_ptr<RunLogRecorder> log_;
  agents::Observers recorders_;  // the run log first, then the caller's
  std::vector<std::string> step_events_;
  bool finished_ = false;
};

}  // namespace roadschool::eval
