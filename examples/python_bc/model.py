"""The example's student: front camera + measurements -> 8 waypoints (docs/python.md).

Under the TorchScript contract of ``--agent torchscript:`` (docs/students.md), so one trained
model runs as ``torchscript:MODEL.pt`` (libtorch in C++) and as ``python:...BCAgent:MODEL.pt``.
"""
import torch
from torch import nn

WAYPOINTS = 8


class Policy(nn.Module):
    """A small CNN on the front camera at a quarter of its resolution, with speed, target point and command."""

    def __init__(self, waypoints: int = WAYPOINTS):
        super().__init__()
        self.waypoints = waypoints
        self.encoder = nn.Sequential(
            nn.Conv2d(3, 16, 5, stride=2), nn.ReLU(),
            nn.Conv2d(16, 32, 3, stride=2), nn.ReLU(),
            nn.Conv2d(32, 32, 3, stride=2), nn.ReLU(),
            nn.Flatten())
        self.head = nn.Sequential(nn.Linear(32 * 3 * 6 + 1 + 2 + 6, 128), nn.ReLU(), nn.Linear(128, 2 * waypoints))

    def forward(self, image: torch.Tensor, speed: torch.Tensor, target_point: torch.Tensor,
                command: torch.Tensor) -> torch.Tensor:
        # image [B, 3, 144, 256] in [0, 1]; speed [B, 1]; target_point [B, 2]; command [B] -> [B, N, 2]
        small = nn.functional.avg_pool2d(image, 4)  # [B, 3, 36, 64]
        onehot = nn.functional.one_hot(command, 6).to(image.dtype)
        tp = target_point / 20.0
        features = torch.cat([self.encoder(small), speed / 10.0, tp, onehot], dim=1)
        return self.head(features).view(image.shape[0], self.waypoints, 2) * 5.0


def batch_inputs(batch):
    """EpisodeDataset items (or frame_from_obs of an Env observation, batched) -> forward's inputs."""
    image = batch["front"].float() / 255.0
    speed = batch["speed"].float().view(-1, 1)
    target = batch["target_point"].float().view(-1, 2)
    command = batch["command"].long().view(-1)
    return image, speed, target, command
