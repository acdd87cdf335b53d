#!/usr/bin/python3
"""Exports a driving policy as TorchScript for `roadschool eval --agent torchscript:PATH.pt`.

The contract (docs/students.md):
    forward(image, speed, target_point, command) -> waypoints
    image:        float32 [1, 3, 144, 256], RGB in [0, 1], the front camera
    speed:        float32 [1, 1], m/s
    target_point: float32 [1, 2], m, the next route point in the ego frame (x forward, y left)
    command:      int64   [1], 0 LANEFOLLOW, 1 LEFT, 2 RIGHT, 3 STRAIGHT, 4 CHANGELANELEFT, 5 CHANGELANERIGHT
    waypoints:    float32 [1, N, 2], m, ego frame, 0.5 s apart (the first at 0.5 s), N >= 2

roadschool turns the waypoints into steer, throttle and brake with the teacher's controllers.

This example drives toward the target point at a cruise speed, plus a small CNN's correction
(initialised at zero: train it in Python on roadschool datasets, docs/datasets.md).
Run with Debian's python3-torch:  /usr/bin/python3 examples/export_torchscript.py --out models/example.pt
With --check FILE it also writes the model's output for a fixed input (a test compares it with roadschool's).
"""
import argparse
import json

import torch
from torch import nn


class TargetPointPolicy(nn.Module):
    def __init__(self, waypoints: int = 8, cruise_mps: float = 6.0):
        super().__init__()
        self.waypoints = waypoints
        self.cruise_mps = cruise_mps
        self.encoder = nn.Sequential(
            nn.Conv2d(3, 16, 8, stride=4), nn.ReLU(),
            nn.Conv2d(16, 32, 4, stride=2), nn.ReLU(),
            nn.AdaptiveAvgPool2d(1), nn.Flatten())
        self.head = nn.Linear(32 + 1 + 2 + 6, 2 * waypoints)
        nn.init.zeros_(self.head.weight)
        nn.init.zeros_(self.head.bias)

    def forward(self, image: torch.Tensor, speed: torch.Tensor, target_point: torch.Tensor,
                command: torch.Tensor) -> torch.Tensor:
        b = image.shape[0]
        small = nn.functional.interpolate(image, size=(72, 128), mode="area")
        onehot = nn.functional.one_hot(command, 6).to(image.dtype)
        features = torch.cat([self.encoder(small), speed / 10.0, target_point / 20.0, onehot], dim=1)
        correction = self.head(features).view(b, self.waypoints, 2)
        # points along the straight line to the target point, cruise_mps apart per second
        direction = target_point / target_point.norm(p=2, dim=1, keepdim=True).clamp(min=1e-3)
        steps = torch.arange(1, self.waypoints + 1, dtype=image.dtype).view(1, -1, 1)
        line = direction.view(b, 1, 2) * steps * (0.5 * self.cruise_mps)
        return line + correction


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, help="the TorchScript file to write")
    parser.add_argument("--check", help="also write the output for a fixed input to this JSON file")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.manual_seed(args.seed)
    model = TargetPointPolicy().eval()
    # a little signal in the correction so the check exercises the CNN too
    with torch.no_grad():
        model.head.weight.normal_(0.0, 0.01)
    scripted = torch.jit.script(model)
    scripted.save(args.out)
    if args.check:
        image = torch.linspace(0, 1, 3 * 144 * 256).view(1, 3, 144, 256)
        speed = torch.tensor([[4.0]])
        target = torch.tensor([[20.0, 5.0]])
        command = torch.tensor([1])
        with torch.no_grad():
            out = scripted(image, speed, target, command)
        with open(args.check, "w") as f:
            json.dump({"speed": 4.0, "target_point": [20.0, 5.0], "command": 1,
                       "image": "linspace(0, 1) over [1, 3, 144, 256]",
                       "waypoints": out.view(-1, 2).tolist()}, f)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
