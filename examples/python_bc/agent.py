"""The example's student as a Python agent, with CARLA's interface:

    build/roadschool eval --suite scenarios/smoke.yaml --agent python:examples.python_bc.agent:BCAgent:models/py_bc.pt \\
        --out results/py_bc_python.json --jobs 2

It loads the TorchScript file the trainer wrote, predicts waypoints from the front camera and
the measurements, and returns them: roadschool drives them with its students' controller, as it
does for ``--agent torchscript:MODEL.pt``. Like the C++ students, it creeps on after 30 s stopped
(1.5 s at 2 m/s), so that the two runs of one model can be compared.
"""
import numpy as np
import torch

from roadschool.agents import AutonomousAgent

STUCK_S, CREEP_S, CREEP_MPS, WAYPOINT_DT_S = 30.0, 1.5, 2.0, 0.5


class BCAgent(AutonomousAgent):
    def setup(self, path_to_conf_file):
        if not path_to_conf_file:
            raise ValueError("BCAgent needs the model: python:examples.python_bc.agent:BCAgent:MODEL.pt")
        torch.set_num_threads(1)
        self.model = torch.jit.load(path_to_conf_file).eval()
        self.stopped_s, self.creep_s, self.last_t = 0.0, 0.0, None

    def sensors(self):
        return [{"type": "sensor.camera.rgb", "id": "front"}]

    @torch.no_grad()
    def run_step(self, input_data, timestamp):
        image = input_data["front"][1]
        m = input_data["measurements"][1]
        x = torch.from_numpy(image).permute(2, 0, 1).unsqueeze(0).float() / 255.0
        speed = torch.tensor([[float(m["speed"])]])
        target = torch.from_numpy(np.asarray(m["target_point"], np.float32)).view(1, 2)
        command = torch.tensor([int(m["command"])], dtype=torch.int64)
        waypoints = self.model(x, speed, target, command)[0].double().numpy()
        # the C++ students' way out of a wait with no end
        dt = 0.0 if self.last_t is None else timestamp - self.last_t
        self.last_t = timestamp
        self.stopped_s = self.stopped_s + dt if float(m["speed"]) < 0.1 else 0.0
        if self.stopped_s > STUCK_S:
            self.creep_s, self.stopped_s = CREEP_S, 0.0
        if self.creep_s > 0.0:
            self.creep_s -= dt
            scale = max(1.0, CREEP_MPS * 2.0 * WAYPOINT_DT_S / max(0.1, float(np.linalg.norm(waypoints[1]))))
            waypoints = waypoints * scale
            if np.linalg.norm(waypoints[-1]) < 1.0:
                waypoints = np.array([[1.0, 0.0], [CREEP_MPS, 0.0]])
        return waypoints
