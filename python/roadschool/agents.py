"""Agents written in Python for ``roadschool eval --agent python:package.module:ClassName[:CONFIG]``.

CARLA's agent interface (leaderboard/autoagents/autonomous_agent.py), run in roadschool's worker
processes by an embedded interpreter; scored and recorded as every agent (docs/python.md):

- ``track``: "sensors" (default) or "privileged" (input_data["world"]: the world state)
- ``setup(path_to_conf_file)``: CONFIG from the agent name, or None
- ``sensors()``: [{"type": "sensor.camera.rgb", "id": "front"}, {"type": "sensor.speedometer", "id": "speed"},
  {"type": "sensor.other.radar", "id": "radar"}]; camera ids: front, left, right, rear, front_wide, tele
- ``set_global_plan(plan)``: the route plan, [(x, y, s_m, command)] in the map frame, before the first step
- ``run_step(input_data, timestamp)``: input_data is {id: (frame, data)}: each camera uint8 [H, W, 3],
  speed {"speed": m/s}, radar float32 [9, 2], and "measurements": {speed, command, target_point,
  route_progress, speed_limit[, radar]} as Env's observation. Return controls (a Control, a dict,
  [steer, throttle, brake]) or waypoints [N, 2] in the ego frame (m, 0.5 s apart) for the students'
  controller.
- ``destroy()``
This module does not load roadschool's compiled part.
"""


class Control:
    """steer [-1, 1], throttle [0, 1], brake [0, 1], as carla.VehicleControl."""

    __slots__ = ("steer", "throttle", "brake")

    def __init__(self, steer=0.0, throttle=0.0, brake=0.0):
        self.steer, self.throttle, self.brake = float(steer), float(throttle), float(brake)

    def __repr__(self):
        return f"Control(steer={self.steer:.3f}, throttle={self.throttle:.3f}, brake={self.brake:.3f})"


class AutonomousAgent:
    """The base of a Python agent (CARLA's AutonomousAgent without its CARLA parts)."""

    track = "sensors"

    def __init__(self):
        self._global_plan = []

    def setup(self, path_to_conf_file):
        pass

    def sensors(self):
        return []

    def set_global_plan(self, plan):
        self._global_plan = plan

    def run_step(self, input_data, timestamp):
        raise NotImplementedError("an agent implements run_step(input_data, timestamp)")

    def destroy(self):
        pass
