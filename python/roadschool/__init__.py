"""roadschool from Python (docs/python.md).

- ``roadschool.Env``: the simulator as an environment with Gymnasium's API shape
  (``reset(seed=None) -> (obs, info)``, ``step(action) -> (obs, reward, terminated, truncated, info)``),
  scored as ``roadschool eval`` scores; ``env.teacher()`` gives the privileged planner's label.
- ``roadschool.agents.AutonomousAgent``: the base of agents written in Python with CARLA's
  interface, run by ``roadschool eval --agent python:package.module:ClassName``.
- ``roadschool.data.EpisodeDataset``: a ``torch.utils.data.Dataset`` over ``roadschool collect``'s
  HDF5 episodes.
- ``roadschool.run_route(suite, route, agent)``: one route with a C++ agent in this process.

The compiled part (``roadschool._roadschool``) is loaded on first use, so that
``roadschool.agents`` imports without it (the interpreter embedded in ``roadschool eval``).
"""

__all__ = ["Env", "InputError", "run_route", "agents", "data", "rewards"]


def __getattr__(name):
    if name == "Env":
        from .env import Env
        return Env
    if name in ("InputError", "run_route", "command_names", "dt_s"):
        from . import _roadschool
        return getattr(_roadschool, name)
    if name in ("agents", "data", "rewards"):
        import importlib
        return importlib.import_module("." + name, __name__)
    raise AttributeError(f"module 'roadschool' has no attribute '{name}'")
