#pragma once
// Scenario events as a route meets them: each suite event (sim/scenario.h) resolved onto the
// route's lanes when the model is built (PlanEvents: every error names the suite's file and line),
// and the director that starts them in the sumo phase of each step, on the ego's distance along
// its route or on simulated time, and commands their actors through traffic/.

#include <memory>
#include <string>
#include <vector>

#include "roadschool/core/actor.h"
#include "roadschool/map/lane_path.h"
#include "roadschool/map/network.h"
#include "roadschool/sim/scenario.h"

namespace roadschool::traffic {
class TrafficSim;
}

namespace roadschool::sim {

/// An event placed on the route: where its actors go, and when it starts.
struct PlannedEvent {
  ScenarioEvent spec;            // as the suite gives it, defaults filled in
  double at_m = 0.0;             // [m] along the route
  double trigger_m = 0.0;        // [m] along the route: the ego's front passing here starts it
  double trigger_time_s = -1.0;  // [s] or simulated time (>= 0)
  double end_m = 0.0;            // [m] along the route where the event is over (the way round rejoins)
  int lane = -1;                 // the route's lane at at_m
  double lane_s_m = 0.0;         // [m] at_m on that lane
  int side_lane = -1;            // the lane beside it the event uses (a cut-in's start, the way round)
  bool two_ways = false;         // the way round is the oncoming lane (side_lane is on the reverse edge)
  int other_side_lane = -1;      // side "either": the lane on the right (side_lane is the left one)
  bool choice = false;           // a choice point: the obstacle may be passed on either side
  int junction = -1;             // index into the path's junctions (the red-light runner's)
  int foe_connection = -1;       // the runner's link across ours
};

/// Resolves a route's events onto its lane path. Throws InputError naming the event's source
/// (file, line, key) for a trigger past the route's end or off its lanes, or an actor that cannot
/// be placed (no lane beside, no junction, no crossing link).
std::vector<PlannedEvent> PlanEvents(const std::vector<ScenarioEvent>& events, const map::RoadNetwork& net,
                                     const map::LanePath& path);

/// What became of an event during the run (results record it).
struct EventStatus {
  bool triggered = false;
  double triggered_s = -1.0;   // [s] simulated time it started
  double triggered_route_m = -1.0;  // [m] the ego's front along the route then
  bool placed = false;         // its actors are in the simulation
  bool done = false;           // it has played out
  std::string outcome;         // what the event's own test concluded ("" when it has none)
  /// At a choice point (an obstacle with a way round on either side): the way the ego took,
  /// "left" | "right", as its centre passed the obstacle's middle; "" until then (or never).
  std::string mode;
  bool collided = false;       // the ego hit one of the event's actors
  std::vector<ActorHandle> actors;
};

}  // namespace roadschool::sim

namespace roadschool::sim {

struct WorldModel;
struct WorldState;

/// Starts a route's events and commands their actors (Simulation owns one; sim/events.cc).
class EventDirector {
 public:
  /// Places what stands from the start (obstacles, parked cars, a leader to follow).
  EventDirector(const WorldModel& model, traffic::TrafficSim& traffic);
  ~EventDirector();
  /// In the sumo phase, before SUMO's step: starts the events whose trigger the state has passed,
  /// and commands their actors for this step. `status` is the state's, one per event.
  void Update(const WorldState& s, std::vector<EventStatus>* status);
  /// After the actors are read: the events' props (parked cars at the kerb, not SUMO's) join them.
  void AddProps(std::vector<Actor>* actors) const;

 private:
  struct Running;
  void Place(size_t i);
  void Observe(const PlannedEvent& e, const WorldState& s, EventStatus* st) const;
  void ClearQueue(const PlannedEvent& e, const WorldState& s, double front_s);
  void Start(size_t i, const WorldState& s, EventStatus* st);
  void Act(size_t i, const WorldState& s, EventStatus* st);
  void StartRunner(size_t i, const WorldState& s, EventStatus* st);
  void StartEmergency(size_t i, const WorldState& s, EventStatus* st);
  const WorldModel& model_;
  traffic::TrafficSim& traffic_;
  std::vector<Running> running_;
};

}  // namespace roadschool::sim
