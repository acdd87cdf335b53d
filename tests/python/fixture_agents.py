"""Python agents for the tests (roadschool eval --agent python:fixture_agents:NAME)."""
import numpy as np

from roadschool.agents import AutonomousAgent, Control

DT_S = 0.05


class Scripted(AutonomousAgent):
    """The C++ scripted agent's "0,0.5,0@6;0,0,1@4" in Python: throttle 0.5 for 6 s, then the brake."""

    def setup(self, path_to_conf_file):
        self.segments = [((0.0, 0.5, 0.0), 6.0), ((0.0, 0.0, 1.0), 4.0)]
        self.plan_seen = None

    def sensors(self):
        return [{"type": "sensor.camera.rgb", "id": "front"}, {"type": "sensor.speedometer", "id": "speed"}]

    def set_global_plan(self, plan):
        self.plan_seen = plan

    def run_step(self, input_data, timestamp):
        frame, image = input_data["front"]
        assert image.shape == (144, 256, 3) and image.dtype == np.uint8, image.shape
        assert self.plan_seen, "set_global_plan was not called before run_step"
        assert abs(input_data["speed"][1]["speed"] - float(input_data["measurements"][1]["speed"])) < 1e-4
        t = timestamp - DT_S
        for controls, seconds in self.segments:
            if t < seconds - 1e-9:
                return Control(*controls)
            t -= seconds
        return [0.0, 0.0, 1.0]


class Crashes(AutonomousAgent):
    def run_step(self, input_data, timestamp):
        if timestamp > 1.0:
            raise ZeroDivisionError("on purpose")
        return {"steer": 0.0, "throttle": 0.3, "brake": 0.0}


class Teacherless(AutonomousAgent):
    track = "privileged"

    def run_step(self, input_data, timestamp):
        assert "world" in input_data
        return [0.0, 0.0, 1.0]
