"""roadschool.Env: reset and step on the smoke suite, the same records as the C++ agents, errors."""
import unittest

import numpy as np

import roadschool
from common import SMOKE, cli_error, outcome

ROUTE = "grid_left"


class EnvTest(unittest.TestCase):
    def tearDown(self):
        if getattr(self, "env", None) is not None:
            self.env.close()

    def test_reset_and_step_give_the_documented_observation(self):
        self.env = env = roadschool.Env(SMOKE, ROUTE, sensors=["front", "radar"])
        obs, info = env.reset()
        self.assertEqual(obs["front"].shape, (144, 256, 3))
        self.assertEqual(obs["front"].dtype, np.uint8)
        self.assertGreater(int(obs["front"].max()), 0)  # a rendered picture, not zeros
        self.assertEqual(obs["speed"].shape, ())
        self.assertEqual(obs["speed"].dtype, np.float32)
        self.assertEqual(obs["command"].dtype, np.int8)
        self.assertEqual(obs["target_point"].shape, (2,))
        self.assertEqual(obs["radar"].shape, (9, 2))
        self.assertNotIn("world", info)  # sensors track
        self.assertEqual(info["step"], 0)
        self.assertEqual(info["events"], [])
        first = obs["front"].copy()
        held = obs["front"]
        speeds = []
        for _ in range(60):
            obs, reward, terminated, truncated, info = env.step([0.0, 0.6, 0.0])
            speeds.append(float(obs["speed"]))
            self.assertFalse(terminated or truncated)
        self.assertEqual(info["step"], 60)
        self.assertAlmostEqual(info["time_s"], 3.05)  # the observation's: traffic has moved on one step
        self.assertGreater(speeds[-1], 2.0)  # full-ish throttle for 3 s: the car moves
        self.assertGreater(info["route_completion"], 0.0)
        # each step's picture is its own array: the one held from the reset is unchanged
        np.testing.assert_array_equal(held, first)
        self.assertFalse(np.array_equal(obs["front"], first))

    def test_waypoints_drive_through_the_students_controller(self):
        self.env = env = roadschool.Env(SMOKE, ROUTE, sensors=[])
        obs, _ = env.reset()
        ahead = np.array([[2.0 * (i + 1), 0.0] for i in range(8)])  # 4 m/s straight ahead
        for _ in range(80):
            obs, _, _, _, _ = env.step(ahead)
        self.assertGreater(float(obs["speed"]), 2.0)
        stop = np.zeros((8, 2))
        for _ in range(80):
            obs, _, _, _, _ = env.step(stop)
        self.assertLess(float(obs["speed"]), 0.2)

    def test_same_seed_same_episode(self):
        self.env = env = roadschool.Env(SMOKE, ROUTE, sensors=[], track="privileged")

        def run():
            env.reset(seed=7)
            for _ in range(40):
                _, _, _, _, info = env.step([0.1, 0.4, 0.0])
            return info["world"]

        a, b = run(), run()
        np.testing.assert_array_equal(a["actors"], b["actors"])
        self.assertEqual(a["ego"], b["ego"])
        self.assertEqual(env.seed, 7)

    def test_teacher_driven_from_python_gives_the_cpp_teachers_record(self):
        # the teacher's label, executed from Python each step, is the C++ teacher agent's run
        expected = roadschool.run_route(SMOKE, ROUTE, "teacher", track="privileged")
        self.env = env = roadschool.Env(SMOKE, ROUTE, sensors=[], track="privileged")
        env.reset()
        total, terminated, truncated = 0.0, False, False
        while not (terminated or truncated):
            _, reward, terminated, truncated, info = env.step(env.teacher()["controls"])
            total += reward
        record = env.record()
        import json
        self.assertEqual(outcome(record), outcome(json.loads(expected)))
        self.assertEqual(record["status"], "Perfect")
        # the default reward adds up to the driving score
        self.assertAlmostEqual(total, record["scores"]["score_composed"], places=3)

    def test_teacher_waypoints_as_actions_give_teacher_plans_record(self):
        # waypoints go through the students' controller, as the C++ teacher-plan agent drives them
        import json
        expected = json.loads(roadschool.run_route(SMOKE, ROUTE, "teacher-plan", track="privileged"))
        self.env = env = roadschool.Env(SMOKE, ROUTE, sensors=[], track="privileged")
        env.reset()
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(env.teacher()["waypoints"])
            done = terminated or truncated
        self.assertEqual(outcome(env.record()), outcome(expected))

    def test_privileged_track_gives_world_and_bev(self):
        self.env = env = roadschool.Env(SMOKE, ROUTE, sensors=["bev"], track="privileged")
        obs, info = env.reset()
        self.assertEqual(obs["bev"].shape, (13, 192, 192))
        world = info["world"]
        self.assertEqual(world["actors"].shape[1], 9)
        self.assertIn("x", world["ego"])
        label = env.teacher()
        self.assertEqual(label["controls"].shape, (3,))
        self.assertEqual(label["waypoints"].shape, (8, 2))
        self.assertIsInstance(label["reason"], str)

    def test_bad_arguments_raise_the_clis_messages(self):
        with self.assertRaises(roadschool.InputError) as e:
            roadschool.Env(SMOKE, "nowhere")
        self.assertEqual(str(e.exception), cli_error("drive", "--suite", SMOKE, "--route", "nowhere"))
        with self.assertRaises(roadschool.InputError) as e:
            roadschool.Env("no/such/suite.yaml", ROUTE)
        self.assertEqual(str(e.exception), cli_error("drive", "--suite", "no/such/suite.yaml", "--route", ROUTE))
        with self.assertRaises(roadschool.InputError) as e:
            roadschool.run_route(SMOKE, ROUTE, "nobody")
        self.assertEqual(str(e.exception), cli_error("drive", "--suite", SMOKE, "--route", ROUTE, "--agent", "nobody"))
        with self.assertRaises(roadschool.InputError) as e:
            roadschool.run_route(SMOKE, ROUTE, "teacher")  # privileged on the sensors track
        self.assertEqual(str(e.exception), cli_error("eval", "--suite", SMOKE, "--agent", "teacher", "--out",
                                                     "/nonexistent-dir-roadschool/x.json"))
        self.assertTrue(issubclass(roadschool.InputError, ValueError))
        with self.assertRaisesRegex(roadschool.InputError, "unknown sensor 'lidar'"):
            roadschool.Env(SMOKE, ROUTE, sensors=["lidar"])
        with self.assertRaisesRegex(roadschool.InputError, "'bev' is privileged"):
            roadschool.Env(SMOKE, ROUTE, sensors=["bev"])
        with self.assertRaisesRegex(roadschool.InputError, "unknown visual condition 'mars'"):
            roadschool.Env(SMOKE, ROUTE, condition="mars")
        self.env = env = roadschool.Env(SMOKE, ROUTE, sensors=[])
        with self.assertRaisesRegex(RuntimeError, "reset"):
            env.step([0, 0, 1])
        env.reset()
        with self.assertRaisesRegex(ValueError, "action: give controls"):
            env.step([1, 2])
        with self.assertRaisesRegex(ValueError, "finite"):
            env.step([float("nan"), 0, 0])
        with self.assertRaisesRegex(ValueError, r"waypoints must be an array \[N, 2\]"):
            env.step(np.zeros((4, 3)))
        with self.assertRaisesRegex(RuntimeError, "has not ended"):
            env.record()
        # one simulation a process
        other = roadschool.Env(SMOKE, ROUTE, sensors=[])
        with self.assertRaisesRegex(roadschool.InputError, "one Env a process"):
            other.reset()
        env.close()
        other.reset()
        other.close()


if __name__ == "__main__":
    unittest.main()
