#!/usr/bin/python3
"""A random agent on budvln's VecEnv: the smallest complete use of the
Python module. Steps N environments with uniformly random actions and prints
the VLN-CE metrics of the episodes that end.

    PYTHONPATH=build/release/python python3 examples/random_agent.py \
        --data data/quickstart --split val_unseen --envs 8 --steps 500
"""
import argparse

import numpy as np

import budvln


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="data/quickstart")
    ap.add_argument("--split", default="val_unseen")
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    env = budvln.VecEnv(a.data, a.split, num_envs=a.envs, threads=a.threads, seed=a.seed)
    rng = np.random.default_rng(a.seed)
    env.reset()
    finished = []
    for _ in range(a.steps):
        _, _, done, info = env.step(rng.integers(0, 4, size=a.envs))
        finished += [i for d, i in zip(done, info) if d]
    if not finished:
        print("no episode ended")
        return
    keys = ("ne", "sr", "spl", "ndtw")
    means = {k: np.mean([i[k] for i in finished]) for k in keys}
    print(f"{len(finished)} episodes: " + "  ".join(
        f"{k.upper()} {means[k]:.2f}" if k == "ne" else f"{k.upper()} {100 * means[k]:.1f}"
        for k in keys))


if __name__ == "__main__":
    main()
