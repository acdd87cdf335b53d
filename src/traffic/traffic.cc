#include "roadschool/traffic/traffic.h"

#include "roadschool/map/signals.h"

#include <libsumo/libsumo.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <unordered_map>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "roadschool/core/rng.h"

namespace roadschool::traffic {
namespace fs = std::filesystem;
namespace {

constexpr const char* kEgoId = "ego";
constexpr const char* kEgoType = "roadschool_ego";
constexpr const char* kEgoBaseType = "roadschool_ego_base";  // SUMO's defaults, never teleported
int type_files_ = 0;  // vehicle-type files written by this process
constexpr double kEgoMatchRadius_m = 5.0;  // SUMO maps the ego to lanes this close (default 100 m is slow)
constexpr int kMaxInsertPerStep = 2;
constexpr double kMaxEventWait_s = 1e6;  // an event's pedestrian waits until moved  // top-ups per step, so insertion queues stay short

// background vehicle types: footprint and share of the fleet
struct FleetType {
  const char* id;
  double length_m, width_m, share;
};
constexpr FleetType kFleet[] = {
    {"rs_compact", 4.0, 1.75, 0.30}, {"rs_sedan", 4.7, 1.85, 0.35}, {"rs_suv", 4.9, 2.0, 0.20},
    {"rs_van", 5.5, 2.05, 0.10},     {"rs_truck", 7.5, 2.4, 0.05},
};

// the vehicles scenario events bring, by EventVehicle::kind
constexpr FleetType kEventFleet[] = {
    {"rs_police", 4.9, 2.0, 0.0}, {"rs_ambulance", 6.0, 2.2, 0.0}, {"rs_roadworks", 4.0, 2.2, 0.0},
};

// a libsumo command of an event's; SUMO's refusal becomes an error the event records
template <typename F>
void EventCommand(const char* what, F&& f) {
  try {
    f();
  } catch (const libsumo::TraCIException& e) {
    throw std::runtime_error(std::string("SUMO refused to ") + what + ": " + e.what());
  }
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

struct TrafficSim::Impl {
  const map::RoadNetwork* net = nullptr;
  TrafficConfig config;
  Rng rng{1};

  // demand
  std::vector<int> car_edges;      // normal edges cars may start and end on
  std::vector<double> car_cdf;     // cumulative length over car_edges, for weighted picks
  std::vector<int> fringe_edges;   // car edges with no car predecessor: where top-ups enter
  std::vector<int> walk_edges;     // normal edges with a sidewalk
  int64_t next_vehicle = 0, next_person = 0;
  int vehicles_alive = 0, persons_alive = 0;
  std::vector<double> flow_next_s;  // next insertion time of each flow

  // ego
  bool has_ego = false;
  size_t ego_route_edges = 0;     // the ego's route in SUMO, as AddEgo gave it
  bool ego_route_intact = false;  // SUMO still has that route (no keepRoute=2 mapping replaced it)
  Pose2 ego_pose;
  double ego_length_m = 4.8;

  // SUMO id -> our handle and fixed footprint
  struct Known {
    ActorHandle handle;
    double length_m, width_m;
    int lane = -1;  // last lane SUMO reported
    ActorRole role = ActorRole::kTraffic;
    double placed_speed_mps = -1.0;  // >= 0: placed by an event this step, reported at this speed
  };
  std::unordered_map<std::string, Known> known;
  std::unordered_map<ActorHandle, std::string> id_of;  // the inverse of known, for background vehicles
  std::unordered_map<ActorHandle, double> capped;      // CapSpeeds' vehicles now, at their caps
  std::unordered_map<ActorHandle, double> capped_next;  // CapSpeeds' scratch (kept: no allocation a step)
  // event actors: handle -> SUMO id, and whether a person
  struct EventActor {
    std::string id;
    bool person = false;
    bool gone = false;
    double stand_s = -1.0;  // > 0: to be stopped where SUMO inserts it, this long (held at 0 m/s until then)
  };
  std::map<ActorHandle, EventActor> event_actors;  // ordered: commands go to SUMO in one order
  std::unordered_map<std::string, std::string> forced_programs;  // light -> its own program id

  const EventActor& Event(ActorHandle h) const {
    auto it = event_actors.find(h);
    if (it == event_actors.end()) throw std::logic_error("no event actor " + std::to_string(h));
    return it->second;
  }
  ActorHandle next_handle = 0;
  std::vector<std::string> light_ids;

  Known& Lookup(const std::string& id, bool person) {
    auto it = known.find(id);
    if (it != known.end()) return it->second;
    Known k;
    k.handle = next_handle++;
    k.length_m = person ? libsumo::Person::getLength(id) : libsumo::Vehicle::getLength(id);
    k.width_m = person ? libsumo::Person::getWidth(id) : libsumo::Vehicle::getWidth(id);
    if (!person) id_of.emplace(k.handle, id);
    return known.emplace(id, k).first->second;
  }

  // whether p lies within a lane's extent: between its ends, within half its width
  bool OnLane(int lane, Vec2 p) const {
    const map::Lane& l = net->lanes()[lane];
    double d;
    const double s = l.Project(p, &d);
    return d < 0.5 * l.width_m && s > 0.0 && s < l.shape_s.back();
  }

  bool NearEgo(int edge) const {
    if (!has_ego) return false;
    for (int l : net->edges()[edge].lanes) {
      double d;
      net->lanes()[l].Project(ego_pose.Position(), &d);
      if (d < config.keep_clear_m) return true;
    }
    return false;
  }

  int PickCarEdge() {
    const double u = rng.Uniform() * car_cdf.back();
    const size_t i = std::upper_bound(car_cdf.begin(), car_cdf.end(), u) - car_cdf.begin();
    return car_edges[std::min(i, car_edges.size() - 1)];
  }

  const char* PickType() {
    double u = rng.Uniform();
    for (const FleetType& t : kFleet) {
      if ((u -= t.share) < 0.0) return t.id;
    }
    return kFleet[0].id;
  }

  // inserts one vehicle from `from` to `to`; false if there is no route
  bool Insert(int from, int to, const char* type, const char* depart_pos) {
    const auto& edges = net->edges();
    const libsumo::TraCIStage stage = libsumo::Simulation::findRoute(edges[from].id, edges[to].id, type);
    if (stage.edges.empty()) return false;
    const std::string id = "v" + std::to_string(next_vehicle++);
    libsumo::Route::add("r" + id, stage.edges);
    libsumo::Vehicle::add(id, "r" + id, type, "now", "best", depart_pos, "max");
    ++vehicles_alive;
    return true;
  }

  // one random trip; `anywhere` places it at a free spot of any edge (initial fill)
  void InsertRandomTrip(bool anywhere) {
    for (int attempt = 0; attempt < 10; ++attempt) {
      const int from = anywhere || fringe_edges.empty()
                           ? PickCarEdge()
                           : fringe_edges[rng.Index(fringe_edges.size())];
      const int to = car_edges[rng.Index(car_edges.size())];
      const char* type = PickType();
      if (from == to || NearEgo(from)) continue;
      if (Insert(from, to, type, anywhere ? "random_free" : "base")) return;
    }
  }

  void InsertPedestrian() {
    const auto& edges = net->edges();
    for (int attempt = 0; attempt < 10; ++attempt) {
      const int from = walk_edges[rng.Index(walk_edges.size())];
      const int to = walk_edges[rng.Index(walk_edges.size())];
      if (from == to) continue;
      const double depart_pos = rng.Uniform(0.0, edges[from].length_m);
      const double arrival_pos = rng.Uniform(0.0, edges[to].length_m);
      const auto stages = libsumo::Simulation::findIntermodalRoute(
          edges[from].id, edges[to].id, "", -1.0, 0, -1.0, -1.0, depart_pos, arrival_pos);
      if (stages.empty() || stages.front().edges.empty()) continue;
      const std::string id = "p" + std::to_string(next_person++);
      libsumo::Person::add(id, edges[from].id, depart_pos);
      for (const auto& s : stages) libsumo::Person::appendStage(id, s);
      ++persons_alive;
      return;
    }
  }
};

TrafficSim::TrafficSim(const TrafficConfig& config, const map::RoadNetwork& net)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.net = &net;
  m.config = config;
  m.rng = Rng(config.seed * 0x9E3779B97F4A7C15ULL + 17);

  // the ego's vehicle type, loaded as an additional file: SUMO must never teleport the ego for
  // standing (time-to-teleport, a jam's remedy, would remove it from behind an obstacle after 120 s;
  // the evaluator's blocked rule judges a standing ego). libsumo can set no vType's timeToTeleport.
  const fs::path types = fs::temp_directory_path() /
                         ("roadschool_types_" + std::to_string(::getpid()) + "_" + std::to_string(++type_files_) + ".add.xml");
  {
    std::ofstream out(types);
    out << "<additional>\n  <vType id=\"" << kEgoBaseType << "\" timeToTeleport=\"-1\"/>\n</additional>\n";
    if (!out) throw std::runtime_error("cannot write SUMO's vehicle types to " + types.string());
  }
  struct Remove {
    fs::path p;
    ~Remove() {
      std::error_code ec;
      fs::remove(p, ec);
    }
  } remove_types{types};
  try {
    const std::string additional =
        types.string() + (config.signal_programs_file.empty() ? "" : "," + config.signal_programs_file);
    libsumo::Simulation::start({"sumo", "-n", config.net_file, "-a", additional, "--step-length", Num(config.dt_s),
                                "--seed", std::to_string(config.seed % 2147483647), "--begin", "0",
                                "--no-step-log", "true", "--no-warnings", "true",
                                "--collision.action", "warn", "--time-to-teleport",
                                Num(config.time_to_teleport_s), "--pedestrian.model", "striping",
                                "--verbose", "false", "--duration-log.disable", "true"});
  } catch (const std::exception& e) {
    throw InputError(config.net_file + ": SUMO could not load the network (" + e.what() + ")");
  }

  for (const FleetType& t : kFleet) {
    libsumo::VehicleType::copy("DEFAULT_VEHTYPE", t.id);
    libsumo::VehicleType::setLength(t.id, t.length_m);
    libsumo::VehicleType::setWidth(t.id, t.width_m);
  }
  for (const FleetType& t : kEventFleet) {
    libsumo::VehicleType::copy("DEFAULT_VEHTYPE", t.id);
    libsumo::VehicleType::setLength(t.id, t.length_m);
    libsumo::VehicleType::setWidth(t.id, t.width_m);
  }
  libsumo::VehicleType::setVehicleClass("rs_ambulance", "emergency");

  // demand edges
  const auto& edges = net.edges();
  std::vector<char> has_car_predecessor(edges.size(), 0);
  for (const map::Connection& c : net.connections()) {
    if (net.lanes()[c.from_lane].allows_car && net.lanes()[c.to_lane].allows_car) {
      has_car_predecessor[net.lanes()[c.to_lane].edge] = 1;
    }
  }
  double total = 0.0;
  for (size_t e = 0; e < edges.size(); ++e) {
    if (edges[e].function != map::EdgeFunction::kNormal) continue;
    if (edges[e].allows_car && edges[e].length_m >= 10.0) {
      m.car_edges.push_back(static_cast<int>(e));
      total += edges[e].length_m;
      m.car_cdf.push_back(total);
      if (!has_car_predecessor[e]) m.fringe_edges.push_back(static_cast<int>(e));
    }
    if (edges[e].allows_pedestrian) m.walk_edges.push_back(static_cast<int>(e));
  }
  if (config.vehicles > 0 && m.car_edges.size() < 2) {
    throw InputError(config.net_file + ": background traffic needs at least two car edges");
  }
  if (config.pedestrians > 0 && m.walk_edges.size() < 2) {
    throw InputError(config.net_file + ": pedestrians need sidewalks; set pedestrians to none");
  }
  for (const Flow& f : config.flows) {
    if (net.FindEdge(f.from_edge) < 0 || net.FindEdge(f.to_edge) < 0) {
      throw InputError(config.net_file + ": flow edge '" + f.from_edge + "' or '" + f.to_edge +
                       "' is not in the network");
    }
    m.flow_next_s.push_back(0.0);
  }
  for (const std::string& id : config.signal_programs) {
    try {
      libsumo::TrafficLight::setProgram(id, map::kDefaultProgramId);
    } catch (const libsumo::TraCIException& e) {
      throw InputError(config.signal_programs_file + ": SUMO refused the program of signal '" + id + "' (" + e.what() + ")");
    }
  }
  m.light_ids = libsumo::TrafficLight::getIDList();
  std::sort(m.light_ids.begin(), m.light_ids.end());
}

TrafficSim::~TrafficSim() {
  try {
    // SUMO 1.15 keeps remote-controlled vehicles in a static list that close()
    // does not clear; a later simulation then crashes in moveToXY's
    // post-processing. A step processes (and clears) it. Not removing the ego
    // first: remove + step crashed in MSVehicle::planMoveInternal when the ego had
    // been pushed off its route (the smoke suite's highway_merge, scripted agent).
    if (ego_in_sumo_) libsumo::Simulation::step();
    libsumo::Simulation::close();
  } catch (...) {
  }
}

std::vector<std::string> TrafficSim::FindRoute(const std::string& from_edge,
                                               const std::string& to_edge) const {
  try {
    return libsumo::Simulation::findRoute(from_edge, to_edge, kFleet[1].id).edges;
  } catch (const libsumo::TraCIException&) {
    return {};
  }
}

void TrafficSim::AddEgo(const EgoSpec& ego) {
  Impl& m = *impl_;
  libsumo::VehicleType::copy(kEgoBaseType, kEgoType);
  libsumo::VehicleType::setLength(kEgoType, ego.length_m);
  libsumo::VehicleType::setWidth(kEgoType, ego.width_m);
  libsumo::Route::add("roadschool_ego_route", ego.edges);
  libsumo::Vehicle::add(kEgoId, "roadschool_ego_route", kEgoType, "now",
                        std::to_string(ego.lane_index), Num(ego.front_s_m), Num(ego.speed_mps));
  // the ego goes where we put it: SUMO must not steer, slow or remove it
  libsumo::Vehicle::setSpeedMode(kEgoId, 0);
  libsumo::Vehicle::setLaneChangeMode(kEgoId, 0);
  const int lane = m.net->edges()[m.net->FindEdge(ego.edges.front())].lanes[ego.lane_index];
  double heading;
  const Vec2 front = m.net->lanes()[lane].PointAt(ego.front_s_m, &heading);
  m.ego_pose = {front.x - 0.5 * ego.length_m * std::cos(heading),
                front.y - 0.5 * ego.length_m * std::sin(heading), heading};
  m.ego_length_m = ego.length_m;
  m.has_ego = true;
  m.ego_route_edges = ego.edges.size();
  m.ego_route_intact = true;
  ego_in_sumo_ = true;
}

void TrafficSim::AddStoppedVehicle(const std::string& edge, int lane_index, double front_s_m,
                                   double duration_s) {
  Impl& m = *impl_;
  const std::string id = "s" + std::to_string(m.next_vehicle++);
  libsumo::Route::add("r" + id, {edge});
  libsumo::Vehicle::add(id, "r" + id, kFleet[1].id, "now", std::to_string(lane_index), Num(front_s_m), "0");
  libsumo::Vehicle::setStop(id, edge, front_s_m, lane_index, duration_s);
  m.Lookup(id, false).role = ActorRole::kObstacle;
}

ActorHandle TrafficSim::AddEventVehicle(const EventVehicle& v) {
  Impl& m = *impl_;
  const std::string id = "e" + std::to_string(m.next_vehicle++);
  const char* type = v.kind == "police"      ? "rs_police"
                     : v.kind == "ambulance" ? "rs_ambulance"
                     : v.kind == "roadworks" ? "rs_roadworks"
                                             : kFleet[1].id;
  try {
    libsumo::Route::add("r" + id, v.edges);
    libsumo::Vehicle::add(id, "r" + id, type, "now", std::to_string(v.lane_index), Num(v.front_s_m),
                          Num(std::max(0.0, v.speed_mps)));
    if (v.stand_s >= 0.0) {
      // held at 0 m/s until it is in, then stopped where it stands (Step): a stop SUMO makes, unlike a
      // speed it is told, is never teleported away as a blocked vehicle
      libsumo::Vehicle::setSpeed(id, 0.0);
      libsumo::Vehicle::setLaneChangeMode(id, 0);
    }
    // bits 0-2 (safe speed, accel, decel bounds) kept; right of way and red lights ignored
    if (v.ignore_signals) libsumo::Vehicle::setSpeedMode(id, 7);
    if (v.speed_factor != 1.0) libsumo::Vehicle::setSpeedFactor(id, v.speed_factor);
  } catch (const libsumo::TraCIException& e) {
    throw std::runtime_error("SUMO refused an event's vehicle on edge '" + v.edges.front() + "': " + e.what());
  }
  Impl::Known& k = m.Lookup(id, false);
  k.role = v.role;
  m.event_actors[k.handle] = {id, false, false, v.stand_s};
  return k.handle;
}

ActorHandle TrafficSim::AddEventPedestrian(const std::string& edge, double pos_m) {
  Impl& m = *impl_;
  const std::string id = "q" + std::to_string(m.next_person++);
  libsumo::Person::add(id, edge, pos_m);
  libsumo::Person::appendWaitingStage(id, kMaxEventWait_s);
  ++m.persons_alive;
  Impl::Known& k = m.Lookup(id, true);
  k.role = ActorRole::kScenario;
  m.event_actors[k.handle] = {id, true, false};
  return k.handle;
}

ActorHandle TrafficSim::ReserveHandle() { return impl_->next_handle++; }

bool TrafficSim::is_present(ActorHandle h) const {
  const Impl::EventActor& e = impl_->Event(h);
  if (e.gone) return false;
  try {
    return e.person ? !libsumo::Person::getRoadID(e.id).empty() : !libsumo::Vehicle::getRoadID(e.id).empty();
  } catch (const libsumo::TraCIException&) {
    return false;
  }
}

void TrafficSim::BrakeEventVehicle(ActorHandle h, double decel_mps2) {
  EventCommand("brake an event vehicle", [&] {
    const std::string& id = impl_->Event(h).id;
    // the brake is ours, not the car-following model's: its bound is the deceleration asked for
    libsumo::Vehicle::setDecel(id, decel_mps2);
    libsumo::Vehicle::setEmergencyDecel(id, std::max(decel_mps2, libsumo::Vehicle::getEmergencyDecel(id)));
    libsumo::Vehicle::setSpeed(id, 0.0);
  });
}

void TrafficSim::ReleaseEventVehicle(ActorHandle h) {
  EventCommand("release an event vehicle", [&] {
    const std::string& id = impl_->Event(h).id;
    if (libsumo::Vehicle::getStopState(id) & 1) libsumo::Vehicle::resume(id);  // bit 0: stopped
    impl_->event_actors.at(h).stand_s = -1.0;
    libsumo::Vehicle::setSpeed(id, -1.0);
    libsumo::Vehicle::setLaneChangeMode(id, 1621);  // SUMO's default again
  });
}

void TrafficSim::PlaceEventActor(ActorHandle h, const Pose2& centre, double speed_mps) {
  EventCommand("move an event actor", [&] {
    Impl& m = *impl_;
    const Impl::EventActor& e = m.Event(h);
    Impl::Known& k = m.known.at(e.id);
    const Vec2 front = centre.ToWorld({0.5 * k.length_m, 0.0});
    if (e.person) {
      libsumo::Person::moveToXY(e.id, "", front.x, front.y, YawToCompassDeg(centre.yaw_rad), 2, kEgoMatchRadius_m);
    } else {
      libsumo::Vehicle::moveToXY(e.id, "", -1, front.x, front.y, YawToCompassDeg(centre.yaw_rad), 2,
                                 kEgoMatchRadius_m);
    }
    k.placed_speed_mps = speed_mps;
  });
}

void TrafficSim::RemoveEventActor(ActorHandle h) {
  Impl& m = *impl_;
  Impl::EventActor& e = m.event_actors.at(h);
  if (e.gone) return;
  try {
    if (e.person) {
      libsumo::Person::remove(e.id);
    } else {
      libsumo::Vehicle::remove(e.id);
    }
  } catch (const libsumo::TraCIException&) {
  }
  e.gone = true;
}

void TrafficSim::RemoveBackgroundVehicles(const std::vector<ActorHandle>& handles) {
  Impl& m = *impl_;
  for (ActorHandle h : handles) {
    for (const auto& [id, k] : m.known) {
      if (k.handle != h || k.role != ActorRole::kTraffic || id == kEgoId) continue;
      try {
        libsumo::Vehicle::remove(id);
      } catch (const libsumo::TraCIException&) {  // a person's id, or gone already
      }
      break;
    }
  }
}

void TrafficSim::CapSpeeds(const std::vector<std::pair<ActorHandle, double>>& caps) {
  Impl& m = *impl_;
  constexpr double kResend_mps = 0.05;  // a cap this near the one SUMO has is not sent again
  std::unordered_map<ActorHandle, double>& now = m.capped_next;
  now.clear();
  const auto set = [&](ActorHandle h, double speed) {
    const auto id = m.id_of.find(h);
    if (id == m.id_of.end()) return false;
    try {
      libsumo::Vehicle::setSpeed(id->second, speed);  // -1: SUMO's own speed again
      return true;
    } catch (const libsumo::TraCIException&) {
      return false;  // gone (arrived, teleported away)
    }
  };
  for (const auto& [h, cap] : caps) {
    if (m.event_actors.count(h)) continue;  // an event's script drives it
    const auto was = m.capped.find(h);
    if (was != m.capped.end() && std::abs(was->second - cap) < kResend_mps) {
      now.emplace(h, was->second);
    } else if (set(h, cap)) {
      now.emplace(h, cap);
    }
  }
  for (const auto& [h, cap] : m.capped) {
    if (!now.count(h)) set(h, -1.0);
  }
  m.capped.swap(now);
}

void TrafficSim::ForceSignal(const std::string& tl, const std::string& letters) {
  EventCommand("set a light", [&] {
    Impl& m = *impl_;
    if (!m.forced_programs.count(tl)) m.forced_programs[tl] = libsumo::TrafficLight::getProgram(tl);
    libsumo::TrafficLight::setRedYellowGreenState(tl, letters);
  });
}

void TrafficSim::RestoreSignal(const std::string& tl) {
  EventCommand("restore a light", [&] {
    Impl& m = *impl_;
    auto it = m.forced_programs.find(tl);
    if (it == m.forced_programs.end()) return;
    libsumo::TrafficLight::setProgram(tl, it->second);
    m.forced_programs.erase(it);
  });
}

void TrafficSim::AddStandingPedestrian(const std::string& edge, double pos_m, double duration_s) {
  Impl& m = *impl_;
  const std::string id = "p" + std::to_string(m.next_person++);
  libsumo::Person::add(id, edge, pos_m);
  libsumo::Person::appendWaitingStage(id, duration_s);
  ++m.persons_alive;
}

void TrafficSim::Step() {
  Impl& m = *impl_;
  const double now = libsumo::Simulation::getTime();
  // random trips: fill the network at the start, then top up at its fringe
  const bool initial = now <= 0.0;
  for (int k = 0; m.vehicles_alive < m.config.vehicles && (initial || k < kMaxInsertPerStep); ++k) {
    const int before = m.vehicles_alive;
    m.InsertRandomTrip(initial);
    if (m.vehicles_alive == before) break;
  }
  // explicit flows, evenly spaced
  for (size_t f = 0; f < m.config.flows.size(); ++f) {
    const Flow& flow = m.config.flows[f];
    if (flow.vehicles_per_hour <= 0.0 || now + 1e-9 < m.flow_next_s[f]) continue;
    m.Insert(m.net->FindEdge(flow.from_edge), m.net->FindEdge(flow.to_edge), m.PickType(), "base");
    m.flow_next_s[f] += 3600.0 / flow.vehicles_per_hour;
  }
  for (int k = 0; m.persons_alive < m.config.pedestrians && (initial || k < 1); ++k) {
    const int before = m.persons_alive;
    m.InsertPedestrian();
    if (m.persons_alive == before) break;
  }

  libsumo::Simulation::step();

  // event vehicles that stand: stopped where SUMO has put them
  for (auto& [handle, e] : m.event_actors) {
    if (e.stand_s <= 0.0 || e.gone || e.person) continue;
    try {
      const std::string lane = libsumo::Vehicle::getLaneID(e.id);
      if (lane.empty()) continue;  // not in yet
      libsumo::Vehicle::setStop(e.id, libsumo::Vehicle::getRoadID(e.id), libsumo::Vehicle::getLanePosition(e.id),
                                libsumo::Vehicle::getLaneIndex(e.id), e.stand_s);
      e.stand_s = 0.0;
    } catch (const libsumo::TraCIException&) {
      // pending: SUMO has not inserted it yet
    }
  }

  // bookkeeping of who left
  if (libsumo::Simulation::getArrivedNumber() > 0) {
    for (const std::string& id : libsumo::Simulation::getArrivedIDList()) {
      if (id == kEgoId) {
        ego_in_sumo_ = false;
      } else {
        --m.vehicles_alive;
      }
      m.known.erase(id);
    }
  }
  if (libsumo::Simulation::getArrivedPersonNumber() > 0) {
    for (const std::string& id : libsumo::Simulation::getArrivedPersonIDList()) {
      --m.persons_alive;
      m.known.erase(id);
    }
  }
}

void TrafficSim::ReadActors(std::vector<Actor>* out) {
  Impl& m = *impl_;
  out->clear();
  const auto read = [&](const std::string& id, bool person) {
    Impl::Known& k = m.Lookup(id, person);
    const libsumo::TraCIPosition front =
        person ? libsumo::Person::getPosition(id, true) : libsumo::Vehicle::getPosition(id, true);
    const double yaw = CompassDegToYaw(person ? libsumo::Person::getAngle(id)
                                              : libsumo::Vehicle::getAngle(id));
    Actor a;
    a.handle = k.handle;
    a.kind = person ? ActorKind::kPedestrian : ActorKind::kVehicle;
    // SUMO reports the front bumper: the centre is half a length behind it
    a.pose = {front.x - 0.5 * k.length_m * std::cos(yaw), front.y - 0.5 * k.length_m * std::sin(yaw),
              yaw};
    a.speed_mps = person ? libsumo::Person::getSpeed(id) : libsumo::Vehicle::getSpeed(id);
    a.length_m = k.length_m;
    a.width_m = k.width_m;
    // the lane: SUMO is asked again only when the actor has left the lane it was on
    if (k.lane < 0 || !m.OnLane(k.lane, a.pose.Position())) {
      k.lane = m.net->FindLane(person ? libsumo::Person::getLaneID(id) : libsumo::Vehicle::getLaneID(id));
    }
    a.lane = k.lane;
    a.z_m = front.z;
    a.role = k.role;
    // placed by an event this step: SUMO's speed of a moved actor is not its own
    if (k.placed_speed_mps >= 0.0) a.speed_mps = k.placed_speed_mps, k.placed_speed_mps = -1.0;
    out->push_back(a);
  };
  for (const std::string& id : libsumo::Vehicle::getIDList()) {
    if (id != kEgoId) read(id, false);
  }
  if (m.persons_alive > 0) {
    for (const std::string& id : libsumo::Person::getIDList()) read(id, true);
  }
}

bool DecodeSignalLetter(char letter, Light* out) {
  switch (letter) {
    case 'r': *out = Light::kRed; return true;
    case 'u': *out = Light::kRedAmber; return true;
    case 'y': *out = Light::kAmber; return true;
    case 'Y': *out = Light::kAmberPriority; return true;
    case 'g': *out = Light::kGreenMinor; return true;
    case 'G': *out = Light::kGreenPriority; return true;
    case 's': *out = Light::kGreenStop; return true;
    case 'o': *out = Light::kOffBlinking; return true;
    case 'O': *out = Light::kOff; return true;
    default: return false;
  }
}

char SignalLetter(Light light) {
  static constexpr char kLetters[] = {'r', 'u', 'y', 'Y', 'g', 'G', 's', 'o', 'O'};
  const size_t i = static_cast<size_t>(light);
  return i < sizeof kLetters ? kLetters[i] : 'O';
}

void TrafficSim::ReadLights(std::vector<LightState>* out) {
  const Impl& m = *impl_;
  const double now = libsumo::Simulation::getTime();
  out->resize(m.light_ids.size());
  for (size_t i = 0; i < m.light_ids.size(); ++i) {
    LightState& l = (*out)[i];
    // a light's state holds until its next switch: read it again only then
    if (!l.id.empty() && now + 1e-9 < l.next_switch_s) continue;
    l.id = m.light_ids[i];
    // SUMO's letters become Lights here, once
    const std::string letters = libsumo::TrafficLight::getRedYellowGreenState(m.light_ids[i]);
    l.state.resize(letters.size());
    for (size_t k = 0; k < letters.size(); ++k) {
      if (!DecodeSignalLetter(letters[k], &l.state[k])) {
        throw std::runtime_error("SUMO traffic light '" + l.id + "' link " + std::to_string(k) +
                                 ": signal letter '" + std::string(1, letters[k]) +
                                 "' is not one SUMO 1.15 defines (ruyYgGsoO)");
      }
    }
    l.next_switch_s = libsumo::TrafficLight::getNextSwitch(m.light_ids[i]);
  }
}

void TrafficSim::PushEgo(const Pose2& centre, const std::string& edge_hint, bool on_route) {
  Impl& m = *impl_;
  m.ego_pose = centre;
  if (!ego_in_sumo_) return;
  const Vec2 front = centre.ToWorld({0.5 * m.ego_length_m, 0.0});
  try {
    // on its route, keepRoute=1: SUMO maps the ego onto its route's lanes only. keepRoute=2 maps it
    // to whatever lane it is on, off its route too, but inside a junction it may pick another link's
    // internal lane, and SUMO 1.15 then keeps the ego registered on lanes it no longer occupies: a
    // car asking for its back position there fails an assertion (MSVehicle::getBackPositionOnLane,
    // docs/sumo.md). Once mapped off its route, SUMO has replaced the ego's route: 2 from then on.
    const bool keep_route = on_route && m.ego_route_intact;
    libsumo::Vehicle::moveToXY(kEgoId, edge_hint, -1, front.x, front.y, YawToCompassDeg(centre.yaw_rad),
                               keep_route ? 1 : 2, kEgoMatchRadius_m);
    if (!keep_route && m.ego_route_intact) {
      m.ego_route_intact = libsumo::Vehicle::getRoute(kEgoId).size() == m.ego_route_edges;
    }
  } catch (const libsumo::TraCIException&) {
    ego_in_sumo_ = false;  // not inserted or removed by SUMO; traffic no longer sees it
  }
}

void TrafficSim::RemoveEgo() {
  if (impl_->has_ego) libsumo::Vehicle::remove(kEgoId);
}

double TrafficSim::time_s() const { return libsumo::Simulation::getTime(); }
int TrafficSim::vehicle_count() const { return impl_->vehicles_alive; }
int TrafficSim::pedestrian_count() const { return impl_->persons_alive; }

}  // namespace roadschool::traffic
