#pragma once
// The simulation: a const WorldModel (what is fixed after loading: map,
// route, vehicle, traffic settings) apart from a WorldState (what changes each
// step), and the step itself, whose phases are written down once, in
// Simulation::Step.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "roadschool/core/actor.h"
#include "roadschool/core/timer.h"
#include "roadschool/map/lane_path.h"
#include "roadschool/map/network.h"
#include "roadschool/sim/events.h"
#include "roadschool/sim/scenario.h"
#include "roadschool/traffic/traffic.h"
#include "roadschool/vehicle/physics.h"

namespace roadschool::sim {

inline constexpr double kDefaultDt_s = 0.05;  // 20 Hz, as the CARLA Leaderboard

/// Everything fixed for an episode.
struct WorldModel {
  RouteSpec route;
  std::shared_ptr<const map::RoadNetwork> net;
  map::LanePath path;                  // the ego's lane-level route
  std::vector<std::string> route_edges;  // edge ids of the path
  Pose2 start_pose;                    // ego footprint centre at t = 0
  double start_speed_mps = 0.0;        // [m/s]
  vehicle::VehicleParams vehicle;
  traffic::TrafficConfig traffic;
  double dt_s = kDefaultDt_s;          // [s]
  double time_limit_s = 0.0;           // [s] the route timeout (with timeout_speed_fraction > 0: its start)
  /// > 0: the timeout grows as the ego advances, by d / (fraction x the lane's speed limit) for
  /// each metre d of new progress (scenario_runner's RouteTimeoutBehavior; eval::ApplyRules)
  double timeout_speed_fraction = 0.0;
  // route deviation, as scenario_runner's InRouteTest (offroad_max 30 m, offroad_min 15 m,
  // MAX_ROUTE_PERCENTAGE 30%)
  double deviation_limit_m = 30.0;     // [m] farther off the route ends it
  double far_from_route_m = 15.0;      // [m] progress made this far off counts ...
  double far_from_route_fraction = 0.30;  // ... and more than this share of the route ends it
  double blocked_limit_s = 180.0;      // [s] below 0.1 m/s this long ends it
  std::vector<PlannedEvent> events;    // the route's scenario events, placed on its lanes
};

/// [s] the longest the route may take: time_limit_s, or with a growing timeout its value at the
/// route's end.
double MaxTimeLimit(const WorldModel& model);

/// What light `tl` shows link `link_index` (decoded by traffic/), or Light::kOff when there is
/// no such light or link.
Light LinkState(const std::vector<LightState>& lights, const std::string& tl, int link_index);

/// [m/s] the legal limit of the route's lane at `route_s_m` along it; 0 when
/// the path is empty or the lane unknown.
double RouteSpeedLimit(const WorldModel& model, double route_s_m);

/// Builds the model of one route: resolves places to edges, routes between
/// them and builds the lane path. Throws InputError naming route.source.
WorldModel BuildWorldModel(const RouteSpec& route, std::shared_ptr<const map::RoadNetwork> net);

/// Why an episode ended.
enum class EndReason { kRunning, kCompleted, kTimeout, kDeviated, kBlocked, kEgoLost };
const char* EndReasonName(EndReason r);

/// The phases of a step, in order; the profile times each.
enum Phase { kPhaseSumo, kPhaseRead, kPhaseMirror, kPhaseAct, kPhaseDynamics, kPhasePush, kPhaseCriteria, kPhaseCount };
const char* PhaseName(int phase);

/// Everything that changes during an episode; allocated once.
struct WorldState {
  int64_t step = 0;
  double time_s = 0.0;                  // [s] simulated
  vehicle::EgoState ego;
  vehicle::Controls controls;           // applied during the last step
  std::vector<Actor> actors;            // background vehicles and pedestrians
  std::vector<LightState> lights;
  std::vector<vehicle::Contact> contacts;  // contact episodes begun this step
  double route_s_m = 0.0;               // [m] ego's projection on the route
  double route_lateral_m = 0.0;         // [m] signed offset from the route (left +)
  double ego_z_m = 0.0;                 // [m] the ego's elevation: its route's at route_s (bridges)
  double progress_m = 0.0;              // [m] farthest point reached along the route
  double distance_m = 0.0;              // [m] driven
  double stopped_s = 0.0;               // [s] continuously below 0.1 m/s
  double time_limit_s = 0.0;            // [s] the route timeout now (it may grow with progress)
  double far_progress_m = 0.0;          // [m] progress made farther than far_from_route_m off
  int collisions = 0;                   // contact episodes so far
  std::vector<EventStatus> events;      // per model event: triggered, placed, outcome
  EndReason end = EndReason::kRunning;
  std::array<double, kPhaseCount> phase_s{};  // [s] wall time spent in each phase, cumulative
};

/// Whatever chooses the controls each step (agents adapt to this).
class Driver {
 public:
  virtual ~Driver() = default;
  /// Called in the act phase with the state after traffic moved.
  virtual vehicle::Controls Act(const WorldModel& model, const WorldState& state) = 0;
};

class Simulation {
 public:
  /// Starts SUMO, places the ego, fills the network with traffic.
  explicit Simulation(const WorldModel& model);
  /// The simulation keeps a reference to the model: a temporary one would dangle.
  explicit Simulation(const WorldModel&& model) = delete;
  ~Simulation();

  /// One step of dt: SUMO, mirror, act, dynamics, push, criteria. It is BeginStep, then
  /// driver.Act on the state BeginStep returns, then EndStep with its controls.
  void Step(Driver& driver);
  /// The step in two halves, for a caller that chooses the controls between them (eval's
  /// RouteEpisode, the Python Env): BeginStep runs the phases before act (sumo, read, mirror)
  /// and returns the state to act on; EndStep runs the rest (dynamics, push, criteria) with the
  /// controls. The act phase is timed from one to the other. Throws std::logic_error out of turn
  /// (BeginStep twice, EndStep first, BeginStep after the end).
  const WorldState& BeginStep();
  void EndStep(const vehicle::Controls& controls);
  /// Steps until the episode ends or `max_steps` (if > 0) pass.
  void Run(Driver& driver, int64_t max_steps = 0);

  const WorldModel& model() const { return model_; }
  const WorldState& state() const { return state_; }
  bool done() const { return state_.end != EndReason::kRunning; }
  /// A hash of the whole state (ego, actors, lights, counters): same model and
  /// seed give the same hash after the same steps.
  uint64_t StateHash() const;
  traffic::TrafficSim& traffic() { return *traffic_; }
  /// Adds static layout the ego can hit (a closed polygon, map frame).
  void AddStaticObstacle(const std::vector<Vec2>& polygon) { physics_->AddStaticObstacle(polygon); }

 private:
  /// The ego's elevation and the edge SUMO is told it is on, from its route position (one lookup).
  void PlaceOnRoute();

  const WorldModel& model_;
  WorldState state_;
  std::unique_ptr<traffic::TrafficSim> traffic_;
  std::unique_ptr<vehicle::PhysicsWorld> physics_;
  std::unique_ptr<EventDirector> events_;
  const std::string* edge_hint_ = nullptr;  // for SUMO's moveToXY: "" on flat networks
  Timer act_timer_;         // from BeginStep to EndStep: the act phase
  bool in_step_ = false;    // between BeginStep and EndStep
};

}  // namespace roadschool::sim
