#pragma once
// Recording, the record phase of a step (DESIGN.md, step 8): observers called
// after every step. One interface for every recorder: eval's run log, a video
// (io::VideoRecorder), a dataset (learn::DatasetRecorder). eval, collect and
// drive attach the ones they need; the runner that steps the simulation calls
// them (eval::RunRoute, with the criteria's events; agents::RunObserved, without).

#include <cstdint>
#include <string>
#include <vector>

#include "roadschool/agents/agent.h"
#include "roadschool/sim/world.h"

namespace roadschool::agents {

/// What an observer sees after a step.
struct StepContext {
  const sim::WorldModel& model;
  const sim::WorldState& state;         // after the step
  const Agent& agent;                   // the agent whose controls were asked for (HUD: the teacher's reason)
  const Measurements& measurements;     // what it was given this step (command, radar)
  /// The events the evaluator's criteria emitted in this step, by name (eval::EventName, the
  /// CARLA infraction keys, collisions included); empty where no criteria run (drive, collect).
  const std::vector<std::string>& events;
};

/// How an episode ended.
struct EpisodeEnd {
  const sim::WorldModel& model;
  const sim::WorldState& state;  // after the last step
  std::string failure;           // "" when it ran to its end or step limit; else what eval records ("Agent crashed")
};

/// A recorder of an episode. The runner calls OnStart once, then for every step
/// BeforeAct (in the act phase) and OnStep (after the step), then OnEnd once. An
/// exception that escapes the run (a bad input) skips OnEnd: the observer's
/// destructor then leaves no half-written file.
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  /// Before the first step, with the episode's model: open files and renderers here
  /// (an InputError for a bad path stops the run before it starts).
  virtual void OnStart(const sim::WorldModel& model) { (void)model; }
  /// In the act phase, just before the driver acts, with the state it acts on: for recorders
  /// of what was seen then (a dataset's images and the teacher's label of that state).
  virtual void BeforeAct(const sim::WorldModel& model, const sim::WorldState& state) {
    (void)model, (void)state;
  }
  /// After every step: the record phase.
  virtual void OnStep(const StepContext& step) = 0;
  /// After the last step, or after a failure the runner recorded: finish the files.
  virtual void OnEnd(const EpisodeEnd& end) { (void)end; }
};

/// The observers of a run, called in this order; not owned.
using Observers = std::vector<StepObserver*>;

/// The driver a runner steps the simulation with: every observer's BeforeAct, then `inner`.
class ObservedDriver : public sim::Driver {
 public:
  ObservedDriver(sim::Driver* inner, const Observers& observers) : inner_(inner), observers_(observers) {}
  vehicle::Controls Act(const sim::WorldModel& model, const sim::WorldState& state) override;

 private:
  sim::Driver* inner_;
  const Observers& observers_;
};

/// Steps `sim` with `driver` until the episode ends or `max_steps` (if > 0) pass, calling the
/// observers (OnStart, BeforeAct, OnStep, OnEnd); `agent` and `measurements` are what they are
/// shown of the driver. The loop of drive and collect; eval's RunRoute adds its criteria.
void RunObserved(sim::Simulation& sim, sim::Driver& driver, const Observers& observers, const Agent& agent,
                 const Measurements& measurements, int64_t max_steps = 0);

}  // namespace roadschool::agents
