"""python.* of ``roadschool bench --json``: an Env step from Python against the same step in C++.

Both run in this process on one episode of one Env (the bench suite's route, the front camera,
the brake held), interleaved finely: after a reset and `warmup` steps, blocks of `block` steps
driven from C++ alone (``_Env.cpp_steps``: the episode's step and observation, no Python between
the steps) alternate with blocks of as many ``Env.step`` calls from Python (the same step, plus
the numpy observation, the info dict and the reward), `blocks` of each a round. The episode is
the same whoever steps it (the same controls), so both sides see the same states and, block by
block, the same load on the machine. Per round: the CPU time of this process (what a step costs,
whatever else runs on a shared machine) and the wall time, of each side; overhead_ratio is the
median over rounds of Python's CPU time over C++'s (1.10: 10% more), overhead_ratio_wall the same
of wall time; env_steps_per_s and cpp_steps_per_s are wall-clock rates (medians over rounds).
Run: PYTHONPATH=build/python /usr/bin/python3 -m roadschool.bench
"""
import argparse
import json
import statistics
import sys
import time

import numpy as np

from .env import Env


def measure(suite="scenarios/bench.yaml", route="grid_regular", rounds=5, blocks=40, block=10, warmup=50,
            sensors=("front",)):
    env = Env(suite, route, sensors=sensors)
    brake = np.array([0.0, 0.0, 1.0])
    cpu, wall = time.process_time, time.perf_counter
    cpp_rates, py_rates, ratios, wall_ratios = [], [], [], []
    for _ in range(rounds):
        env.reset()
        env._env.cpp_steps(warmup)
        cpp_cpu = cpp_wall = py_cpu = py_wall = 0.0
        step = env.step
        for _ in range(blocks):
            c0, w0 = cpu(), wall()
            env._env.cpp_steps(block)
            c1, w1 = cpu(), wall()
            for _ in range(block):
                step(brake)
            c2, w2 = cpu(), wall()
            cpp_cpu += c1 - c0
            cpp_wall += w1 - w0
            py_cpu += c2 - c1
            py_wall += w2 - w1
        steps = blocks * block
        cpp_rates.append(steps / cpp_wall)
        py_rates.append(steps / py_wall)
        ratios.append(py_cpu / cpp_cpu)
        wall_ratios.append(py_wall / cpp_wall)
    env.close()
    return {
        "route": route,
        "sensors": list(sensors),
        "steps": blocks * block,
        "rounds": rounds,
        "env_steps_per_s": statistics.median(py_rates),
        "cpp_steps_per_s": statistics.median(cpp_rates),
        "overhead_ratio": statistics.median(ratios),
        "overhead_ratio_wall": statistics.median(wall_ratios),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--suite", default="scenarios/bench.yaml")
    parser.add_argument("--route", default="grid_regular")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--blocks", type=int, default=40)
    parser.add_argument("--block", type=int, default=10)
    args = parser.parse_args(argv)
    figures = measure(args.suite, args.route, args.rounds, args.blocks, args.block)
    json.dump(figures, sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
