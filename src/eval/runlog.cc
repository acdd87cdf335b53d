#include "roadschool/eval/runlog.h"

#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

namespace roadschool::eval {
namespace {

constexpr char kMagic[8] = {'R', 'S', 'L', 'O', 'G', '2', '\n', '\0'};
constexpr double kYawScale = 10000.0;  // yaw is stored in 1e-4 rad

template <typename T>
void Append(std::vector<uint8_t>* b, T v) {
  const auto* p = reinterpret_cast<const uint8_t*>(&v);
  b->insert(b->end(), p, p + sizeof v);
}

}  // namespace

RunLogWriter::RunLogWriter(const std::string& path, const RunLogHeader& h) : path_(path), header_(h) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  tmp_ = path + ".tmp." + std::to_string(::getpid());
  f_ = std::fopen(tmp_.c_str(), "wb");
  if (!f_) throw InputError(path + ": cannot write the run log here");
  buf_.reserve(1 << 16);
}

void RunLogWriter::WriteHeader(const sim::WorldState& s) {
  // the lights' order is known once the simulation has stepped
  RunLogHeader& h = header_;
  h.light_ids.clear();
  for (const LightState& l : s.lights) h.light_ids.push_back(l.id);
  const nlohmann::json j = {{"suite_file", h.suite_file}, {"route", h.route}, {"repetition", h.repetition},
                            {"seed", h.seed}, {"agent", h.agent}, {"map", h.map}, {"condition", h.condition},
                            {"dt_s", h.dt_s}, {"vehicle_length_m", h.vehicle_length_m},
                            {"vehicle_width_m", h.vehicle_width_m}, {"route_length_m", h.route_length_m},
                            {"light_ids", h.light_ids}};
  const std::string text = j.dump();
  Put(kMagic, sizeof kMagic);
  const uint32_t n = static_cast<uint32_t>(text.size());
  Put(&n, sizeof n);
  Put(text.data(), text.size());
  header_written_ = true;
}

RunLogWriter::~RunLogWriter() {
  if (f_) std::fclose(f_);  // not closed: the .tmp file stays, the log is not valid
}

void RunLogWriter::Put(const void* p, size_t n) {
  if (std::fwrite(p, 1, n, f_) != n) throw InputError(path_ + ": writing the run log failed (disk full?)");
}

void RunLogWriter::Write(const sim::WorldState& s, const Event* events, size_t n_events) {
  if (!header_written_) WriteHeader(s);
  buf_.clear();
  Append<int64_t>(&buf_, s.step);
  Append<double>(&buf_, s.time_s);
  for (double v : {s.ego.pose.x, s.ego.pose.y, s.ego.pose.yaw_rad, s.ego.speed_mps, s.ego.steer_rad,
                   s.controls.steer, s.controls.throttle, s.controls.brake, s.route_s_m, s.progress_m}) {
    Append<float>(&buf_, static_cast<float>(v));
  }
  // actors: footprints once, at first sight; then handle, position, yaw and speed
  uint32_t fresh = 0;
  for (const Actor& a : s.actors) fresh += a.handle >= static_cast<ActorHandle>(known_.size()) || !known_[a.handle];
  Append<uint32_t>(&buf_, fresh);
  for (const Actor& a : s.actors) {
    if (a.handle < static_cast<ActorHandle>(known_.size()) && known_[a.handle]) continue;
    if (a.handle >= static_cast<ActorHandle>(known_.size())) known_.resize(a.handle + 1, 0);
    known_[a.handle] = 1;
    Append<int32_t>(&buf_, static_cast<int32_t>(a.handle));
    Append<uint8_t>(&buf_, static_cast<uint8_t>(a.kind));
    Append<float>(&buf_, static_cast<float>(a.length_m));
    Append<float>(&buf_, static_cast<float>(a.width_m));
  }
  Append<uint32_t>(&buf_, static_cast<uint32_t>(s.actors.size()));
  for (const Actor& a : s.actors) {
    Append<int32_t>(&buf_, static_cast<int32_t>(a.handle));
    Append<float>(&buf_, static_cast<float>(a.pose.x));
    Append<float>(&buf_, static_cast<float>(a.pose.y));
    Append<int16_t>(&buf_, static_cast<int16_t>(std::lround(WrapAngle(a.pose.yaw_rad) * kYawScale)));
    Append<uint16_t>(&buf_, static_cast<uint16_t>(std::clamp(std::lround(a.speed_mps * 100.0), 0L, 65535L)));
  }
  Append<uint16_t>(&buf_, static_cast<uint16_t>(s.lights.size()));
  for (const LightState& l : s.lights) {
    // SUMO's letters (docs/runlog.md)
    const size_t n = std::min<size_t>(l.state.size(), 255);
    Append<uint8_t>(&buf_, static_cast<uint8_t>(n));
    for (size_t k = 0; k < n; ++k) buf_.push_back(static_cast<uint8_t>(traffic::SignalLetter(l.state[k])));
  }
  Append<uint16_t>(&buf_, static_cast<uint16_t>(n_events));
  for (size_t i = 0; i < n_events; ++i) {
    Append<uint8_t>(&buf_, static_cast<uint8_t>(events[i].type));
    Append<int32_t>(&buf_, static_cast<int32_t>(events[i].actor));
    Append<float>(&buf_, static_cast<float>(events[i].value));
  }
  const uint32_t n = static_cast<uint32_t>(buf_.size());
  Put(&n, sizeof n);
  Put(buf_.data(), buf_.size());
}

void RunLogWriter::Close() {
  if (!f_) return;
  if (!header_written_) WriteHeader(sim::WorldState{});
  const bool ok = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!ok) throw InputError(path_ + ": writing the run log failed");
  std::filesystem::rename(tmp_, path_);
}

RunLogReader::RunLogReader(const std::string& path) : path_(path) {
  f_ = std::fopen(path.c_str(), "rb");
  if (!f_) throw InputError(path + ": cannot open the run log");
  try {
    ReadHeader();
  } catch (...) {
    std::fclose(f_);  // the destructor does not run for a constructor that throws
    f_ = nullptr;
    throw;
  }
}

void RunLogReader::ReadHeader() {
  const std::string& path = path_;
  // every length read from the file is checked against what is left of it before anything is allocated
  struct stat st;
  if (::fstat(::fileno(f_), &st) != 0 || !S_ISREG(st.st_mode)) {
    throw InputError(path + ": not a roadschool run log (not a regular file)");
  }
  left_ = static_cast<uint64_t>(st.st_size);
  char magic[8];
  if (left_ < sizeof magic || std::fread(magic, 1, 8, f_) != 8 || std::memcmp(magic, kMagic, 8) != 0) {
    throw InputError(path + ": not a roadschool run log (written by roadschool eval)");
  }
  left_ -= sizeof magic;
  uint32_t n;
  Get(&n, sizeof n);
  if (n > left_) throw Corrupt("the header's length (" + std::to_string(n) + " bytes) is more than the file holds");
  std::string text(n, '\0');
  Get(text.data(), n);
  try {
    const auto j = nlohmann::json::parse(text);
    if (!j.at("repetition").is_number_unsigned() || j.at("repetition").get<uint64_t>() > 1000000 ||
        !j.at("seed").is_number_unsigned()) {
      throw Corrupt("bad run log header (repetition and seed must be whole numbers >= 0)");
    }
    header_.suite_file = j.at("suite_file");
    header_.route = j.at("route");
    header_.repetition = j.at("repetition");
    header_.seed = j.at("seed");
    header_.agent = j.at("agent");
    header_.map = j.at("map");
    header_.condition = j.at("condition");
    header_.dt_s = j.at("dt_s");
    header_.vehicle_length_m = j.at("vehicle_length_m");
    header_.vehicle_width_m = j.at("vehicle_width_m");
    header_.route_length_m = j.at("route_length_m");
    header_.light_ids = j.at("light_ids").get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": bad run log header (" + e.what() + ")");
  }
  const RunLogHeader& h = header_;
  if (!(h.dt_s > 0.0 && h.dt_s <= 1.0) || !(h.vehicle_length_m >= 0.0 && h.vehicle_length_m < 100.0) ||
      !(h.vehicle_width_m >= 0.0 && h.vehicle_width_m < 100.0) ||
      !(h.route_length_m >= 0.0 && h.route_length_m < 1e7)) {
    throw Corrupt("bad run log header (dt_s, vehicle size or route length out of range)");
  }
  for (const std::string* text : {&h.suite_file, &h.route, &h.agent, &h.map, &h.condition}) {
    for (char c : *text) {
      if (static_cast<unsigned char>(c) < 0x20) throw Corrupt("bad run log header (a name has a control character)");
    }
  }
}

RunLogReader::~RunLogReader() {
  if (f_) std::fclose(f_);
}

InputError RunLogReader::Corrupt(const std::string& what) const {
  return InputError(path_ + ": the run log is truncated or corrupt: " + what);
}

void RunLogReader::Get(void* p, size_t n) {
  if (n > left_ || std::fread(p, 1, n, f_) != n) throw Corrupt("it ends in the middle of a record");
  left_ -= n;
}

bool RunLogReader::Next(RunLogStep* s) {
  if (left_ == 0) return false;
  uint32_t n;
  Get(&n, sizeof n);
  if (n > left_) throw Corrupt("a step's length (" + std::to_string(n) + " bytes) is more than the file holds");
  std::vector<uint8_t> buf(n);
  Get(buf.data(), n);
  size_t at = 0;
  const auto take = [&](auto* v) {
    if (at + sizeof *v > buf.size()) throw Corrupt("a step is shorter than its contents");
    std::memcpy(v, buf.data() + at, sizeof *v);
    at += sizeof *v;
  };
  // a count of items of `size` bytes each must fit in what is left of the step
  const auto fits = [&](uint64_t count, size_t size) {
    if (count * size > buf.size() - at) throw Corrupt("a step counts more items than it holds");
  };
  const auto f32 = [&]() {
    float v;
    take(&v);
    if (!std::isfinite(v)) throw Corrupt("a step has a value that is not a finite number");
    return static_cast<double>(v);
  };
  take(&s->step);
  take(&s->time_s);
  if (!std::isfinite(s->time_s)) throw Corrupt("a step's time is not a finite number");
  s->ego.x = f32(), s->ego.y = f32(), s->ego.yaw_rad = f32();
  s->speed_mps = f32(), s->steer_rad = f32();
  s->controls.steer = f32(), s->controls.throttle = f32(), s->controls.brake = f32();
  s->route_s_m = f32(), s->progress_m = f32();
  uint32_t fresh;
  take(&fresh);
  fits(fresh, 13);
  for (uint32_t i = 0; i < fresh; ++i) {
    int32_t h;
    uint8_t kind;
    take(&h);
    take(&kind);
    if (h < 0) throw Corrupt("an actor has a negative handle");
    if (kind > static_cast<uint8_t>(ActorKind::kStatic)) throw Corrupt("an actor has an unknown kind");
    Footprint& fp = footprints_[h];
    fp.kind = static_cast<ActorKind>(kind);
    fp.length_m = f32();
    fp.width_m = f32();
  }
  uint32_t actors;
  take(&actors);
  fits(actors, 16);
  s->actors.resize(actors);
  for (Actor& a : s->actors) {
    int32_t h;
    int16_t yaw;
    uint16_t speed;
    take(&h);
    const auto fp = footprints_.find(h);
    if (fp == footprints_.end()) throw Corrupt("an actor's footprint was never given");
    a.handle = h;
    a.pose.x = f32(), a.pose.y = f32();
    take(&yaw);
    take(&speed);
    a.pose.yaw_rad = yaw / kYawScale;
    a.speed_mps = speed / 100.0;
    a.kind = fp->second.kind;
    a.length_m = fp->second.length_m;
    a.width_m = fp->second.width_m;
  }
  uint16_t lights;
  take(&lights);
  fits(lights, 1);
  s->lights.resize(lights);
  for (std::vector<Light>& l : s->lights) {
    uint8_t len;
    take(&len);
    fits(len, 1);
    l.resize(len);
    for (uint8_t k = 0; k < len; ++k) {
      if (!traffic::DecodeSignalLetter(static_cast<char>(buf[at + k]), &l[k])) {
        throw InputError(path_ + ": a run log step has a light state that is not a SUMO signal letter");
      }
    }
    at += len;
  }
  uint16_t events;
  take(&events);
  fits(events, 9);
  s->events.resize(events);
  for (Event& e : s->events) {
    uint8_t type;
    int32_t actor;
    take(&type);
    take(&actor);
    if (type >= static_cast<uint8_t>(EventType::kCount)) throw Corrupt("an event has an unknown type");
    e.type = static_cast<EventType>(type);
    e.actor = actor;
    e.value = f32();
    e.time_s = s->time_s;
    e.position = s->ego.Position();
  }
  return true;
}

}  // namespace roadschool::eval
