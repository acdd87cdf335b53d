#!/usr/bin/python3
"""DAgger in Python with roadschool.Env and env.teacher(): the student drives, the teacher labels.

    PYTHONPATH=build/python /usr/bin/python3 examples/python_bc/dagger.py \\
        --data data/py_smoke --model models/py_bc.pt --out models/py_dagger.pt --rounds 2

Each round, on every route of the suite, the current student drives an Env (the teacher takes
over with probability beta for a second at a time, beta halving every round), env.teacher() labels
every state the car reaches with the teacher's waypoints, and the labelled frames join the
aggregate (the collected data, then every round's); the student is then trained further on the
aggregate. After each round the student drives every route alone and its records' driving
scores are printed (the same scores as roadschool eval's: Env episodes are eval's episodes).
"""
import argparse
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # torch's threads, not OpenBLAS's on top of them (docs/bench.md)
import random
import sys

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from model import batch_inputs  # noqa: E402
from train_bc import train  # noqa: E402
import roadschool  # noqa: E402
from roadschool.data import EpisodeDataset, frame_from_obs  # noqa: E402

FIELDS = ("front", "speed", "command", "target_point")


def suite_routes(suite):
    """The route ids of a suite (read with the YAML the suite is written in)."""
    import yaml  # Debian's python3-yaml
    with open(suite) as f:
        return [r["id"] for r in yaml.safe_load(f)["routes"]]


@torch.no_grad()
def student_waypoints(model, obs):
    frame = frame_from_obs({k: obs[k] for k in FIELDS})
    batch = {k: v.unsqueeze(0) for k, v in frame.items()}
    return model(*batch_inputs(batch))[0].double().numpy()


def rollout(model, suite, route, beta, rng, max_steps, keep_every, labels=True):
    """One episode: the student drives (the teacher a second at a time with probability beta);
    returns the labelled frames and the episode's record."""
    frames = []
    torch.set_num_threads(1)  # batch-1 inference: one thread (spinning OpenMP threads only cost)
    with roadschool.Env(suite, route, sensors=["front"]) as env:
        obs, _ = env.reset()
        teacher_drives, done, step = False, False, 0
        while not done and (max_steps <= 0 or step < max_steps):
            if step % 20 == 0:  # a draw a second
                teacher_drives = rng.random() < beta
            label = env.teacher() if labels or teacher_drives else None
            if label is not None and step % keep_every == 0:
                frame = frame_from_obs({k: obs[k] for k in FIELDS})
                frame["waypoints"] = torch.from_numpy(label["waypoints"].astype("float32"))
                frames.append(frame)
            action = label["waypoints"] if teacher_drives else student_waypoints(model, obs)
            obs, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
            step += 1
        record = env.record() if done else None
    return frames, record


def evaluate(model, suite, routes):
    """The student alone on every route: its records' driving scores."""
    scores = {}
    for route in routes:
        _, record = rollout(model, suite, route, 0.0, random.Random(0), 0, 1, labels=False)
        scores[route] = record["scores"]["score_composed"]
    return scores


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--suite", default="scenarios/smoke.yaml")
    parser.add_argument("--data", required=True, help="the collected (teacher) data: a roadschool collect folder")
    parser.add_argument("--model", required=True, help="the starting student (train_bc.py's TorchScript file)")
    parser.add_argument("--out", required=True)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--beta", type=float, default=0.5, help="the teacher's share in round 1 (halved each round)")
    parser.add_argument("--epochs", type=int, default=4, help="training epochs on the aggregate each round")
    parser.add_argument("--max-steps", type=int, default=600, help="steps a rollout at most (0: to its end)")
    parser.add_argument("--keep-every", type=int, default=2, help="keep every k-th labelled state")
    parser.add_argument("--every", type=int, default=4, help="of the collected data, every k-th frame (in memory)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.manual_seed(args.seed)
    rng = random.Random(args.seed)
    suite = args.suite if os.path.exists(args.suite) else os.path.join(os.path.dirname(__file__), "..", "..", args.suite)
    routes = suite_routes(suite)
    model = torch.jit.load(args.model)
    collected = EpisodeDataset(args.data, fields=FIELDS + ("waypoints",))
    aggregate = [[collected[i] for i in range(0, len(collected), args.every)]]
    print(f"round 0 (the BC student): DS {evaluate(model, suite, routes)}")
    beta = args.beta
    for r in range(1, args.rounds + 1):
        new = []
        for route in routes:
            frames, record = rollout(model, suite, route, beta, rng, args.max_steps, args.keep_every)
            new += frames
            how = f"DS {record['scores']['score_composed']:.2f}" if record else f"stopped at {args.max_steps} steps"
            print(f"round {r}: {route}: {len(frames)} labelled states (beta {beta:.2f}, {how})")
        aggregate.append(new)
        data = torch.utils.data.ConcatDataset(aggregate)
        print(f"round {r}: training on {len(data)} frames")
        torch.set_num_threads(2)
        model = train(model, data, args.epochs, seed=args.seed + r)
        scores = evaluate(model, suite, routes)
        mean = sum(scores.values()) / len(scores)
        print(f"round {r}: the student alone: DS {scores} (mean {mean:.2f})")
        beta /= 2.0
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    tmp = args.out + ".tmp"
    torch.jit.script(model).save(tmp) if not isinstance(model, torch.jit.ScriptModule) else model.save(tmp)
    os.replace(tmp, args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
