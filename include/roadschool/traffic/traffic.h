#pragma once
// The only place that talks to SUMO. libsumo holds one simulation per
// process; TrafficSim owns it for its lifetime. SUMO's string ids become
// ActorHandles here, and SUMO's front-bumper positions and compass angles
// become footprint centres and yaw at this border.

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "roadschool/core/actor.h"
#include "roadschool/core/types.h"
#include "roadschool/map/network.h"

namespace roadschool::traffic {

/// An explicit stream of vehicles between two edges.
struct Flow {
  std::string from_edge;
  std::string to_edge;
  double vehicles_per_hour = 0.0;  // [1/h]
};

/// Settings of the background traffic of one episode.
struct TrafficConfig {
  std::string net_file;        // SUMO .net.xml
  uint64_t seed = 1;           // seeds SUMO and our demand generator
  double dt_s = 0.05;          // [s] SUMO step length
  int vehicles = 0;            // background vehicles kept in the network (random trips)
  int pedestrians = 0;         // pedestrians kept walking (random walks)
  std::vector<Flow> flows;     // explicit flows, on top of `vehicles`
  double keep_clear_m = 40.0;  // [m] no vehicle is inserted this close to the ego
  // [s] SUMO moves on a vehicle stuck this long at the head of a queue (-1: never). Under the
  // evaluator's 180 s blocked rule, so a gridlock of background traffic (an off-ramp starved by
  // a saturated crossroad) clears before the ego waiting behind it counts as blocked
  double time_to_teleport_s = 120.0;
  // signals run by another program than the network's: an additional file with their programs
  // (map::DefaultSignalPrograms) and the signals, each switched to map::kDefaultProgramId
  std::string signal_programs_file;
  std::vector<std::string> signal_programs;
};

/// The ego as SUMO should know it.
struct EgoSpec {
  std::vector<std::string> edges;  // its route
  int lane_index = 0;              // lane index on the first edge
  double front_s_m = 0.0;          // [m] front bumper position on the first lane
  double speed_mps = 0.0;          // [m/s]
  double length_m = 4.8;           // [m]
  double width_m = 1.9;            // [m]
};

/// A vehicle a scenario event puts into the traffic (sim/events.cc says where and why).
struct EventVehicle {
  std::vector<std::string> edges;  // its route, from the edge it starts on
  int lane_index = 0;              // lane index on the first edge
  double front_s_m = 0.0;          // [m] front bumper position on that lane
  double speed_mps = 0.0;          // [m/s] at insertion
  std::string kind = "sedan";      // sedan | police | ambulance | roadworks (footprint and type)
  ActorRole role = ActorRole::kScenario;
  double stand_s = -1.0;           // >= 0: stands where it is inserted this long (a parked car)
  bool ignore_signals = false;     // drives through red lights and yield lines (still keeps its gap)
  double speed_factor = 1.0;       // of the lane's limit
};

/// SUMO's signal letter of one link (SUMO 1.15's LinkState: r u y Y g G s o O) as a Light;
/// false for any other character. The one decoder of SUMO's letters: TrafficSim::ReadLights
/// and the run-log reader call it.
bool DecodeSignalLetter(char letter, Light* out);
/// The letter SUMO writes for `light` (DecodeSignalLetter's inverse): run logs and the state
/// hash keep SUMO's letters.
char SignalLetter(Light light);

class TrafficSim {
 public:
  /// Starts SUMO on the network. Only one TrafficSim may live in a process.
  TrafficSim(const TrafficConfig& config, const map::RoadNetwork& net);
  ~TrafficSim();
  TrafficSim(const TrafficSim&) = delete;
  TrafficSim& operator=(const TrafficSim&) = delete;

  /// SUMO's router (travel time, passenger car): edge ids from `from` to `to`,
  /// empty if there is no route.
  std::vector<std::string> FindRoute(const std::string& from_edge, const std::string& to_edge) const;

  /// Inserts the ego vehicle (before the first step). Background traffic is
  /// placed after it, keeping clear of its start.
  void AddEgo(const EgoSpec& ego);

  /// Adds a background vehicle standing on a lane (front bumper at `front_s_m`)
  /// for `duration_s`: a parked or broken-down car, for scenarios and tests.
  void AddStoppedVehicle(const std::string& edge, int lane_index, double front_s_m, double duration_s);

  /// Adds a pedestrian standing on a sidewalk edge at `pos_m` for `duration_s`.
  void AddStandingPedestrian(const std::string& edge, double pos_m, double duration_s);

  // ---- scenario events' actors (sim/events.cc drives them; each call is one libsumo command)
  /// Adds an event's vehicle; SUMO inserts it at the next step (is_present says when it is in).
  /// Returns its handle, the one ReadActors will report.
  ActorHandle AddEventVehicle(const EventVehicle& v);
  /// Adds an event's pedestrian standing on a sidewalk edge at `pos_m`, until moved.
  ActorHandle AddEventPedestrian(const std::string& edge, double pos_m);
  /// A handle for an actor that is not SUMO's (a prop an event draws), unique among SUMO's.
  ActorHandle ReserveHandle();
  /// Whether an event actor is in the simulation now (inserted, not yet gone).
  bool is_present(ActorHandle h) const;
  /// Brakes an event vehicle to a standstill at `decel_mps2`; it stands until released.
  void BrakeEventVehicle(ActorHandle h, double decel_mps2);
  /// A standing event vehicle (stand_s) drives off now.
  void ReleaseEventVehicle(ActorHandle h);
  /// Places an event actor at this footprint-centre pose this step (a cut-in's swerve, a
  /// pedestrian stepping out), reported at `speed_mps` along `yaw`. SUMO drives a vehicle on from
  /// where it was last placed once this is no longer called.
  void PlaceEventActor(ActorHandle h, const Pose2& centre, double speed_mps);
  /// Takes an event actor out of the simulation.
  void RemoveEventActor(ActorHandle h);
  /// Caps background vehicles' speeds from SUMO's next step until the next call: each vehicle
  /// given at its speed (m/s; a cap, not a speed: SUMO's car-following may go slower), the ones
  /// of the last call not given now released. Event vehicles and vehicles gone are skipped.
  void CapSpeeds(const std::vector<std::pair<ActorHandle, double>>& caps);
  /// Takes background vehicles out of the simulation, in the order given (the queue SUMO's cars
  /// form behind an obstacle they cannot pass, as the Leaderboard's RemoveRoadLane clears its lane).
  void RemoveBackgroundVehicles(const std::vector<ActorHandle>& handles);
  /// Shows `letters` (SUMO's, one per link) on a light until RestoreSignal.
  void ForceSignal(const std::string& tl, const std::string& letters);
  /// Gives a forced light back to its own program, at the phase it would be in.
  void RestoreSignal(const std::string& tl);

  /// Tops up demand (random trips, flows, pedestrians) and advances SUMO one step.
  void Step();

  /// Every vehicle (but the ego) and pedestrian; `out` keeps its capacity.
  void ReadActors(std::vector<Actor>* out);
  /// Every traffic light's state; `out` keeps its size after the first call.
  void ReadLights(std::vector<LightState>* out);
  /// Moves SUMO's ego to this footprint centre pose (SUMO then derives its
  /// speed from the displacement), so that traffic reacts to it.
  /// `edge_hint`: the edge the ego should be on, where the plane is ambiguous (a bridge over
  /// a road: without it SUMO may put the ego on the road under it); "" lets SUMO choose.
  /// `on_route`: the ego is on its route's lanes (near its path), where SUMO maps it onto them only.
  void PushEgo(const Pose2& centre, const std::string& edge_hint = "", bool on_route = false);
  /// Whether SUMO still has the ego: false once it is gone from SUMO's vehicles (arrived,
  /// removed, never inserted); the simulation then ends the episode (sim::EndReason::kEgoLost).
  bool ego_in_sumo() const { return ego_in_sumo_; }
  /// Takes the ego out of SUMO, as SUMO itself may (tests of what follows a lost ego). The
  /// process should end its simulation after this: SUMO 1.15's remote-control list may keep it.
  void RemoveEgo();

  double time_s() const;
  /// Background vehicles in the network now (inserted, not arrived), without the ego.
  int vehicle_count() const;
  int pedestrian_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool ego_in_sumo_ = false;
};

}  // namespace roadschool::traffic
