"""Datasets for PyTorch over ``roadschool collect``'s HDF5 episodes (docs/datasets.md), read with
h5py (Debian's python3-h5py) and given as tensors (python3-torch). This module does not load
roadschool's compiled part.

    from roadschool.data import EpisodeDataset
    ds = EpisodeDataset("data/smoke")            # a collect folder (its manifest.json), or .h5 files
    frame = ds[0]                                # {"front": uint8 [3, 144, 256], "speed": float32 [], ...}
    loader = torch.utils.data.DataLoader(ds, batch_size=32, shuffle=True, num_workers=2)

Fields (``fields=``) and the shape of one frame's tensor:
    front, left, ...   uint8   [3, H, W]   a camera, RGB, channels first (the file keeps [H, W, 3])
    tele               uint8   [3, 72, 128]
    bev                uint8   [13, 192, 192]
    speed              float32 []          m/s
    command            int64   []          0 LANEFOLLOW .. 5 CHANGELANERIGHT
    target_point       float32 [2]         m, ego frame (x forward, y left)
    radar              float32 [9, 2]      range m, closing speed m/s, a sector each from the right
    light_ahead        int64   []          0 none 1 red 2 amber 3 green
    controls           float32 [3]         the teacher's steer, throttle, brake
    waypoints          float32 [8, 2]      the teacher's waypoints, ego frame, 0.5 s apart
    reason             int64   []          the teacher's reason (docs/datasets.md)
    noise, driver      int64   []
A DataLoader batches them to [B, ...]. ``frame_from_obs(obs)`` gives an Env observation the same form.
"""
import glob
import json
import os

import h5py
import numpy as np
import torch

# field -> (path in the episode file, kind)
FIELDS = {
    "tele": ("camera/tele", "image"),
    "bev": ("bev", "raw"),
    "speed": ("measurements/speed", "float"),
    "command": ("measurements/command", "int"),
    "target_point": ("measurements/target_point", "float"),
    "radar": ("measurements/radar", "float"),
    "light_ahead": ("measurements/light_ahead", "int"),
    "controls": ("teacher/controls", "float"),
    "waypoints": ("teacher/waypoints", "float"),
    "reason": ("teacher/reason", "int"),
    "noise": ("noise", "int"),
    "driver": ("driver", "int"),
}
CAMERAS = ("front", "left", "right", "rear", "front_wide")
for _name in CAMERAS:
    FIELDS[_name] = ("camera/" + _name, "image")

DEFAULT_FIELDS = ("front", "speed", "command", "target_point", "controls", "waypoints")


def _tensor(value, kind):
    array = np.asarray(value)
    if kind == "image":
        return torch.from_numpy(np.ascontiguousarray(array.transpose(2, 0, 1)))
    if kind == "int":
        return torch.from_numpy(array.astype(np.int64))
    if kind == "float":
        return torch.from_numpy(array.astype(np.float32))
    return torch.from_numpy(np.ascontiguousarray(array))


def frame_from_obs(obs):
    """An Env observation (or a python: agent's input_data["measurements"] plus its cameras) as one
    frame of EpisodeDataset: the same fields, shapes and dtypes."""
    frame = {}
    for name, value in obs.items():
        if name in FIELDS:
            frame[name] = _tensor(value, FIELDS[name][1])
    return frame


class EpisodeDataset(torch.utils.data.Dataset):
    """Every frame of a collected dataset, in the manifest's order (episode by episode).

    root: a folder written by ``roadschool collect`` (read through its manifest.json), a folder of
    episode files, or a list of .h5 paths. fields: which of FIELDS each item holds."""

    def __init__(self, root, fields=DEFAULT_FIELDS):
        unknown = [f for f in fields if f not in FIELDS]
        if unknown:
            raise ValueError(f"EpisodeDataset: unknown field {unknown[0]!r} (known: {', '.join(sorted(FIELDS))})")
        self.fields = tuple(fields)
        self.files = self._episode_files(root)
        self._lengths = []
        for path in self.files:
            with h5py.File(path, "r") as f:
                for name in self.fields:
                    if FIELDS[name][0] not in f:
                        raise ValueError(f"{path}: no {FIELDS[name][0]!r} in the episode (field {name!r})")
                self._lengths.append(len(f["measurements/speed"]))
        self._starts = np.concatenate([[0], np.cumsum(self._lengths)]).astype(np.int64)
        self._open = {}  # path -> h5py.File, opened in the process that reads (DataLoader workers)
        self._pid = None

    @staticmethod
    def _episode_files(root):
        if isinstance(root, (list, tuple)):
            files = [str(p) for p in root]
        elif os.path.isfile(os.path.join(root, "manifest.json")):
            with open(os.path.join(root, "manifest.json")) as f:
                manifest = json.load(f)
            files = [os.path.join(root, e["file"]) for e in manifest["episodes"]]
        elif os.path.isdir(root):
            files = sorted(glob.glob(os.path.join(root, "*.h5")))
        else:
            raise ValueError(f"EpisodeDataset: {root}: not a dataset folder or a list of .h5 files")
        if not files:
            raise ValueError(f"EpisodeDataset: {root}: no episodes")
        for path in files:
            if not os.path.isfile(path):
                raise ValueError(f"EpisodeDataset: {path}: no such episode file")
        return files

    def __len__(self):
        return int(self._starts[-1])

    def locate(self, index):
        """(episode file, frame) of an item."""
        if index < 0:
            index += len(self)
        if not 0 <= index < len(self):
            raise IndexError(f"EpisodeDataset: index {index} out of range ({len(self)} frames)")
        k = int(np.searchsorted(self._starts, index, side="right") - 1)
        return self.files[k], int(index - self._starts[k])

    def __getitem__(self, index):
        path, t = self.locate(index)
        if self._pid != os.getpid():  # h5py files are not shared across processes
            self._open, self._pid = {}, os.getpid()
        f = self._open.get(path)
        if f is None:
            f = self._open[path] = h5py.File(path, "r")
        return {name: _tensor(f[FIELDS[name][0]][t], FIELDS[name][1]) for name in self.fields}

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_open"], state["_pid"] = {}, None
        return state
