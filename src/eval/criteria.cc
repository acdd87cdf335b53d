#include "roadschool/eval/criteria.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace roadschool::eval {
namespace {

using map::Control;

// the penalty table of a rule set, its minimum-speed row apart: the rows every set shares
constexpr PenaltyTableT Penalties(PenaltyKind min_speed, double min_speed_factor) {
  return {{
      {EventType::kCollisionPedestrian, "collisions_pedestrian", PenaltyKind::kFactor, 0.50, ""},
      {EventType::kCollisionVehicle, "collisions_vehicle", PenaltyKind::kFactor, 0.60, ""},
      {EventType::kCollisionStatic, "collisions_layout", PenaltyKind::kFactor, 0.65, ""},
      {EventType::kRedLight, "red_light", PenaltyKind::kFactor, 0.70, ""},
      {EventType::kStopSign, "stop_infraction", PenaltyKind::kFactor, 0.80, ""},
      // factor 0 'increases': 1 - % / 100 (Leaderboard 1.0 writes it as that product)
      {EventType::kOutsideRouteLanes, "outside_route_lanes", PenaltyKind::kPercentIncreases, 0.0, ""},
      {EventType::kMinSpeed, "min_speed_infractions", min_speed, min_speed_factor, ""},
      {EventType::kRouteDeviation, "route_dev", PenaltyKind::kFailure, 1.0, "Agent deviated from the route"},
      {EventType::kVehicleBlocked, "vehicle_blocked", PenaltyKind::kFailure, 1.0, "Agent got blocked"},
      {EventType::kRouteTimeout, "route_timeout", PenaltyKind::kFailure, 1.0, "Agent timed out"},
      // the Leaderboard 2.0's PENALTY_VALUE_DICT (YIELD_TO_EMERGENCY_VEHICLE, SCENARIO_TIMEOUT: 0.7); the
      // Leaderboard 1.0 had no such scenarios, and scores them the same
      {EventType::kYieldEmergency, "yield_emergency_vehicle_infractions", PenaltyKind::kFactor, 0.70, ""},
      {EventType::kScenarioTimeout, "scenario_timeouts", PenaltyKind::kFactor, 0.70, ""},
  }};
}

// Every rule set's constants, with their source. Route deviation is the same in all three
// (scenario_runner's InRouteTest: 30 m, or 30% of the route driven over 15 m off; sim/world.h).
const RuleSet kRuleSets[] = {
    {"leaderboard-1.0",
     "carla-simulator/leaderboard, branch leaderboard-1.0: leaderboard/utils/statistics_manager.py "
     "(PENALTY_COLLISION_*, PENALTY_TRAFFIC_LIGHT, PENALTY_STOP; outside lanes x (1 - %/100); no minimum "
     "speed), leaderboard/scenarios/route_scenario.py (SECONDS_GIVEN_PER_METERS 0.8, INITIAL_SECONDS_DELAY "
     "5.0, int(); ActorSpeedAboveThresholdTest below_threshold_max_time 180)",
     Penalties(PenaltyKind::kUnused, 1.0), false, 0, false, 0.8, 5.0, 0.0, 180.0},
    {"leaderboard-2.0",
     "carla-simulator/leaderboard, branches leaderboard-2.0 and master: leaderboard/utils/statistics_manager.py "
     "(PENALTY_VALUE_DICT, PENALTY_PERC_DICT: MIN_SPEED_INFRACTION [0.7, 'decreases']), "
     "leaderboard/scenarios/route_scenario.py (MinimumSpeedRouteTest checkpoints=4, ActorBlockedTest "
     "max_time 180); carla-simulator/scenario_runner, branch leaderboard-2.0: srunner/scenariomanager/timer.py "
     "(RouteTimeoutBehavior MIN_TIMEOUT 300, TIMEOUT_ROUTE_PERC 10)",
     Penalties(PenaltyKind::kPercentDecreases, 0.7), true, 4, false, 0.0, 300.0, 0.10, 180.0},
    {"bench2drive",
     "Thinklab-SJTU/Bench2Drive (v0.0.4): leaderboard/leaderboard/utils/statistics_manager.py "
     "(MIN_SPEED_INFRACTION [0.7, 'unused']), leaderboard/leaderboard/scenarios/route_scenario.py "
     "(MinimumSpeedRouteTest checkpoints=20, an event at every checkpoint; ActorBlockedTest max_time 60), "
     "scenario_runner/srunner/scenariomanager/timer.py (RouteTimeoutBehavior 300 s, 10%)",
     Penalties(PenaltyKind::kUnused, 0.7), true, 20, true, 0.0, 300.0, 0.10, 60.0},
};

// Python's str() of a float rounded to 2 digits, as the Leaderboard writes percentages
std::string PyPercent(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string t = buf;
  while (t.size() > 1 && t.back() == '0') t.pop_back();
  if (t.back() == '.') t += '0';
  return t;
}

constexpr double kTwoWaysBefore_m = 30.0;  // [m] the oncoming lane may be taken this far before a ...TwoWays obstacle
constexpr double kComfortWindow_s = 1.0;   // 20 steps, as Bench2Drive's 20-frame segments
constexpr int kSmoothSteps = 7;            // moving-average width of the comfort signals
constexpr double kMaxLonAccel = 2.40, kMinLonAccel = -4.05, kMaxLatAccel = 4.89;
constexpr double kMaxJerk = 8.37, kMaxYawRate = 0.95;

std::string Fmt(const char* format, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

std::vector<float> Smooth(const std::vector<float>& x) {
  std::vector<float> out(x.size());
  const int half = kSmoothSteps / 2;
  for (size_t i = 0; i < x.size(); ++i) {
    double sum = 0.0;
    int n = 0;
    for (int k = -half; k <= half; ++k) {
      const long j = static_cast<long>(i) + k;
      if (j >= 0 && j < static_cast<long>(x.size())) sum += x[j], ++n;
    }
    out[i] = static_cast<float>(sum / n);
  }
  return out;
}

}  // namespace

const RuleSet& DefaultRules() { return kRuleSets[0]; }

const RuleSet& Rules(const std::string& name) {
  for (const RuleSet& r : kRuleSets) {
    if (name == r.name) return r;
  }
  std::string known;
  for (const std::string& n : RuleSetNames()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("--rules: unknown rule set '" + name + "' (" + known + ")");
}

std::vector<std::string> RuleSetNames() {
  std::vector<std::string> names;
  for (const RuleSet& r : kRuleSets) names.push_back(r.name);
  return names;
}

void ApplyRules(const RuleSet& rules, sim::WorldModel* m) {
  m->blocked_limit_s = rules.blocked_s;
  // a suite's own limit stays: policy fixed, or its own numbers
  const sim::TimeLimit& t = m->route.time_limit;
  const sim::TimeLimit defaults;
  if (t.policy != "leaderboard" || t.seconds_per_m != defaults.seconds_per_m || t.initial_s != defaults.initial_s) {
    return;
  }
  m->timeout_speed_fraction = rules.timeout_speed_fraction;
  m->time_limit_s = rules.timeout_speed_fraction > 0.0
                        ? rules.timeout_initial_s
                        : std::floor(rules.timeout_s_per_m * m->path.length_m() + rules.timeout_initial_s);
}

const PenaltyRule& Rule(EventType type) { return DefaultRules().penalties[static_cast<size_t>(type)]; }
const PenaltyTableT& PenaltyTable() { return DefaultRules().penalties; }
std::string EventName(EventType type) { return Rule(type).name; }

Scores ScoreRoute(const std::vector<Event>& events, double route_completion, const RuleSet& rules) {
  Scores s;
  s.route = std::clamp(route_completion, 0.0, 100.0);
  for (const Event& e : events) {
    const PenaltyRule& r = rules.penalties[static_cast<size_t>(e.type)];
    switch (r.kind) {
      case PenaltyKind::kFactor: s.penalty *= r.factor; break;
      case PenaltyKind::kPercentIncreases: s.penalty *= 1.0 - (1.0 - r.factor) * e.value / 100.0; break;
      case PenaltyKind::kPercentDecreases: s.penalty *= 1.0 - (1.0 - r.factor) * (1.0 - e.value / 100.0); break;
      case PenaltyKind::kUnused:
      case PenaltyKind::kFailure: break;
    }
  }
  s.penalty = std::max(s.penalty, 0.0);
  s.composed = std::max(s.route * s.penalty, 0.0);
  return s;
}

Criteria::Criteria(const sim::WorldModel& model, const RuleSet& rules, CriteriaConfig config)
    : model_(model), rules_(rules), config_(config), min_ttc_s_(std::numeric_limits<double>::infinity()) {
  const map::RoadNetwork& net = *model.net;
  const auto& edges = model.path.edges();
  // the lanes a route may use: every car lane of its edges, and of the junction
  // links between consecutive edges (any lane of the right direction is fine)
  for (size_t i = 0; i < edges.size(); ++i) {
    for (int l : net.edges()[edges[i]].lanes) {
      if (net.lanes()[l].allows_car) route_lanes_.push_back(l);
    }
    if (i + 1 < edges.size()) {
      for (int c : net.CarConnections(edges[i], edges[i + 1])) {
        for (int v : net.connections()[c].via) route_lanes_.push_back(v);
      }
    }
  }
  std::sort(route_lanes_.begin(), route_lanes_.end());
  route_lanes_.erase(std::unique(route_lanes_.begin(), route_lanes_.end()), route_lanes_.end());
  const size_t n = model.path.junctions().size();
  stop_min_speed_.assign(n, std::numeric_limits<double>::infinity());
  // the comfort signals grow a sample a step: room for the whole time limit up front
  // (fmax/fmin, not clamp: a NaN limit gives 0, not a huge size_t)
  const size_t steps = static_cast<size_t>(std::fmin(std::fmax(sim::MaxTimeLimit(model) / model.dt_s, 0.0), 1e5)) + 1;
  lon_accel_.reserve(steps);
  lat_accel_.reserve(steps);
  yaw_rate_.reserve(steps);
  motion_.reserve(steps);
  entered_.assign(n, 0);
}

void Criteria::ScenarioOutcomes(const sim::WorldState& s) {
  reported_.resize(s.events.size(), 0);
  for (size_t i = 0; i < s.events.size(); ++i) {
    const sim::EventStatus& st = s.events[i];
    if (reported_[i]) continue;
    if (st.outcome == "failed to yield") {
      reported_[i] = 1;
      Emit(EventType::kYieldEmergency, s, st.actors.empty() ? -1 : st.actors.back(), 0.0,
           "Agent failed to yield to an emergency vehicle");
    } else if (st.outcome == "scenario timeout") {
      reported_[i] = 1;
      Emit(EventType::kScenarioTimeout, s, -1, 0.0,
           "Agent timed out a scenario (" + model_.events[i].spec.type + ")");
    }
  }
}

bool Criteria::OnRouteLanes(Vec2 p, double route_s) const {
  // passing an obstacle by the oncoming lane is allowed, as the Leaderboard 2.0's ...TwoWays
  // scenarios switch the wrong-direction test off (SwitchWrongDirectionTest(False)) until past it
  for (const sim::PlannedEvent& e : model_.events) {
    if (!e.two_ways || route_s < e.at_m - kTwoWaysBefore_m || route_s > e.end_m) continue;
    for (int l : model_.net->edges()[model_.net->lanes()[e.side_lane].edge].lanes) {
      double d;
      const map::Lane& lane = model_.net->lanes()[l];
      const double ls = lane.Project(p, &d);
      if (lane.allows_car && d <= 0.5 * lane.width_m + 0.1 && ls > 0.0 && ls < lane.shape_s.back()) return true;
    }
  }
  const auto& lanes = model_.net->lanes();
  for (int l : route_lanes_) {
    double d;
    const double s = lanes[l].Project(p, &d);
    if (d <= 0.5 * lanes[l].width_m + 0.1 && s > 0.0 && s < lanes[l].shape_s.back()) return true;
    // lane ends meet junction lanes: be generous within a metre of an end
    if (d <= 0.5 * lanes[l].width_m && (s <= 1.0 || s >= lanes[l].shape_s.back() - 1.0)) return true;
  }
  return false;
}

// the light the ego faces at a junction entry: the link from the lane it is in
// towards the route's next edge (or any link from that lane)
Light Criteria::LightAt(const map::JunctionEntry& j, const sim::WorldState& s) const {
  const map::RoadNetwork& net = *model_.net;
  const map::Connection& planned = net.connections()[j.connection];
  const int from_edge = net.lanes()[planned.from_lane].edge;
  const int to_edge = net.lanes()[planned.to_lane].edge;
  const Vec2 front = s.ego.pose.ToWorld({0.5 * model_.vehicle.length_m, 0.0});
  int lane = planned.from_lane;
  double best = std::numeric_limits<double>::infinity();
  for (int l : net.edges()[from_edge].lanes) {
    if (!net.lanes()[l].allows_car) continue;
    double d;
    net.lanes()[l].Project(front, &d);
    if (d < best) best = d, lane = l;
  }
  const map::Connection* link = nullptr;
  for (int c : net.lanes()[lane].outgoing) {
    const map::Connection& conn = net.connections()[c];
    if (conn.tl.empty()) continue;
    if (!link || net.lanes()[conn.to_lane].edge == to_edge) link = &conn;
    if (net.lanes()[conn.to_lane].edge == to_edge) break;
  }
  if (!link) link = &planned;
  return sim::LinkState(s.lights, link->tl, link->link_index);
}

void Criteria::Emit(EventType type, const sim::WorldState& s, ActorHandle actor, double value,
                    std::string message) {
  events_.push_back({type, s.time_s, s.ego.pose.Position(), actor, value, std::move(message)});
}

void Criteria::MinSpeedCheckpoint(const sim::WorldState& s) {
  double pct = 100.0;
  if (speed_samples_ > 0 && traffic_speed_sum_ > 0.0) {
    pct = std::round(100.0 * ego_speed_sum_ / traffic_speed_sum_ * 100.0) / 100.0;
  }
  if (pct < 100.0 || rules_.min_speed_every_checkpoint) {
    Emit(EventType::kMinSpeed, s, -1, pct, "Average speed is " + PyPercent(pct) + "% of the surrounding traffic's one");
  }
  ego_speed_sum_ = traffic_speed_sum_ = 0.0;
  speed_samples_ = 0;
}

void Criteria::Update(const sim::WorldState& s) {
  new_begin_ = events_.size();
  const Vec2 pos = s.ego.pose.Position();
  const double front_s = s.route_s_m + 0.5 * model_.vehicle.length_m;
  if (first_) {
    prev_front_s_ = front_s;
    prev_pos_ = pos;
    first_ = false;
  }
  progress_m_ = s.progress_m;
  completed_ = s.end == sim::EndReason::kCompleted;

  // collisions: one event per actor per contact episode (the physics' contacts)
  for (const vehicle::Contact& c : s.contacts) {
    const EventType type = c.kind == ActorKind::kPedestrian ? EventType::kCollisionPedestrian
                           : c.kind == ActorKind::kStatic   ? EventType::kCollisionStatic
                                                            : EventType::kCollisionVehicle;
    Emit(type, s, c.actor, 0.0,
         "Agent collided against object with type=" + std::string(ActorKindName(c.kind)) +
             " and id=" + std::to_string(c.actor) + Fmt(" at (x=%.3f, y=%.3f, z=0.000)", pos.x, pos.y));
  }

  // junction entries: red lights and stop signs, as the front bumper crosses the stop line
  const auto& junctions = model_.path.junctions();
  const bool near_route = std::abs(s.route_lateral_m) < 4.0;
  for (size_t i = 0; i < junctions.size(); ++i) {
    const map::JunctionEntry& j = junctions[i];
    if (entered_[i]) continue;
    const bool stop = j.control == Control::kStop || j.control == Control::kAllWayStop;
    const bool light = j.control == Control::kTrafficLight;
    if ((stop || light) && front_s >= j.s_m - config_.stop_zone_m && front_s <= j.s_m + 0.5) {
      stop_min_speed_[i] = std::min(stop_min_speed_[i], std::abs(s.ego.speed_mps));
    }
    if (prev_front_s_ < j.s_m && front_s >= j.s_m && near_route) {
      if (j.control == Control::kTrafficLight) {
        entered_[i] = 1;
        const Light shown = LightAt(j, s);
        if (MustStop(shown)) {
          Emit(EventType::kRedLight, s, -1, 0.0,
               "Agent ran a red light " + j.tl + Fmt(" at (x=%.3f, y=%.3f, z=0.000)", pos.x, pos.y));
        } else if (shown == Light::kGreenStop && stop_min_speed_[i] > config_.stop_speed_mps) {
          // the right-turn arrow ('s') asks for a stop at the line, as a stop sign
          Emit(EventType::kStopSign, s, -1, 0.0,
               "Agent ran a stop at junction " + j.junction + Fmt(" at (x=%.3f, y=%.3f, z=0.000)", pos.x, pos.y));
        }
      }
    }
    if (stop && front_s > j.s_m + 0.5 && prev_front_s_ <= j.s_m + 0.5 && near_route) {
      entered_[i] = 1;
      if (stop_min_speed_[i] > config_.stop_speed_mps) {
        Emit(EventType::kStopSign, s, -1, 0.0,
             "Agent ran a stop at junction " + j.junction + Fmt(" at (x=%.3f, y=%.3f, z=0.000)", pos.x, pos.y));
      }
    }
  }

  ScenarioOutcomes(s);

  // distance outside the route's lanes
  const double ds = Norm(pos - prev_pos_);
  driven_m_ += ds;
  if (ds > 0.0 && !OnRouteLanes(pos, s.route_s_m)) outside_m_ += ds;

  // minimum speed (MinimumSpeedRouteTest): a checkpoint each 1/N of the route, then the
  // ego's mean speed against the mean speed of every background vehicle, over the steps with any
  if (rules_.min_speed_measured) {
    if (s.progress_m - checkpoint_s_ > model_.path.length_m() / rules_.min_speed_checkpoints) {
      MinSpeedCheckpoint(s);
      checkpoint_s_ = s.progress_m;
    }
    double sum = 0.0;
    int vehicles = 0;
    for (const Actor& a : s.actors) {
      if (a.kind == ActorKind::kVehicle) sum += std::abs(a.speed_mps), ++vehicles;
    }
    if (vehicles > 0) {
      traffic_speed_sum_ += sum / vehicles;
      ego_speed_sum_ += std::abs(s.ego.speed_mps);
      ++speed_samples_;
    }
  }

  // time to collision with what is ahead in the ego's corridor, at constant speeds
  for (const Actor& a : s.actors) {
    const Vec2 b = s.ego.pose.ToBody(a.pose.Position());
    if (b.x <= 0.0 || b.x > config_.ttc_range_m) continue;
    if (std::abs(b.y) > 0.5 * (model_.vehicle.width_m + a.width_m) + 0.3) continue;
    const double gap = b.x - 0.5 * (model_.vehicle.length_m + a.length_m);
    const double closing = s.ego.speed_mps - a.speed_mps * std::cos(WrapAngle(a.pose.yaw_rad - s.ego.pose.yaw_rad));
    if (gap > 0.0 && closing > 0.1) min_ttc_s_ = std::min(min_ttc_s_, gap / closing);
  }

  // comfort signals
  lon_accel_.push_back(static_cast<float>(s.ego.accel_mps2));
  lat_accel_.push_back(static_cast<float>(s.ego.speed_mps * s.ego.yaw_rate_radps));
  yaw_rate_.push_back(static_cast<float>(s.ego.yaw_rate_radps));
  motion_.push_back({s.step, static_cast<float>(pos.x), static_cast<float>(pos.y), static_cast<float>(s.ego_z_m),
                     static_cast<float>(s.ego.pose.yaw_rad), lon_accel_.back(), lat_accel_.back(), yaw_rate_.back()});

  prev_front_s_ = front_s;
  prev_pos_ = pos;
}

void Criteria::Finish(const sim::WorldState& s) {
  new_begin_ = events_.size();
  const Vec2 pos = s.ego.pose.Position();
  // routes end short of their last point: the last checkpoint counts past 95%
  if (rules_.min_speed_measured && s.progress_m > 0.95 * model_.path.length_m()) MinSpeedCheckpoint(s);
  if (outside_m_ > 0.0 && driven_m_ > 0.0) {
    const double pct = 100.0 * outside_m_ / driven_m_;
    Emit(EventType::kOutsideRouteLanes, s, -1, pct,
         Fmt("Agent went outside its route lanes for about %.3f meters (%.2f%% of the completed route)",
             outside_m_, pct));
  }
  switch (s.end) {
    case sim::EndReason::kDeviated:
      Emit(EventType::kRouteDeviation, s, -1, 0.0,
           Fmt("Agent deviated from the route at (x=%.3f, y=%.3f, z=0.000)", pos.x, pos.y));
      break;
    case sim::EndReason::kBlocked:
      Emit(EventType::kVehicleBlocked, s, -1, 0.0,
           Fmt("Agent got blocked at (x=%.3f, y=%.3f, z=0.000)", pos.x, pos.y));
      break;
    case sim::EndReason::kTimeout:
      Emit(EventType::kRouteTimeout, s, -1, 0.0, "Route timeout.");
      break;
    default:
      break;
  }
}

double Criteria::route_completion() const {
  if (completed_) return 100.0;
  return std::min(99.999, 100.0 * progress_m_ / model_.path.length_m());
}

Comfort Criteria::comfort() const {
  Comfort c;
  if (lon_accel_.empty()) return c;
  const double dt = model_.dt_s;
  const auto lon = Smooth(lon_accel_), lat = Smooth(lat_accel_), yaw = Smooth(yaw_rate_);
  const size_t window = static_cast<size_t>(std::lround(kComfortWindow_s / dt));
  int windows = 0, good = 0;
  bool window_ok = true;
  for (size_t i = 0; i < lon.size(); ++i) {
    const double jerk = i > 0 ? (lon[i] - lon[i - 1]) / dt : 0.0;
    c.max_lon_accel_mps2 = std::max(c.max_lon_accel_mps2, static_cast<double>(lon[i]));
    c.min_lon_accel_mps2 = std::min(c.min_lon_accel_mps2, static_cast<double>(lon[i]));
    c.max_abs_lat_accel_mps2 = std::max(c.max_abs_lat_accel_mps2, std::abs(static_cast<double>(lat[i])));
    c.max_abs_jerk_mps3 = std::max(c.max_abs_jerk_mps3, std::abs(jerk));
    c.max_abs_yaw_rate_radps = std::max(c.max_abs_yaw_rate_radps, std::abs(static_cast<double>(yaw[i])));
    window_ok &= lon[i] <= kMaxLonAccel && lon[i] >= kMinLonAccel && std::abs(lat[i]) <= kMaxLatAccel &&
                 std::abs(jerk) <= kMaxJerk && std::abs(yaw[i]) <= kMaxYawRate;
    if ((i + 1) % window == 0) {
      ++windows;
      good += window_ok;
      window_ok = true;
    }
  }
  c.comfortable_fraction = windows > 0 ? static_cast<double>(good) / windows : 1.0;
  return c;
}

}  // namespace roadschool::eval
