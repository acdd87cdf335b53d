// roadschool._roadschool: the Python module's compiled part (pybind11). The Python package
// (python/roadschool/) wraps it: roadschool.Env adds the reward and Gymnasium's return shapes.
// Docs: docs/python.md.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "convert.h"
#include "env.h"
#include "roadschool/python/agents.h"
#include "roadschool/core/timer.h"
#include "roadschool/core/types.h"
#include "roadschool/eval/episode.h"
#include "roadschool/eval/results.h"
#include "roadschool/learn/student.h"

namespace roadschool::python {
namespace {

// the observation of the Env's current step: the cameras asked for (their pixels moved in),
// the BEV, the measurements
py::dict Observation(Env& env) {
  py::dict obs;
  if (std::vector<render::Image>* cameras = env.cameras()) {
    for (int i : env.wanted_cameras()) {
      obs[py::str(env.camera_names()[static_cast<size_t>(i)])] = TakeImage((*cameras)[static_cast<size_t>(i)]);
    }
  }
  if (render::BevImage* bev = env.bev()) obs["bev"] = BevArray(*bev);
  AddMeasurements(env.observation().measurements, env.wants_radar(), &obs);
  return obs;
}

// what the step did: its events, the scores so far, how it ended, and the privileged world
py::dict Info(Env& env, bool with_events) {
  eval::RouteEpisode& episode = env.episode();
  const sim::WorldState& s = episode.state();
  const eval::Scores scores = episode.ScoresNow();
  py::dict info;
  info["step"] = s.step;
  info["time_s"] = s.time_s;
  info["events"] = with_events ? EventList(episode.criteria().events(), episode.criteria().new_events_begin())
                               : py::list();
  info["route_completion"] = scores.route;
  info["infraction_penalty"] = scores.penalty;
  info["driving_score"] = scores.composed;
  info["end_reason"] = env.done() ? sim::EndReasonName(s.end) : "";
  if (env.privileged()) info["world"] = WorldDict(s);
  return info;
}

EnvOptions MakeOptions(const std::string& suite, const std::string& route, std::optional<uint64_t> seed,
                       int repetition, const std::vector<std::string>& sensors, const std::string& track,
                       const std::string& condition, const std::string& traffic, const std::string& rules) {
  EnvOptions o;
  o.suite_file = suite;
  o.route = route;
  o.seed = seed;
  o.repetition = repetition;
  o.sensors = sensors;
  o.track = track;
  o.condition = condition;
  o.traffic = traffic;
  o.rules = rules;
  return o;
}

py::tuple Step(Env& env, const py::handle& action) {
  if (!env.started()) throw std::logic_error("call reset() before step()");
  if (env.done()) throw std::logic_error("the episode has ended: call reset() for a new one");
  const vehicle::Controls c =
      ActionControls(action, [&env](const std::vector<Vec2>& w) { return env.FollowWaypoints(w); });
  env.Step(c);
  const bool done = env.done();
  const bool truncated = done && env.state().end == sim::EndReason::kTimeout;
  return py::make_tuple(Observation(env), done && !truncated, truncated, Info(env, true));
}

py::dict TeacherDict(Env& env) {
  const TeacherLabel& t = env.Teacher();
  // float64, the teacher's own values: driven back, they reproduce its run exactly
  py::array_t<double> controls(3);
  controls.mutable_at(0) = t.controls.steer;
  controls.mutable_at(1) = t.controls.throttle;
  controls.mutable_at(2) = t.controls.brake;
  py::array_t<double> waypoints({static_cast<py::ssize_t>(t.waypoints.size()), py::ssize_t{2}});
  for (size_t i = 0; i < t.waypoints.size(); ++i) {
    waypoints.mutable_at(static_cast<py::ssize_t>(i), 0) = t.waypoints[i].x;
    waypoints.mutable_at(static_cast<py::ssize_t>(i), 1) = t.waypoints[i].y;
  }
  py::dict d;
  d["controls"] = controls;
  d["waypoints"] = waypoints;
  d["reason"] = t.reason;
  return d;
}

// a route with a C++ agent (the agent names of the CLI), in this process: its record as JSON
std::string RunRoute(const std::string& suite_file, const std::string& route, const std::string& agent,
                     const std::string& track, int repetition, std::optional<uint64_t> seed,
                     const std::string& traffic, const std::string& rules) {
  if (track != "sensors" && track != "privileged") {
    throw InputError("track: unknown track '" + track + "' (sensors or privileged)");
  }
  if (ActiveEnv()) {
    throw InputError("one simulation a process: close() the Env first (libsumo runs one simulation a process)");
  }
  io::Suite suite = io::LoadSuite(DataFile(suite_file));
  const sim::RouteSpec& spec = suite.Route(route);
  const int index = static_cast<int>(&spec - suite.routes.data());
  if (seed) suite.routes[static_cast<size_t>(index)].seed = *seed;
  eval::RouteRun run;
  run.index = index;
  run.route_index = index;
  run.repetition = repetition;
  run.agent = agent;
  run.track = track == "privileged" ? agents::Track::kPrivileged : agents::Track::kSensors;
  run.traffic = traffic;
  run.rules = rules;
  agents::CheckTrack(*agents::MakeAgent(agent), run.track, agent);  // refused as eval refuses it
  return eval::RecordToJson(eval::RunRoute(suite, run));
}

}  // namespace
}  // namespace roadschool::python

PYBIND11_MODULE(_roadschool, m) {
  using namespace roadschool;
  using namespace roadschool::python;
  namespace py = pybind11;
  m.doc() = "roadschool's compiled part; use the roadschool package (docs/python.md)";
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  learn::RegisterStudentAgents();  // student:, student-aeb:, torchscript: for run_route
  RegisterPythonAgents();          // python: (in this interpreter), as the command line has them

  py::class_<Env>(m, "_Env")
      .def(py::init([](const std::string& suite, const std::string& route, std::optional<uint64_t> seed,
                       int repetition, const std::vector<std::string>& sensors, const std::string& track,
                       const std::string& condition, const std::string& traffic, const std::string& rules) {
             return std::make_unique<Env>(
                 MakeOptions(suite, route, seed, repetition, sensors, track, condition, traffic, rules));
           }),
           py::arg("suite"), py::arg("route"), py::kw_only(), py::arg("seed") = py::none(),
           py::arg("repetition") = 0, py::arg("sensors") = std::vector<std::string>{"front"},
           py::arg("track") = "sensors", py::arg("condition") = "", py::arg("traffic") = "",
           py::arg("rules") = "")
      .def(
          "reset",
          [](Env& env, std::optional<uint64_t> seed) {
            env.Reset(seed);
            return py::make_tuple(Observation(env), Info(env, false));
          },
          py::arg("seed") = py::none())
      .def("step", &Step, py::arg("action"))
      .def("teacher", &TeacherDict)
      .def("record", [](Env& env) { return eval::RecordToJson(env.Record()); })
      .def("close", &Env::Close)
      .def_property_readonly("done", &Env::done)
      .def_property_readonly("seed", &Env::seed)
      .def_property_readonly("camera_names", &Env::camera_names)
      .def("route_plan",
           [](Env& env) {
             py::list out;
             for (const agents::PlanPoint& p : env.episode().driver().plan()) {
               out.append(py::make_tuple(p.position.x, p.position.y, p.s_m, agents::CommandName(p.command)));
             }
             return out;
           })
      .def("route_length_m", [](Env& env) { return env.episode().model().path.length_m(); })
      .def("time_limit_s", [](Env& env) { return env.state().time_limit_s; })
      // the same steps in C++ alone (no Python between them), for the benchmark: seconds for `steps`
      .def(
          "cpp_steps",
          [](Env& env, int steps, double steer, double throttle, double brake) {
            Timer timer;
            for (int i = 0; i < steps && !env.done(); ++i) env.Step({steer, throttle, brake});
            return timer.Seconds();
          },
          py::arg("steps"), py::arg("steer") = 0.0, py::arg("throttle") = 0.0, py::arg("brake") = 1.0);

  m.def("run_route", &RunRoute, py::arg("suite"), py::arg("route"), py::arg("agent"), py::kw_only(),
        py::arg("track") = "sensors", py::arg("repetition") = 0, py::arg("seed") = py::none(),
        py::arg("traffic") = "", py::arg("rules") = "",
        "Runs one route with a C++ agent (as `roadschool eval --agent`) in this process; its record as JSON.");
  m.def("command_names", [] {
    std::vector<std::string> names;
    for (int c = 0; c <= static_cast<int>(agents::Command::kChangeLaneRight); ++c) {
      names.push_back(agents::CommandName(static_cast<agents::Command>(c)));
    }
    return names;
  });
  m.attr("dt_s") = sim::kDefaultDt_s;
}
