#include "convert.h"

#include <algorithm>
#include <cmath>
#include <memory>

namespace roadschool::python {
namespace {

// a 0-d array of one value
template <typename T>
py::array Scalar(T value) {
  py::array_t<T> a(std::vector<py::ssize_t>{});
  *a.mutable_data() = value;
  return a;
}

// an array over `data`, which the array then owns
py::array Owning(std::vector<uint8_t>&& data, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<uint8_t>(std::move(data));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<uint8_t>*>(p); });
  return py::array_t<uint8_t>(shape, owned->data(), owner);
}

}  // namespace

py::array TakeImage(render::Image& image) { return Owning(std::move(image.rgb), {image.height, image.width, 3}); }

py::array CopyImage(const render::Image& image) {
  return py::array_t<uint8_t>(std::vector<py::ssize_t>{image.height, image.width, 3}, image.rgb.data());
}

py::array BevArray(render::BevImage& bev) {
  return Owning(std::move(bev.data), {bev.channels, bev.height, bev.width});
}

void AddMeasurements(const agents::Measurements& m, bool radar, py::dict* obs) {
  py::dict& o = *obs;
  o["speed"] = Scalar<float>(static_cast<float>(m.speed_mps));
  o["command"] = Scalar<int8_t>(static_cast<int8_t>(m.command));
  py::array_t<float> target(2);
  target.mutable_at(0) = static_cast<float>(m.target_point.x);
  target.mutable_at(1) = static_cast<float>(m.target_point.y);
  o["target_point"] = target;
  o["route_progress"] = Scalar<float>(static_cast<float>(m.route_progress));
  o["speed_limit"] = Scalar<float>(static_cast<float>(m.speed_limit_mps));
  if (radar) {
    py::array_t<float> scan({agents::kRadarSectors, 2});
    agents::RadarValues(m.radar, scan.mutable_data());
    o["radar"] = scan;
  }
}

py::dict WorldDict(const sim::WorldState& s) {
  py::dict ego;
  ego["x"] = s.ego.pose.x;
  ego["y"] = s.ego.pose.y;
  ego["yaw"] = s.ego.pose.yaw_rad;
  ego["speed"] = s.ego.speed_mps;
  ego["lateral_speed"] = s.ego.lateral_mps;
  ego["yaw_rate"] = s.ego.yaw_rate_radps;
  ego["steer"] = s.ego.steer_rad;
  // actors: handle, kind (0 vehicle, 1 pedestrian, 2 static), role, x, y, yaw, speed, length, width
  py::array_t<double> actors({static_cast<py::ssize_t>(s.actors.size()), py::ssize_t{9}});
  double* a = actors.mutable_data();
  for (const Actor& actor : s.actors) {
    *a++ = static_cast<double>(actor.handle);
    *a++ = static_cast<double>(actor.kind);
    *a++ = static_cast<double>(actor.role);
    *a++ = actor.pose.x;
    *a++ = actor.pose.y;
    *a++ = actor.pose.yaw_rad;
    *a++ = actor.speed_mps;
    *a++ = actor.length_m;
    *a++ = actor.width_m;
  }
  py::dict lights;  // light id -> SUMO's letters, a link each
  for (const LightState& l : s.lights) {
    std::string letters(l.state.size(), 'O');
    for (size_t k = 0; k < l.state.size(); ++k) letters[k] = traffic::SignalLetter(l.state[k]);
    lights[py::str(l.id)] = letters;
  }
  py::dict w;
  w["ego"] = ego;
  w["actors"] = actors;
  w["lights"] = lights;
  w["route_s"] = s.route_s_m;
  w["route_lateral"] = s.route_lateral_m;
  w["progress"] = s.progress_m;
  w["distance"] = s.distance_m;
  w["collisions"] = s.collisions;
  return w;
}

py::list EventList(const std::vector<eval::Event>& events, size_t begin) {
  py::list out;
  for (size_t i = begin; i < events.size(); ++i) {
    const eval::Event& e = events[i];
    py::dict d;
    d["name"] = eval::EventName(e.type);
    d["time_s"] = e.time_s;
    d["x"] = e.position.x;
    d["y"] = e.position.y;
    d["actor"] = e.actor;
    d["value"] = e.value;
    d["message"] = e.message;
    out.append(d);
  }
  return out;
}

vehicle::Controls ClippedControls(double steer, double throttle, double brake) {
  if (!std::isfinite(steer) || !std::isfinite(throttle) || !std::isfinite(brake)) {
    throw py::value_error("action: controls must be finite numbers (steer, throttle, brake)");
  }
  return {std::clamp(steer, -1.0, 1.0), std::clamp(throttle, 0.0, 1.0), std::clamp(brake, 0.0, 1.0)};
}

bool IsWaypoints(const py::handle& action) {
  if (!py::isinstance<py::array>(action)) {
    if (!py::isinstance<py::list>(action) && !py::isinstance<py::tuple>(action)) return false;
    const py::sequence seq = py::reinterpret_borrow<py::sequence>(action);
    return seq.size() > 0 && py::isinstance<py::sequence>(seq[0]) && !py::isinstance<py::str>(seq[0]);
  }
  return py::reinterpret_borrow<py::array>(action).ndim() == 2;
}

std::vector<Vec2> WaypointsOf(const py::handle& array_like) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array_like);
  if (!a) PyErr_Clear();
  if (!a || a.ndim() != 2 || a.shape(1) != 2 || a.shape(0) < 1) {
    throw py::value_error("action: waypoints must be an array [N, 2] (N >= 1; ego frame, m, 0.5 s apart)");
  }
  std::vector<Vec2> out(static_cast<size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    out[static_cast<size_t>(i)] = {a.at(i, 0), a.at(i, 1)};
    if (!std::isfinite(a.at(i, 0)) || !std::isfinite(a.at(i, 1))) {
      throw py::value_error("action: waypoints must be finite numbers");
    }
  }
  return out;
}

}  // namespace roadschool::python
