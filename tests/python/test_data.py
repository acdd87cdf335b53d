"""roadschool.data.EpisodeDataset over a collected dataset: the documented shapes, the file's values."""
import os
import unittest

import h5py
import numpy as np
import torch

from common import SMOKE, run_cli, temp_dir
from roadschool.data import EpisodeDataset, frame_from_obs

FRAMES = 12


class DatasetTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = temp_dir()
        cls.root = os.path.join(cls.tmp.name, "smoke")
        code, _, err = run_cli("collect", "--suite", SMOKE, "--out", cls.root, "--max-steps", str(FRAMES))
        assert code == 0, err

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_items_have_the_documented_shapes_and_the_files_values(self):
        ds = EpisodeDataset(self.root, fields=("front", "tele", "bev", "speed", "command", "target_point", "radar",
                                               "controls", "waypoints", "reason"))
        self.assertEqual(len(ds), 3 * FRAMES)
        item = ds[FRAMES + 5]  # the second episode's sixth frame
        shapes = {k: (tuple(v.shape), v.dtype) for k, v in item.items()}
        self.assertEqual(shapes, {
            "front": ((3, 144, 256), torch.uint8), "tele": ((3, 72, 128), torch.uint8),
            "bev": ((13, 192, 192), torch.uint8), "speed": ((), torch.float32), "command": ((), torch.int64),
            "target_point": ((2,), torch.float32), "radar": ((9, 2), torch.float32),
            "controls": ((3,), torch.float32), "waypoints": ((8, 2), torch.float32), "reason": ((), torch.int64)})
        path, t = ds.locate(FRAMES + 5)
        self.assertEqual(t, 5)
        with h5py.File(path, "r") as f:
            np.testing.assert_array_equal(item["front"].permute(1, 2, 0).numpy(), f["camera/front"][5])
            np.testing.assert_array_equal(item["waypoints"].numpy(), f["teacher/waypoints"][5])
            self.assertEqual(float(item["speed"]), float(f["measurements/speed"][5]))

    def test_a_data_loader_batches_them(self):
        ds = EpisodeDataset(self.root)
        loader = torch.utils.data.DataLoader(ds, batch_size=8, shuffle=True, num_workers=2)
        batch = next(iter(loader))
        self.assertEqual(tuple(batch["front"].shape), (8, 3, 144, 256))
        self.assertEqual(tuple(batch["speed"].shape), (8,))
        self.assertEqual(tuple(batch["waypoints"].shape), (8, 8, 2))

    def test_an_env_observation_becomes_the_same_frame_form(self):
        obs = {"front": np.zeros((144, 256, 3), np.uint8), "speed": np.array(3.0, np.float32),
               "command": np.array(2, np.int8), "target_point": np.array([10.0, 1.0], np.float32)}
        frame = frame_from_obs(obs)
        self.assertEqual(tuple(frame["front"].shape), (3, 144, 256))
        self.assertEqual(frame["command"].dtype, torch.int64)

    def test_bad_arguments(self):
        with self.assertRaisesRegex(ValueError, "unknown field 'lidar'"):
            EpisodeDataset(self.root, fields=("lidar",))
        with self.assertRaisesRegex(ValueError, "not a dataset folder"):
            EpisodeDataset(os.path.join(self.root, "nope"))
        with self.assertRaisesRegex(ValueError, "no 'camera/left'"):
            EpisodeDataset(self.root, fields=("left",))
        with self.assertRaises(IndexError):
            EpisodeDataset(self.root)[3 * FRAMES]


if __name__ == "__main__":
    unittest.main()
