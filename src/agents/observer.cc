#include "roadschool/agents/observer.h"

namespace roadschool::agents {

vehicle::Controls ObservedDriver::Act(const sim::WorldModel& model, const sim::WorldState& state) {
  for (StepObserver* o : observers_) o->BeforeAct(model, state);
  return inner_->Act(model, state);
}

void RunObserved(sim::Simulation& sim, sim::Driver& driver, const Observers& observers, const Agent& agent,
                 const Measurements& measurements, int64_t max_steps) {
  const sim::WorldModel& model = sim.model();
  for (StepObserver* o : observers) o->OnStart(model);
  ObservedDriver observed(&driver, observers);
  const std::vector<std::string> no_events;  // no criteria run here
  for (int64_t i = 0; !sim.done() && (max_steps <= 0 || i < max_steps); ++i) {
    sim.Step(observed);
    const StepContext step{model, sim.state(), agent, measurements, no_events};
    for (StepObserver* o : observers) o->OnStep(step);
  }
  const EpisodeEnd end{model, sim.state(), ""};
  for (StepObserver* o : observers) o->OnEnd(end);
}

}  // namespace roadschool::agents
