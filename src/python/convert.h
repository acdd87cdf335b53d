#pragma once
// C++ values as Python sees them (numpy arrays, dicts), shared by the module (module.cc) and
// the python: agents (agent.cc). Shapes and names: docs/python.md.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "roadschool/agents/agent.h"
#include "roadschool/eval/criteria.h"
#include "roadschool/render/bev.h"
#include "roadschool/render/image.h"

namespace roadschool::python {

namespace py = pybind11;

/// The image as a uint8 array [H, W, 3], its pixels moved into the array (no copy; the image
/// is left empty, the next render allocates anew).
py::array TakeImage(render::Image& image);
/// The image as a uint8 array [H, W, 3], copied.
py::array CopyImage(const render::Image& image);
/// The BEV as a uint8 array [C, H, W], its data moved in.
py::array BevArray(render::BevImage& bev);

/// The measurements as the observation's entries: speed, command, target_point, route_progress,
/// speed_limit (0-d and 1-d float32 / int8 arrays, the datasets' per-frame shapes), and radar
/// [9, 2] when `radar`.
void AddMeasurements(const agents::Measurements& m, bool radar, py::dict* obs);

/// The world state of the privileged track: ego, actors [N, 9], lights, route position.
py::dict WorldDict(const sim::WorldState& state);

/// The events [begin, end) as dicts: name, time_s, x, y, actor, value, message.
py::list EventList(const std::vector<eval::Event>& events, size_t begin);

/// An action as controls: [steer, throttle, brake] (a sequence, an array of 3, a dict with those
/// keys or an object with those attributes, as carla.VehicleControl), or waypoints [N, 2] in the
/// ego frame (m, x forward, y left, 0.5 s apart; a dict {"waypoints": ...}), which `follow` turns
/// into controls. Controls are clipped to their ranges; NaN, inf or another shape raises
/// ValueError naming what was given.
template <typename Follow>
vehicle::Controls ActionControls(const py::handle& action, const Follow& follow);

// ---- implementation of the template ----
std::vector<Vec2> WaypointsOf(const py::handle& array_like);  // ValueError unless [N, 2], finite
vehicle::Controls ClippedControls(double steer, double throttle, double brake);  // ValueError on NaN
bool IsWaypoints(const py::handle& action);

template <typename Follow>
vehicle::Controls ActionControls(const py::handle& action, const Follow& follow) {
  if (py::isinstance<py::dict>(action)) {
    const py::dict d = py::reinterpret_borrow<py::dict>(action);
    if (d.contains("waypoints")) return follow(WaypointsOf(d["waypoints"]));
    if (d.contains("steer") && d.contains("throttle") && d.contains("brake")) {
      return ClippedControls(py::float_(d["steer"]), py::float_(d["throttle"]), py::float_(d["brake"]));
    }
    throw py::value_error("action: a dict needs steer, throttle and brake, or waypoints");
  }
  if (py::hasattr(action, "steer") && py::hasattr(action, "throttle") && py::hasattr(action, "brake")) {
    return ClippedControls(py::float_(action.attr("steer")), py::float_(action.attr("throttle")),
                           py::float_(action.attr("brake")));
  }
  if (IsWaypoints(action)) return follow(WaypointsOf(action));
  const py::array_t<double, py::array::c_style | py::array::forcecast> a =
      py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(action);
  if (!a) PyErr_Clear();
  if (!a || a.ndim() != 1 || a.shape(0) != 3) {
    throw py::value_error("action: give controls [steer, throttle, brake] or waypoints [N, 2] (ego frame, m, "
                          "0.5 s apart), got " + std::string(py::str(action)).substr(0, 80));
  }
  return ClippedControls(a.at(0), a.at(1), a.at(2));
}

}  // namespace roadschool::python
