#include "roadschool/eval/results.h"

#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "roadschool/core/kernels.h"
#include "roadschool/core/process.h"

namespace roadschool::eval {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr int kRoundScore = 6, kRound = 3;  // the Leaderboard's ROUND_DIGITS_SCORE, ROUND_DIGITS

double Round(double v, int digits) {
  const double k = std::pow(10.0, digits);
  return std::round(v * k) / k;
}

// every infraction list a CARLA record has, in the Leaderboard's order
const std::vector<std::string>& InfractionKeys() {
  static const std::vector<std::string> keys = {
      "collisions_layout", "collisions_pedestrian", "collisions_vehicle", "red_light", "stop_infraction",
      "outside_route_lanes", "min_speed_infractions", "yield_emergency_vehicle_infractions",
      "scenario_timeouts", "route_dev", "vehicle_blocked", "route_timeout"};
  return keys;
}

EventType TypeOf(const std::string& name, const std::string& source) {
  for (const PenaltyRule& r : PenaltyTable()) {
    if (name == r.name) return r.type;
  }
  throw InputError(source + ": unknown event type '" + name + "'");
}

bool Penalised(EventType t) {
  const PenaltyKind k = Rule(t).kind;
  return k == PenaltyKind::kFactor;
}

json ScenariosJson(const RouteRecord& r) {
  json out = json::array();
  for (const ScenarioRecord& e : r.scenarios) {
    out.push_back({{"type", e.type},
                   {"at_m", Round(e.at_m, kRound)},
                   {"trigger_m", Round(e.trigger_m, kRound)},
                   {"triggered", e.triggered},
                   {"triggered_s", Round(e.triggered_s, kRound)},
                   {"placed", e.placed},
                   {"outcome", e.outcome},
                   {"mode", e.mode},
                   {"collided", e.collided},
                   {"choice", e.choice}});
  }
  return out;
}

json RecordJson(const RouteRecord& r) {
  json infractions = json::object();
  for (const auto& k : InfractionKeys()) infractions[k] = json::array();
  for (const Event& e : r.events) infractions[EventName(e.type)].push_back(e.message);
  size_t count = 0;
  for (const auto& [k, v] : infractions.items()) count += v.size();
  json events = json::array();
  for (const Event& e : r.events) {
    events.push_back({{"type", EventName(e.type)}, {"t", Round(e.time_s, kRound)}, {"x", Round(e.position.x, kRound)},
                      {"y", Round(e.position.y, kRound)}, {"actor", e.actor}, {"value", Round(e.value, kRound)},
                      {"message", e.message}});
  }
  json j = {
      {"index", r.index},
      {"route_id", r.route_id},
      // CARLA's scenario type for tools that group by it (Bench2Drive's abilities); without events, the route
      {"scenario_name", !r.scenarios.empty()       ? r.scenarios.front().type
                        : !r.scenario_name.empty() ? r.scenario_name
                                                   : r.route_name},
      {"weather_id", r.weather},
      {"save_name", r.route_name + "_rep" + std::to_string(r.repetition)},
      {"town_name", r.town},
      {"status", r.status},
      {"num_infractions", count},
      {"infractions", infractions},
      {"scores",
       {{"score_route", Round(r.scores.route, kRoundScore)},
        {"score_penalty", Round(r.scores.penalty, kRoundScore)},
        {"score_composed", Round(r.scores.composed, kRoundScore)}}},
      {"meta",
       {{"route_length", Round(r.route_length_m, kRound)},
        {"duration_game", Round(r.duration_game_s, kRound)},
        {"duration_system", Round(r.duration_system_s, kRound)}}},
      {"roadschool",
       {{"route", r.route_name},
        {"repetition", r.repetition},
        {"success", r.success},
        {"distance_m", Round(r.distance_m, kRound)},
        {"infractions_per_km", Round(r.infractions_per_km, kRound)},
        {"comfort",
         {{"comfortable_fraction", Round(r.comfort.comfortable_fraction, kRound)},
          {"max_lon_accel_mps2", Round(r.comfort.max_lon_accel_mps2, kRound)},
          {"min_lon_accel_mps2", Round(r.comfort.min_lon_accel_mps2, kRound)},
          {"max_abs_lat_accel_mps2", Round(r.comfort.max_abs_lat_accel_mps2, kRound)},
          {"max_abs_jerk_mps3", Round(r.comfort.max_abs_jerk_mps3, kRound)},
          {"max_abs_yaw_rate_radps", Round(r.comfort.max_abs_yaw_rate_radps, kRound)}}},
        {"min_ttc_s", r.min_ttc_s < 0 ? json(nullptr) : json(Round(r.min_ttc_s, kRound))},
        {"end_reason", r.end_reason},
        {"seed", r.seed},
        {"steps", r.steps},
        {"run_log", r.run_log},
        {"video", r.video},
        {"events", events},
        {"scenarios", ScenariosJson(r)}}}};
  if (!r.teacher_style.empty()) j["roadschool"]["teacher_style"] = r.teacher_style;
  if (!r.failure_message.empty()) j["roadschool"]["failure_message"] = r.failure_message;
  return j;
}

// reads a record's values, each checked finite and in range, so a hand-edited or corrupt file is
// refused naming the file and the key instead of reaching the leaderboard as inf or NaN
struct RecordReader {
  const std::string& source;
  std::string record = "a record";  // "record N" once its index is known

  [[noreturn]] void Bad(const std::string& key, const std::string& what) const {
    throw InputError(source + ": " + record + ": " + key + " " + what);
  }
  double Num(const json& parent, const char* key, double lo, double hi, const std::string& path = "") const {
    const json& v = parent.at(key);
    if (!v.is_number()) Bad(path + key, "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < lo || d > hi) {
      char range[96];
      std::snprintf(range, sizeof range, "is %g, out of range [%g, %g]", d, lo, hi);
      Bad(path + key, range);
    }
    return d;
  }
  int64_t Whole(const json& parent, const char* key, int64_t lo, int64_t hi, const std::string& path = "") const {
    const json& v = parent.at(key);
    if (!v.is_number_integer() || (v.is_number_unsigned() && v.get<uint64_t>() > static_cast<uint64_t>(hi)) ||
        v.get<int64_t>() < lo || v.get<int64_t>() > hi) {
      Bad(path + key, "must be a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return v.get<int64_t>();
  }
};

constexpr double kMaxLength_m = 1e7, kMaxDuration_s = 1e7, kMaxValue = 1e9;

void ReadEvents(const RecordReader& in, const json& events, RouteRecord* r) {
  for (const json& e : events) {
    Event ev;
    ev.type = TypeOf(e.at("type").get<std::string>(), in.source);
    ev.time_s = in.Num(e, "t", 0.0, kMaxDuration_s, "events[].");
    ev.position = {in.Num(e, "x", -kMaxLength_m, kMaxLength_m, "events[]."),
                   in.Num(e, "y", -kMaxLength_m, kMaxLength_m, "events[].")};
    constexpr int64_t kAny = std::numeric_limits<int64_t>::max();
    ev.actor = in.Whole(e, "actor", -kAny, kAny, "events[].");
    ev.value = in.Num(e, "value", -kMaxValue, kMaxValue, "events[].");
    ev.message = e.at("message").get<std::string>();
    r->events.push_back(std::move(ev));
  }
}

// the record's scenario events; only the type is required (the rest is what the run made of them)
void ReadScenarios(const RecordReader& in, const json& list, RouteRecord* r) {
  if (!list.is_array()) in.Bad("roadschool.scenarios", "must be a list of {\"type\": ...}, as docs/results.md gives it");
  for (const json& e : list) {
    if (!e.is_object() || !e.contains("type") || !e.at("type").is_string()) {
      in.Bad("roadschool.scenarios[].type", "must be a CARLA scenario type (a string), as docs/results.md gives it");
    }
    ScenarioRecord sc;
    sc.type = e.at("type").get<std::string>();
    const std::string at = "roadschool.scenarios[].";
    if (e.contains("at_m")) sc.at_m = in.Num(e, "at_m", 0.0, kMaxLength_m, at);
    if (e.contains("trigger_m")) sc.trigger_m = in.Num(e, "trigger_m", -kMaxLength_m, kMaxLength_m, at);
    if (e.contains("triggered_s")) sc.triggered_s = in.Num(e, "triggered_s", -1.0, kMaxDuration_s, at);
    sc.triggered = e.value("triggered", false);
    sc.placed = e.value("placed", false);
    sc.outcome = e.value("outcome", "");
    sc.mode = e.value("mode", "");
    sc.collided = e.value("collided", false);
    sc.choice = e.value("choice", false);
    r->scenarios.push_back(std::move(sc));
  }
}

RouteRecord RecordOf(const json& j, const std::string& source) {
  RouteRecord r;
  RecordReader in{source};
  try {
    r.index = static_cast<int>(in.Whole(j, "index", 0, 100000000));
    in.record = "record " + std::to_string(r.index);
    r.route_id = j.at("route_id").get<std::string>();
    r.weather = j.value("weather_id", "");
    r.town = j.value("town_name", "");
    r.status = j.at("status").get<std::string>();
    if (j.contains("scenario_name")) {
      if (!j.at("scenario_name").is_string()) in.Bad("scenario_name", "must be a string");
      r.scenario_name = j.at("scenario_name").get<std::string>();
    }
    const json& sc = j.at("scores");
    r.scores.route = in.Num(sc, "score_route", 0.0, 100.0, "scores.");
    r.scores.penalty = in.Num(sc, "score_penalty", 0.0, 1.0, "scores.");
    r.scores.composed = in.Num(sc, "score_composed", 0.0, 100.0, "scores.");
    const json& m = j.at("meta");
    r.route_length_m = in.Num(m, "route_length", 0.0, kMaxLength_m, "meta.");
    r.duration_game_s = in.Num(m, "duration_game", 0.0, kMaxDuration_s, "meta.");
    r.duration_system_s = in.Num(m, "duration_system", 0.0, kMaxDuration_s, "meta.");
    const json& x = j.at("roadschool");
    const std::string ours = "roadschool.";
    r.route_name = x.at("route").get<std::string>();
    r.repetition = static_cast<int>(in.Whole(x, "repetition", 0, 1000000, ours));
    r.success = x.at("success").get<bool>();
    r.distance_m = in.Num(x, "distance_m", 0.0, kMaxLength_m, ours);
    r.infractions_per_km = in.Num(x, "infractions_per_km", 0.0, kMaxValue, ours);
    const json& c = x.at("comfort");
    const std::string cp = ours + "comfort.";
    r.comfort = {in.Num(c, "comfortable_fraction", 0.0, 1.0, cp),
                 in.Num(c, "max_lon_accel_mps2", -kMaxValue, kMaxValue, cp),
                 in.Num(c, "min_lon_accel_mps2", -kMaxValue, kMaxValue, cp),
                 in.Num(c, "max_abs_lat_accel_mps2", 0.0, kMaxValue, cp),
                 in.Num(c, "max_abs_jerk_mps3", 0.0, kMaxValue, cp),
                 in.Num(c, "max_abs_yaw_rate_radps", 0.0, kMaxValue, cp)};
    r.min_ttc_s = x.at("min_ttc_s").is_null() ? -1.0 : in.Num(x, "min_ttc_s", 0.0, kMaxDuration_s, ours);
    r.end_reason = x.at("end_reason").get<std::string>();
    r.seed = x.at("seed").get<uint64_t>();
    r.steps = x.contains("steps") ? in.Whole(x, "steps", 0, std::numeric_limits<int64_t>::max(), ours) : 0;
    r.run_log = x.value("run_log", "");
    r.video = x.value("video", "");
    r.failure_message = x.value("failure_message", "");
    r.teacher_style = x.value("teacher_style", "");
    ReadEvents(in, x.at("events"), &r);
    if (x.contains("scenarios") && !x.at("scenarios").is_null()) ReadScenarios(in, x.at("scenarios"), &r);
  } catch (const json::exception& e) {
    throw InputError(source + ": not a roadschool route record (" + e.what() + ")");
  }
  return r;
}

// the file's own keys: what was run, its figures, the whole run it is part of, and what decides it
json FileBlockJson(const Results& results, const Summary& sum, int total) {
  json config = json::object();
  if (!results.config_json.empty()) config = json::parse(results.config_json);
  return {{"suite", results.suite},
          {"suite_file", results.suite_file},
          {"agent", results.agent},
          {"track", results.track},
          {"rules", results.rules},
          {"success_rate", Round(sum.success_rate, kRound)},
          {"infractions_per_km", Round(sum.infractions_per_km, kRound)},
          {"km_driven", Round(sum.km_driven, kRound)},
          {"config", config},
          {"shards",
           {{"count", results.shard_count},
            {"present", results.shards},
            {"run_total", results.run_total > 0 ? results.run_total : total}}},
          {"fingerprint", results.fingerprint_json.empty() ? json(nullptr)
                                                           : json::parse(results.fingerprint_json)},
          {"versions", {{"roadschool", ROADSCHOOL_VERSION}, {"sumo", "1.15"}, {"box2d", "2.4"},
                        {"kernels", KernelsDescription()}}}};
}

}  // namespace

std::vector<std::string> SensorIcons(const agents::SensorSpec& sensors) {
  if (sensors.privileged) return {"privileged"};
  std::vector<std::string> icons;
  for (int i = 0; i < sensors.cameras + (sensors.tele ? 1 : 0); ++i) icons.push_back("carla_camera");
  if (sensors.bev) icons.push_back("roadschool_bev");
  if (sensors.radar) icons.push_back("carla_radar");
  // every agent's measurements: its target point in its own frame (position, heading), its speed
  icons.insert(icons.end(), {"carla_gnss", "carla_imu", "carla_speedometer"});
  return icons;
}

std::string MetricInfoJson(const std::vector<MotionSample>& motion) {
  // CARLA's frame is left-handed (x forward east, y south here, z up), angles in degrees
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  // in step order (the script reads the frames in the file's order)
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const MotionSample& m : motion) {
    const double c = std::cos(m.yaw_rad), s = std::sin(m.yaw_rad);
    const double ax = m.lon_accel_mps2 * c - m.lat_accel_mps2 * s;  // map frame
    const double ay = m.lon_accel_mps2 * s + m.lat_accel_mps2 * c;
    out[std::to_string(m.step)] = {
        {"acceleration", {Round(ax, 6), Round(-ay, 6), 0.0}},
        {"angular_velocity", {0.0, 0.0, Round(-m.yaw_rate_radps * kDeg, 6)}},
        {"forward_vector", {Round(c, 6), Round(-s, 6), 0.0}},
        {"right_vector", {Round(s, 6), Round(c, 6), 0.0}},
        {"location", {Round(m.x_m, 3), Round(-m.y_m, 3), Round(m.z_m, 3)}},
        {"rotation", {0.0, 0.0, Round(-m.yaw_rad * kDeg, 6)}},  // roll, pitch, yaw
    };
  }
  return out.dump();
}

std::vector<ScenarioRecord> ScenarioRecords(const sim::WorldModel& model, const std::vector<sim::EventStatus>& status) {
  std::vector<ScenarioRecord> out;
  for (size_t i = 0; i < model.events.size(); ++i) {
    const sim::PlannedEvent& e = model.events[i];
    ScenarioRecord sc;
    sc.type = e.spec.type;
    sc.at_m = e.at_m;
    sc.trigger_m = e.trigger_time_s >= 0.0 ? -1.0 : e.trigger_m;
    sc.choice = e.choice;
    if (i < status.size()) {
      sc.triggered = status[i].triggered;
      sc.triggered_s = status[i].triggered_s;
      sc.placed = status[i].placed;
      sc.outcome = status[i].outcome;
      sc.mode = status[i].mode;
      sc.collided = status[i].collided;
    }
    out.push_back(std::move(sc));
  }
  return out;
}

void Finalize(RouteRecord* r, const std::string& failure_message) {
  // the Leaderboard's status: Perfect / Completed when the route was completed, else Failed - why
  std::string failure = failure_message;
  int infractions = 0, penalised = 0;
  for (const Event& e : r->events) {
    ++infractions;
    penalised += Penalised(e.type);
    if (Rule(e.type).kind == PenaltyKind::kFailure && failure.empty()) failure = Rule(e.type).failure;
  }
  const bool completed = r->scores.route >= 100.0;
  if (completed) {
    r->status = infractions > 0 ? "Completed" : "Perfect";
  } else {
    r->status = failure.empty() ? "Failed" : "Failed - " + failure;
  }
  bool only_min_speed = true;
  for (const Event& e : r->events) only_min_speed &= e.type == EventType::kMinSpeed;
  r->success = completed && only_min_speed;
  const double km = r->route_length_m / 1000.0 * r->scores.route / 100.0;
  r->infractions_per_km = penalised / std::max(km, 0.001);
}

RouteRecord FailedRecord(int index, const std::string& route_id, const std::string& route_name, int repetition,
                         const std::string& town, const std::string& weather, double route_length_m,
                         const std::string& failure_message, double duration_system_s) {
  RouteRecord r;
  r.index = index;
  r.route_id = route_id;
  r.route_name = route_name;
  r.repetition = repetition;
  r.town = town;
  r.weather = weather;
  r.route_length_m = route_length_m;
  r.duration_system_s = duration_system_s;
  r.scores = {0.0, 1.0, 0.0};
  r.end_reason = failure_message;
  Finalize(&r, failure_message);
  return r;
}

Summary Summarize(const Results& results) {
  Summary s;
  s.records = static_cast<int>(results.records.size());
  const int total = std::max(results.total, s.records);
  s.status = "Perfect";
  int penalised = 0, successes = 0;
  for (const RouteRecord& r : results.records) {
    s.driving_score += r.scores.composed / total;
    s.route_completion += r.scores.route / total;
    s.infraction_penalty += r.scores.penalty / total;
    s.km_driven += r.route_length_m / 1000.0 * r.scores.route / 100.0;
    successes += r.success;
    for (const Event& e : r.events) penalised += Penalised(e.type);
    const bool failed = r.status.rfind("Failed", 0) == 0;
    if (failed) {
      s.status = "Failed";
    } else if (s.status == "Perfect" && r.status != "Perfect") {
      s.status = r.status;
    }
  }
  s.success_rate = total > 0 ? static_cast<double>(successes) / total : 0.0;
  s.infractions_per_km = penalised / std::max(s.km_driven, 0.001);
  return s;
}

std::string RecordToJson(const RouteRecord& r) { return RecordJson(r).dump(2); }

RouteRecord RecordFromJson(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(source + ": not JSON (" + e.what() + ")");
  }
  return RecordOf(j, source);
}

std::string ToJson(const Results& in) {
  Results results = in;
  std::sort(results.records.begin(), results.records.end(),
            [](const RouteRecord& a, const RouteRecord& b) { return a.index < b.index; });
  const int total = std::max(results.total, static_cast<int>(results.records.size()));
  const Summary sum = Summarize(results);

  // the global record, as compute_global_statistics
  json global;
  global["index"] = -1;
  global["route_id"] = -1;
  global["status"] = sum.status;
  std::map<std::string, double> per_km;
  for (const auto& k : InfractionKeys()) per_km[k] = 0.0;
  json means = {{"score_composed", 0.0}, {"score_route", 0.0}, {"score_penalty", 0.0}};
  means["score_composed"] = Round(sum.driving_score, kRoundScore);
  means["score_route"] = Round(sum.route_completion, kRoundScore);
  means["score_penalty"] = Round(sum.infraction_penalty, kRoundScore);
  json std_dev = {{"score_composed", 0.0}, {"score_route", 0.0}, {"score_penalty", 0.0}};
  json exceptions = json::array();
  double total_length = 0, game = 0, system = 0;
  for (const RouteRecord& r : results.records) {
    total_length += r.route_length_m;
    game += r.duration_game_s;
    system += r.duration_system_s;
    if (r.status.rfind("Failed", 0) == 0) exceptions.push_back({r.route_id, r.index, r.status});
    for (const Event& e : r.events) {
      // outside_route_lanes counts metres (the Leaderboard reads them off the message)
      per_km[EventName(e.type)] += e.type == EventType::kOutsideRouteLanes ? 0.0 : 1.0;
    }
  }
  if (results.records.size() > 1) {
    const std::pair<const char*, double> keys[] = {{"score_composed", sum.driving_score},
                                                   {"score_route", sum.route_completion},
                                                   {"score_penalty", sum.infraction_penalty}};
    for (const auto& [key, mean] : keys) {
      double acc = 0.0;
      for (const RouteRecord& r : results.records) {
        const double v = std::string(key) == "score_composed" ? r.scores.composed
                         : std::string(key) == "score_route"  ? r.scores.route
                                                              : r.scores.penalty;
        acc += (v - mean) * (v - mean);
      }
      std_dev[key] = Round(std::sqrt(acc / (results.records.size() - 1)), kRound);
    }
  }
  double outside_m = 0.0;
  for (const RouteRecord& r : results.records) {
    for (const Event& e : r.events) {
      if (e.type == EventType::kOutsideRouteLanes) outside_m += e.value / 100.0 * r.distance_m;
    }
  }
  json infractions = json::object();
  const double km = std::max(sum.km_driven, 0.001);
  for (auto& [k, v] : per_km) {
    infractions[k] = k == "outside_route_lanes" ? Round(outside_m / 1000.0, kRound) : Round(v / km, kRound);
  }
  global["infractions"] = infractions;
  global["scores_mean"] = means;
  global["scores_std_dev"] = std_dev;
  global["meta"] = {{"total_length", Round(total_length, kRound)},
                    {"duration_game", Round(game, kRound)},
                    {"duration_system", Round(system, kRound)},
                    {"exceptions", exceptions}};

  json records = json::array();
  for (const RouteRecord& r : results.records) records.push_back(RecordJson(r));
  const bool finished = static_cast<int>(results.records.size()) == total;
  std::string entry_status = finished ? "Finished" : "Started";
  for (const RouteRecord& r : results.records) {
    if (r.status.find("Simulation crashed") != std::string::npos) entry_status = "Crashed";
  }
  // as Python's str() of a rounded float, which the Leaderboard writes
  const auto s = [](double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6f", v);
    std::string t = buf;
    while (t.size() > 1 && t.back() == '0') t.pop_back();
    if (t.back() == '.') t += '0';
    return t;
  };
  json out;
  out["_checkpoint"] = {{"global_record", global},
                        {"progress", {static_cast<int>(results.records.size()), total}},
                        {"records", records}};
  out["entry_status"] = entry_status;
  out["eligible"] = entry_status == "Finished";
  out["sensors"] = results.sensors;
  out["values"] = {s(means["score_composed"]),
                   s(means["score_route"]),
                   s(means["score_penalty"]),
                   s(infractions["collisions_pedestrian"]),
                   s(infractions["collisions_vehicle"]),
                   s(infractions["collisions_layout"]),
                   s(infractions["red_light"]),
                   s(infractions["stop_infraction"]),
                   s(infractions["outside_route_lanes"]),
                   s(infractions["route_dev"]),
                   s(infractions["route_timeout"]),
                   s(infractions["vehicle_blocked"]),
                   s(infractions["yield_emergency_vehicle_infractions"]),
                   s(infractions["scenario_timeouts"]),
                   s(infractions["min_speed_infractions"])};
  out["labels"] = {"Avg. driving score", "Avg. route completion", "Avg. infraction penalty",
                   "Collisions with pedestrians", "Collisions with vehicles", "Collisions with layout",
                   "Red lights infractions", "Stop sign infractions", "Off-road infractions",
                   "Route deviations", "Route timeouts", "Agent blocked",
                   "Yield emergency vehicles infractions", "Scenario timeouts", "Min speed infractions"};
  out["roadschool"] = FileBlockJson(results, sum, total);
  return out.dump(2);
}

Results ReadResults(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the results file");
  std::stringstream ss;
  ss << in.rdbuf();
  json j;
  try {
    j = json::parse(ss.str());
  } catch (const json::exception& e) {
    throw InputError(path + ": not JSON (" + e.what() + "); was it written by roadschool eval?");
  }
  Results r;
  try {
    const json& x = j.at("roadschool");
    r.suite = x.at("suite").get<std::string>();
    r.suite_file = x.value("suite_file", "");
    r.agent = x.at("agent").get<std::string>();
    r.track = x.at("track").get<std::string>();
    r.rules = x.value("rules", "");
    r.sensors = j.value("sensors", std::vector<std::string>{});
    r.config_json = x.value("config", json::object()).dump();
    const json& total = j.at("_checkpoint").at("progress").at(1);
    if (!total.is_number_unsigned() || total.get<uint64_t>() > 100000000) {
      throw InputError(path + ": _checkpoint.progress[1] must be the run's route count, a whole number >= 0");
    }
    r.total = total.get<int>();
    r.entry_status = j.value("entry_status", "");
    r.run_total = r.total;
    if (x.contains("shards")) {
      const json& sh = x.at("shards");
      r.shard_count = sh.at("count").get<int>();
      r.shards = sh.at("present").get<std::vector<int>>();
      r.run_total = sh.at("run_total").get<int>();
    }
    if (x.contains("fingerprint") && !x.at("fingerprint").is_null()) r.fingerprint_json = x.at("fingerprint").dump();
    for (const json& rec : j.at("_checkpoint").at("records")) r.records.push_back(RecordOf(rec, path));
  } catch (const json::exception& e) {
    throw InputError(path + ": not a roadschool results file (" + e.what() + ")");
  }
  if (static_cast<size_t>(r.total) < r.records.size()) {
    throw InputError(path + ": _checkpoint.progress says " + std::to_string(r.total) + " routes but there are " +
                     std::to_string(r.records.size()) + " records");
  }
  return r;
}

void WriteFileAtomic(const std::string& path, const std::string& text) {
  if (path.empty()) throw InputError("an empty file name: give a path, e.g. results/run.json");
  const fs::path p(path);
  std::error_code ec;
  if (p.has_parent_path()) {
    fs::create_directories(p.parent_path(), ec);
    if (ec || !fs::is_directory(p.parent_path())) {
      throw InputError(path + ": cannot make the folder " + p.parent_path().string() +
                       (ec ? " (" + ec.message() + ")" : " (a file of that name is in the way)"));
    }
  }
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const DeferTermination defer;  // a SIGTERM waits for the rename (or the clean-up)
  const auto fail = [&](const std::string& why) {
    fs::remove(tmp, ec);
    throw InputError(path + ": " + why);
  };
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError(path + ": cannot write here (" + std::strerror(errno) + "; check the folder is writable)");
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
  const int write_errno = errno;
  if (std::fclose(f) != 0 || !written) fail(std::string("writing failed (") + std::strerror(written ? errno : write_errno) + ")");
  fs::rename(tmp, path, ec);
  if (ec) fail("cannot replace it (" + ec.message() + ")");
}

void WriteResults(const std::string& path, const Results& results) { WriteFileAtomic(path, ToJson(results) + "\n"); }

}  // namespace roadschool::eval
