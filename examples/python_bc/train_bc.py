#!/usr/bin/python3
"""Behaviour cloning in Python on ``roadschool collect``'s data; writes a TorchScript student.

    build/roadschool collect --suite scenarios/smoke.yaml --out data/py_smoke --max-steps 400
    PYTHONPATH=build/python /usr/bin/python3 examples/python_bc/train_bc.py --data data/py_smoke --out models/py_bc.pt

The model (model.py) predicts the teacher's 8 waypoints (L1 loss) from the front camera, the
speed, the target point and the command. The output is a TorchScript file under the contract of
``--agent torchscript:`` and is what ``python:examples.python_bc.agent:BCAgent:MODEL`` loads.
"""
import argparse
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # torch's threads, not OpenBLAS's on top of them (docs/bench.md)
import sys
import time

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from model import Policy, batch_inputs  # noqa: E402
from roadschool.data import EpisodeDataset  # noqa: E402


def train(model, dataset, epochs, batch_size=32, lr=1e-3, seed=0, log=print):
    """Trains `model` in place on `dataset` (items with front, speed, target_point, command, waypoints)."""
    g = torch.Generator().manual_seed(seed)
    loader = torch.utils.data.DataLoader(dataset, batch_size=batch_size, shuffle=True, generator=g, num_workers=0)
    opt = torch.optim.AdamW(model.parameters(), lr=lr, weight_decay=1e-4)
    model.train()
    for epoch in range(epochs):
        start, total, n = time.time(), 0.0, 0
        for batch in loader:
            pred = model(*batch_inputs(batch))
            loss = torch.nn.functional.l1_loss(pred, batch["waypoints"].float())
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss) * len(batch["speed"])
            n += len(batch["speed"])
        log(f"epoch {epoch + 1}/{epochs}: L1 {total / n:.3f} m over {n} frames ({time.time() - start:.1f} s)")
    model.eval()
    return model


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--data", required=True, help="a folder written by roadschool collect")
    parser.add_argument("--out", required=True, help="the TorchScript file to write")
    parser.add_argument("--epochs", type=int, default=12)
    parser.add_argument("--batch", type=int, default=32)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--every", type=int, default=1, help="train on every k-th frame (1: all)")
    args = parser.parse_args()
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    dataset = EpisodeDataset(args.data)
    print(f"{len(dataset)} frames from {len(dataset.files)} episodes in {args.data}")
    # the frames in memory (a few hundred MB at most for a small set): each epoch then reads no file
    dataset = [dataset[i] for i in range(0, len(dataset), args.every)]
    print(f"training on every {args.every}th frame: {len(dataset)} frames")
    model = train(Policy(), dataset, args.epochs, args.batch, seed=args.seed)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    tmp = args.out + ".tmp"
    torch.jit.script(model).save(tmp)
    os.replace(tmp, args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
