"""roadschool.Env: the simulator as an environment, a step at a time (docs/python.md)."""
import json

from . import _roadschool
from .rewards import driving_score_gain


class Env:
    """One route of a suite as an environment with Gymnasium's API shape (no gymnasium needed).

    Env(suite, route, seed=None, repetition=0, sensors=("front",), track="sensors",
        condition="", traffic="", rules="", reward=None)

    suite:      a suite file, e.g. "scenarios/smoke.yaml" (from the working folder, else the source tree)
    route:      a route id of the suite
    seed:       replaces the route's seed (None: the suite's); the episode runs with seed + repetition,
                as ``roadschool eval --repetitions`` does
    sensors:    camera names of the rig ("front", "left", "right", "rear", "front_wide", "tele"),
                "bev" (privileged track only) and "radar"
    track:      "sensors" or "privileged" (info["world"]: the world state)
    condition:  a visual condition ("" the route's), traffic: empty | regular | dense ("" the route's),
    rules:      the scoring rule set ("" the default, leaderboard-1.0)
    reward:     fn(previous_info, info) -> float (default: rewards.driving_score_gain)

    One Env at a time runs in a process (libsumo runs one simulation a process): close() one before
    resetting another, or use processes. Bad arguments raise roadschool.InputError (a ValueError)
    with the message the command line prints.
    """

    def __init__(self, suite, route, seed=None, repetition=0, sensors=("front",), track="sensors",
                 condition="", traffic="", rules="", reward=None):
        if isinstance(sensors, str):
            sensors = [sensors]
        self._env = _roadschool._Env(suite, route, seed=seed, repetition=repetition, sensors=list(sensors),
                                     track=track, condition=condition, traffic=traffic, rules=rules)
        self._reward = reward if reward is not None else driving_score_gain
        self._info = None
        self.suite, self.route, self.track = suite, route, track

    def reset(self, seed=None, options=None):
        """A new episode: (obs, info). seed replaces the route's seed from now on."""
        del options  # Gymnasium's argument; none here
        obs, info = self._env.reset(seed)
        self._info = info
        return obs, info

    def step(self, action):
        """action: controls [steer, throttle, brake] (or a dict / carla.VehicleControl-like object) or
        waypoints [N, 2] in the ego frame (m, 0.5 s apart) for the students' controller.
        Returns (obs, reward, terminated, truncated, info); truncated: the route's time ran out."""
        obs, terminated, truncated, info = self._env.step(action)
        reward = self._reward(self._info, info)
        self._info = info
        return obs, reward, terminated, truncated, info

    def teacher(self):
        """The privileged teacher's label of the current state: {"controls": [3], "waypoints": [8, 2],
        "reason": str}. The teacher starts at the first call, then plans every step."""
        return self._env.teacher()

    def record(self):
        """The ended episode's record, as in a results file's records (docs/results.md)."""
        return json.loads(self._env.record())

    def route_plan(self):
        """The route plan every agent gets: [(x, y, s_m, command)], map frame."""
        return self._env.route_plan()

    @property
    def seed(self):
        """The episode's seed: the route's (or the given) seed + repetition."""
        return self._env.seed

    @property
    def camera_names(self):
        return self._env.camera_names

    def close(self):
        """Ends the episode and frees the simulation (another Env may then run)."""
        self._env.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
