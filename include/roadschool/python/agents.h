#pragma once
// Agents written in Python, run in the evaluator's processes like every agent:
// `python:package.module:ClassName[:CONFIG]` imports package.module (from the working folder,
// PYTHONPATH, an active virtual environment, or the build tree's roadschool package) into an
// interpreter embedded in this process and drives an instance of ClassName through CARLA's agent
// interface (setup, sensors, run_step, destroy). Built only with the python module
// (ROADSCHOOL_PYTHON); docs/python.md.

namespace roadschool::python {

/// Adds the `python:` kind to agents::MakeAgent.
void RegisterPythonAgents();

}  // namespace roadschool::python
