#pragma once
// The one interface of every agent, as the CARLA Leaderboard's: setup(config),
// sensors() (what it needs), run_step(observation, time) -> controls,
// destroy(). An agent declares its track; the evaluator refuses an agent that
// asks for privileged state on the sensors track, at setup.

#include <array>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "roadschool/render/image.h"
#include "roadschool/sim/world.h"

namespace roadschool::agents {

/// An agent failed while running (an exception from its RunStep); the
/// evaluator records the route as "Failed - Agent crashed".
class AgentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Which observations a run allows: a real car's sensors, or everything.
enum class Track { kSensors, kPrivileged };
const char* TrackName(Track t);

/// Navigation commands, as CARLA's RoadOption.
enum class Command { kLaneFollow, kLeft, kRight, kStraight, kChangeLaneLeft, kChangeLaneRight };
const char* CommandName(Command c);  // "LANEFOLLOW", "LEFT", ... as CARLA names them

/// A point of the route plan a real car's navigation would give: sparse
/// points along the route, each with the command that holds from it on.
struct PlanPoint {
  Vec2 position;             // [m] map frame
  double s_m = 0.0;          // [m] along the route
  Command command = Command::kLaneFollow;
};

/// The global plan of a route: points at most `spacing_m` apart, and at every
/// junction entry and exit and lane change (CARLA's downsampled global plan).
std::vector<PlanPoint> MakeRoutePlan(const sim::WorldModel& model, double spacing_m = 50.0);

/// What an agent asks for.
struct SensorSpec {
  bool privileged = false;  // the full WorldModel and WorldState (teacher only)
  bool bev = false;         // bird's-eye semantic view (renderer)
  int cameras = 0;          // cameras of the renderer's rig, the front one first
  bool radar = false;       // the front radar's scan in Measurements::radar
  bool tele = false;        // also the rig's narrow "tele" camera (traffic lights), after the others
};

/// A front radar, as a real car's adaptive cruise control and emergency braking have: the
/// field ahead of the front bumper (kRadarFov_deg wide, kRadarRange_m deep) in kRadarSectors
/// sectors, each giving its nearest return. A sensor of the sensors track, not privileged.
inline constexpr int kRadarSectors = 9;
inline constexpr double kRadarFov_deg = 72.0, kRadarRange_m = 60.0;
struct RadarReturn {
  double range_m = kRadarRange_m;  // [m] from the front bumper; kRadarRange_m: nothing
  double bearing_rad = 0.0;        // [rad] of the return, left positive
  double closing_mps = 0.0;        // [m/s] the speed at which it comes nearer (negative: it draws away)
};
/// Sectors from the right (bearing -kRadarFov_deg / 2) to the left, kRadarFov_deg / kRadarSectors each.
using RadarScan = std::array<RadarReturn, kRadarSectors>;
/// The radar's returns from the background actors' footprints (vehicles and pedestrians on the
/// ego's level; the nearest edge of a footprint in a sector hides what is behind it).
RadarScan ReadRadar(const sim::WorldModel& model, const sim::WorldState& state);
/// The scan as the datasets and the students keep it: 2 * kRadarSectors floats, a sector at a
/// time from the right, range [m] and closing speed [m/s].
void RadarValues(const RadarScan& scan, float* out);

/// Automatic emergency braking on the radar, as a real car's: true when a return lies in the
/// corridor of `path` (ego frame from the car's centre: the points it means to drive through,
/// straight on past the last; half the car's width + 0.4 m either side) and would be reached
/// within `ttc_s` at its closing speed.
bool RadarEmergency(const RadarScan& scan, const std::vector<Vec2>& path, const vehicle::VehicleParams& vehicle,
                    double ttc_s = 1.5);

/// A real car's measurements.
struct Measurements {
  double speed_mps = 0.0;       // [m/s]
  Command command = Command::kLaneFollow;  // the command of the next plan point
  Vec2 target_point;            // [m] the next plan point in the ego frame (x forward, y left)
  double route_progress = 0.0;  // [0, 1]
  /// [m/s] the legal limit of the route's lane here, as a navigation map gives
  /// it (and Intelligent Speed Assistance uses it); 0: none known
  double speed_limit_mps = 0.0;
  RadarScan radar;              // the front radar (empty unless the agent asked for it)
};

/// One step's observation. Privileged pointers are null unless the agent asked
/// for them on the privileged track.
struct Observation {
  double time_s = 0.0;
  Measurements measurements;
  const std::vector<PlanPoint>* plan = nullptr;  // the route plan (every agent has it)
  const vehicle::VehicleParams* vehicle = nullptr;  // the ego car's own specification (every agent)
  /// The first SensorSpec::cameras cameras of the rig (front 256 x 144 first), then with
  /// SensorSpec::tele the tele camera (128 x 72), rendered from the state the agent acts on;
  /// null if it asked for none.
  const std::vector<render::Image>* cameras = nullptr;
  const sim::WorldModel* model = nullptr;        // privileged
  const sim::WorldState* world = nullptr;        // privileged
};

struct AgentConfig {
  std::string name;          // as given on the command line, e.g. "scripted:0,0.5,0@3"
  std::string route_id;
  uint64_t seed = 0;
};

class Agent {
 public:
  virtual ~Agent() = default;
  virtual Track track() const = 0;
  virtual SensorSpec sensors() const = 0;
  virtual void Setup(const AgentConfig& config) { (void)config; }
  virtual vehicle::Controls RunStep(const Observation& obs, double time_s) = 0;
  virtual void Destroy() {}
};

/// Makes an agent from its name: "idle", "scripted:SEQUENCE", or a fault
/// injector for testing evaluators, "fault:throw@SECONDS" (throws),
/// "fault:abort@SECONDS" (kills its process), "fault:hang@SECONDS" (never
/// returns). Throws InputError for an unknown name.
std::unique_ptr<Agent> MakeAgent(const std::string& name);

/// Lets a module above agents/ add agents named "PREFIX:ARGUMENT" (learn/
/// adds student: and torchscript:). `usage` is shown in the unknown-agent error.
using AgentFactory = std::function<std::unique_ptr<Agent>(const std::string& argument)>;
void RegisterAgentKind(const std::string& prefix, AgentFactory factory, const std::string& usage);

/// Checks an agent against the run's track; throws InputError (agent refused)
/// if it asks for privileged state on the sensors track.
void CheckTrack(const Agent& agent, Track run_track, const std::string& agent_name);

/// Runs an Agent as the simulation's driver: builds its observation each step
/// (rendering the cameras it asks for).
class AgentDriver : public sim::Driver {
 public:
  /// `cameras`: images the caller renders each step before Act (the rig's
  /// first cameras, then the tele if the agent asks for it, as Observation::cameras);
  /// null: the driver renders what the agent asks for.
  AgentDriver(Agent* agent, const sim::WorldModel& model, const std::vector<render::Image>* cameras = nullptr);
  /// The driver keeps pointers into the model (its vehicle): a temporary one would dangle.
  AgentDriver(Agent* agent, const sim::WorldModel&& model,
              const std::vector<render::Image>* cameras = nullptr) = delete;
  ~AgentDriver() override;
  /// The agent's RunStep on Observe's observation (an exception from it becomes an AgentError).
  vehicle::Controls Act(const sim::WorldModel& model, const sim::WorldState& state) override;
  /// The first half of Act: the observation of `state` (measurements, the cameras the agent asks
  /// for, privileged pointers), for a caller that runs the agent itself (eval::RouteEpisode).
  const Observation& Observe(const sim::WorldModel& model, const sim::WorldState& state);
  const std::vector<PlanPoint>& plan() const { return plan_; }
  const Measurements& last_measurements() const { return obs_.measurements; }
  /// The images Observe rendered (null when it renders none). A caller may take their pixels
  /// (move Image::rgb out: the Python Env's arrays); the next Observe renders into new buffers.
  std::vector<render::Image>* rendered_cameras();

 private:
  Agent* agent_;
  std::vector<PlanPoint> plan_;
  Observation obs_;
  bool privileged_, radar_;
  size_t next_ = 0;  // index of the next plan point ahead
  struct Views;      // the renderer, when the agent asks for cameras
  std::unique_ptr<Views> views_;
};

}  // namespace roadschool::agents
