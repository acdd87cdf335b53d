// python: agents: an interpreter embedded in this process (pybind11/embed.h) runs an agent class
// written in Python with CARLA's interface. What it is given and what it may return:
// docs/python.md.

#include "roadschool/python/agents.h"

#include <pybind11/embed.h>
#include <pybind11/numpy.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "convert.h"
#include "roadschool/agents/agent.h"
#include "roadschool/planner/control.h"
#include "roadschool/planner/teacher.h"
#include "roadschool/render/camera.h"

namespace roadschool::python {
namespace {

constexpr const char* kUsage = "python:package.module:ClassName[:CONFIG]";

// the interpreter, started once and never finalized (an agent's libraries, torch among them, do
// not all survive finalization); the process's exit ends it
void StartPython() {
  static bool started = false;
  if (started) return;
  started = true;
  if (Py_IsInitialized()) return;  // in the Python module: the user's interpreter, as it is
  py::initialize_interpreter();
  py::module_ sys = py::module_::import("sys");
  py::list path = sys.attr("path");
  // the working folder first (python:package.module names modules there), the build tree's
  // roadschool package last (an installed one comes first)
  path.insert(0, std::filesystem::current_path().string());
  path.append(ROADSCHOOL_PYTHON_DIR);
  // an active virtual environment's packages (the embedded interpreter is Debian's, not the venv's)
  if (const char* venv = std::getenv("VIRTUAL_ENV")) {
    py::module_ sysconfig = py::module_::import("sysconfig");
    py::dict vars;
    vars["base"] = venv;
    vars["platbase"] = venv;
    py::module_::import("site").attr("addsitedir")(sysconfig.attr("get_path")("purelib", "venv", vars));
  }
}

// "ZeroDivisionError: division by zero (agent.py:12, in run_step)"
std::string Describe(py::error_already_set& e) {
  try {
    py::module_ tb = py::module_::import("traceback");
    std::string text = py::str(tb.attr("format_exception_only")(e.type(), e.value()).attr("__getitem__")(-1));
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    if (e.trace()) {
      py::list frames = tb.attr("extract_tb")(e.trace());
      if (!frames.empty()) {
        py::object last = frames[frames.size() - 1];
        text += " (" + std::filesystem::path(py::str(last.attr("filename")).cast<std::string>()).filename().string() +
                ":" + std::string(py::str(last.attr("lineno"))) + ", in " + std::string(py::str(last.attr("name"))) + ")";
      }
    }
    return text;
  } catch (...) {
    return e.what();
  }
}

void Flush() {
  py::module_ sys = py::module_::import("sys");
  for (const char* stream : {"stdout", "stderr"}) {
    py::object s = sys.attr(stream);
    if (!s.is_none()) s.attr("flush")();
  }
}

class PythonAgent : public agents::Agent {
 public:
  explicit PythonAgent(const std::string& argument) : name_(std::string("python:") + argument) {
    // package.module:ClassName[:CONFIG]
    const size_t colon = argument.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == argument.size()) {
      throw InputError("agent '" + name_ + "': write " + kUsage + ", e.g. python:examples.bc_agent:BCAgent");
    }
    module_name_ = argument.substr(0, colon);
    std::string rest = argument.substr(colon + 1);
    const size_t config_at = rest.find(':');
    class_name_ = rest.substr(0, config_at);
    if (config_at != std::string::npos) config_ = rest.substr(config_at + 1);
    StartPython();
    py::object cls;
    try {
      cls = py::module_::import(module_name_.c_str()).attr("__dict__").attr("get")(class_name_);
    } catch (py::error_already_set& e) {
      throw InputError("agent '" + name_ + "': cannot import " + module_name_ + " (" + Describe(e) + ")");
    }
    if (cls.is_none()) throw InputError("agent '" + name_ + "': " + module_name_ + " has no " + class_name_);
    try {
      agent_ = cls();
      ReadTrack();
      ReadSensors();
    } catch (py::error_already_set& e) {
      throw InputError("agent '" + name_ + "': " + Describe(e));
    }
  }

  ~PythonAgent() override {
    try {
      agent_ = py::object();
      Flush();
    } catch (...) {
    }
  }

  agents::Track track() const override { return track_; }
  agents::SensorSpec sensors() const override { return spec_; }

  void Setup(const agents::AgentConfig& config) override {
    (void)config;
    Call([&] {
      if (py::hasattr(agent_, "setup")) agent_.attr("setup")(config_.empty() ? py::none() : py::object(py::str(config_)));
    });
  }

  vehicle::Controls RunStep(const agents::Observation& obs, double time_s) override {
    vehicle::Controls out;
    Call([&] {
      if (!plan_sent_ && obs.plan && py::hasattr(agent_, "set_global_plan")) {
        py::list plan;
        for (const agents::PlanPoint& p : *obs.plan) {
          plan.append(py::make_tuple(p.position.x, p.position.y, p.s_m, agents::CommandName(p.command)));
        }
        agent_.attr("set_global_plan")(plan);
      }
      plan_sent_ = true;
      const py::object data = InputData(obs);
      const py::object action = agent_.attr("run_step")(data, time_s);
      const agents::Measurements& m = obs.measurements;
      out = ActionControls(action, [&](const std::vector<Vec2>& w) {
        return planner::WaypointFollower{}.Follow(w, planner::TeacherConfig{}.waypoint_dt_s, m.speed_mps,
                                                  *obs.vehicle, m.speed_limit_mps);
      });
    });
    ++step_;
    return out;
  }

  void Destroy() override {
    Call([&] {
      if (py::hasattr(agent_, "destroy")) agent_.attr("destroy")();
      Flush();
    });
  }

 private:
  // a call into Python; its exception becomes a one-line std::runtime_error (the runner records
  // "Agent crashed" with it)
  template <typename F>
  void Call(const F& f) {
    try {
      f();
    } catch (py::error_already_set& e) {
      throw std::runtime_error(name_ + ": " + Describe(e));
    }
  }

  void ReadTrack() {
    py::object t = py::getattr(agent_, "track", py::str("sensors"));
    if (py::hasattr(t, "value")) t = t.attr("value");  // an enum, as CARLA's Track
    std::string name = py::str(t);
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
    if (name != "sensors" && name != "privileged") {
      throw InputError("agent '" + name_ + "': track '" + name + "' (write track = 'sensors' or 'privileged')");
    }
    track_ = name == "privileged" ? agents::Track::kPrivileged : agents::Track::kSensors;
    spec_.privileged = track_ == agents::Track::kPrivileged;
  }

  // CARLA's sensor list: [{"type": "sensor.camera.rgb", "id": "front"}, {"type": "sensor.speedometer", ...}]
  void ReadSensors() {
    if (!py::hasattr(agent_, "sensors")) return;
    const std::vector<std::string> rig = render::CameraNames();
    std::vector<std::string> cameras;  // asked for, by id
    for (py::handle item : agent_.attr("sensors")()) {
      const py::dict d = py::reinterpret_borrow<py::dict>(item);
      const std::string type = d.contains("type") ? std::string(py::str(d["type"])) : "";
      const std::string id = d.contains("id") ? std::string(py::str(d["id"])) : "";
      if (type == "sensor.camera.rgb") {
        const auto at = std::find(rig.begin(), rig.end(), id);
        if (at != rig.end()) {
          spec_.cameras = std::max(spec_.cameras, static_cast<int>(at - rig.begin()) + 1);
        } else if (id == "tele") {
          spec_.tele = true;
        } else {
          std::string known;
          for (const std::string& n : rig) known += n + ", ";
          throw InputError("agent '" + name_ + "': camera id '" + id + "' (one of: " + known + "tele)");
        }
        cameras.push_back(id);
      } else if (type == "sensor.other.radar") {
        spec_.radar = true;
        radar_id_ = id.empty() ? "radar" : id;
      } else if (type == "sensor.speedometer") {
        speed_id_ = id.empty() ? "speed" : id;
      } else {
        throw InputError("agent '" + name_ + "': sensor type '" + type +
                         "' (roadschool has sensor.camera.rgb, sensor.other.radar, sensor.speedometer; "
                         "the route target and command are in input_data['measurements'])");
      }
    }
    std::vector<std::string> order;  // the order the driver renders: the rig's first N, then the tele
    for (int i = 0; i < spec_.cameras; ++i) order.push_back(rig[static_cast<size_t>(i)]);
    if (spec_.tele) order.push_back("tele");
    for (const std::string& id : cameras) {
      camera_index_.push_back({id, static_cast<int>(std::find(order.begin(), order.end(), id) - order.begin())});
    }
  }

  // CARLA's input_data: {id: (frame, data)}, plus our measurements (and the world, privileged)
  py::dict InputData(const agents::Observation& obs) {
    py::dict data;
    for (const auto& [id, index] : camera_index_) {
      data[py::str(id)] = py::make_tuple(step_, CopyImage((*obs.cameras)[static_cast<size_t>(index)]));
    }
    py::dict m;
    AddMeasurements(obs.measurements, spec_.radar, &m);
    if (!speed_id_.empty()) {
      py::dict speed;
      speed["speed"] = obs.measurements.speed_mps;
      data[py::str(speed_id_)] = py::make_tuple(step_, speed);
    }
    if (!radar_id_.empty()) data[py::str(radar_id_)] = py::make_tuple(step_, m["radar"]);
    data["measurements"] = py::make_tuple(step_, m);
    if (obs.world) data["world"] = py::make_tuple(step_, WorldDict(*obs.world));
    return data;
  }

  std::string name_, module_name_, class_name_, config_;
  py::object agent_;
  agents::Track track_ = agents::Track::kSensors;
  agents::SensorSpec spec_;
  std::vector<std::pair<std::string, int>> camera_index_;  // camera id -> index in Observation::cameras
  std::string speed_id_, radar_id_;
  bool plan_sent_ = false;
  int64_t step_ = 0;
};

}  // namespace

void RegisterPythonAgents() {
  agents::RegisterAgentKind(
      "python", [](const std::string& argument) { return std::make_unique<PythonAgent>(argument); }, kUsage);
}

}  // namespace roadschool::python
