#!/usr/bin/python3
"""VecEnv from Python against its peers, in one run on the same cores:

  cpp      VecEnv from C++ (bench/python/budvln_bench_python: N envs, T
           threads, random actions, no inference)
  vec      budvln.VecEnv from Python, the same N, T and actions drawn by numpy
  singles  a Python loop over N budvln.VecEnv(num_envs=1), one thread each
           stepped in turn (what a gym-style loop over single envs does)

Env steps per second, medians of --rounds alternated rounds; the target is
vec >= 0.9 x cpp. Writes a table to stdout (docs/benchmarks.md quotes it with
this command and its commit).

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_env.py
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time

import numpy as np

import budvln

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def steps_per_second(step, n, seconds):
    """Calls step() until `seconds` have passed; env steps per second."""
    step()  # warm-up (scene loads, renderer creation)
    calls, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        step()
        calls += 1
    return calls * n / (time.perf_counter() - t0)


def vec(data, n, threads, seconds):
    env = budvln.VecEnv(data, "train", num_envs=n, threads=threads, seed=1)
    env.reset()
    rng = np.random.default_rng(1)
    return steps_per_second(lambda: env.step(rng.integers(0, 4, size=n)), n, seconds)


def singles(data, n, seconds):
    envs = [budvln.VecEnv(data, "train", num_envs=1, threads=1, seed=i) for i in range(n)]
    for e in envs:
        e.reset()
    rng = np.random.default_rng(1)

    def step():
        for e in envs:
            e.step(rng.integers(0, 4, size=1))
    return steps_per_second(step, n, seconds)


def cpp(build, n, threads):
    out = subprocess.run(
        [os.path.join(build, "bench", "python", "budvln_bench_python"),
         f"--benchmark_filter=BM_VecEnvStep/{n}/{threads}/", "--benchmark_format=json",
         "--benchmark_min_time=2"], check=True, capture_output=True, text=True).stdout
    return json.loads(out)["benchmarks"][0]["steps_per_s"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=3.0)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "tiny")
        budvln.generate("tiny", data, seed=1)
        got = {"cpp": [], "vec": [], "singles": []}
        for _ in range(a.rounds):
            got["cpp"].append(cpp(a.build, a.envs, a.threads))
            got["vec"].append(vec(data, a.envs, a.threads, a.seconds))
            got["singles"].append(singles(data, a.envs, a.seconds))
    med = {k: statistics.median(v) for k, v in got.items()}
    print(f"| path ({a.envs} envs, {a.threads} threads, 64x64 RGB-D, random actions) | "
          f"env steps/s (median of {a.rounds}) | vs C++ |")
    print("|---|---|---|")
    for k, label in (("cpp", "VecEnv from C++"), ("vec", "budvln.VecEnv from Python"),
                     ("singles", "Python loop over single envs")):
        print(f"| {label} | {med[k]:,.0f} | {med[k] / med['cpp']:.2f} |")
    print(f"\ntarget: Python VecEnv >= 0.90 x C++: "
          f"{'met' if med['vec'] >= 0.9 * med['cpp'] else 'not met'}")


if __name__ == "__main__":
    main()
