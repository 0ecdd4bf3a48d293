#!/usr/bin/python3
"""Times Google Benchmark binaries against each other on a shared host.

Each repetition runs every binary once, in a random order (seeded), with
the same --benchmark_filter; prints, per benchmark, the median of one
counter over the repetitions for each binary, then every value. With
--stop PATTERN, the processes whose command line matches it (pgrep -f) are
stopped (SIGSTOP) for the length of each single run and continued after it,
so a long job sharing the host (a training run, a build) pauses without
losing its work; keep each run short (a few seconds) when the stopped
process has peers that time it out.

  bench/alternate.py --filter 'BM_ConvLayerBackward/[0-3]$' --reps 11 \\
      --stop 'cc1plus|ninja' OLD_BINARY NEW_BINARY
"""
import argparse
import collections
import json
import os
import random
import signal
import statistics
import subprocess
import time


def pids(pattern):
    if not pattern:
        return []
    out = subprocess.run(["pgrep", "-f", pattern], capture_output=True, text=True).stdout
    mine = {os.getpid(), os.getppid()}  # our own command line may match
    return [int(p) for p in out.split() if int(p) not in mine]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("binaries", nargs="+")
    ap.add_argument("--filter", required=True, help="--benchmark_filter for every binary")
    ap.add_argument("--reps", type=int, default=9)
    ap.add_argument("--counter", default="GFLOP/s", help="the counter compared (e.g. pct_peak)")
    ap.add_argument("--min-time", default="0.2", help="--benchmark_min_time per benchmark")
    ap.add_argument("--stop", default="", help="pgrep -f pattern of processes to stop per run")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    values = collections.defaultdict(list)
    for _ in range(a.reps):
        for b in rng.sample(a.binaries, len(a.binaries)):
            stopped = pids(a.stop)
            for p in stopped:
                os.kill(p, signal.SIGSTOP)
            started = time.time()
            try:
                out = subprocess.run([b, f"--benchmark_filter={a.filter}",
                                      f"--benchmark_min_time={a.min_time}",
                                      "--benchmark_format=json"],
                                     capture_output=True, text=True, check=True).stdout
            finally:
                for p in stopped:
                    os.kill(p, signal.SIGCONT)
            for bm in json.loads(out)["benchmarks"]:
                values[(bm["name"], b)].append(bm.get(a.counter, float("nan")))
            if stopped:  # let the stopped jobs catch up (heartbeats) before the next stop
                time.sleep(max(2.0, time.time() - started))
    print(f"median {a.counter} over {a.reps} repetitions: " +
          " | ".join(os.path.basename(b) for b in a.binaries))
    for name in sorted({n for n, _ in values}):
        cells = [statistics.median(values[(name, b)]) for b in a.binaries]
        every = " / ".join(",".join(f"{v:.3g}" for v in values[(name, b)]) for b in a.binaries)
        print(f"{name:34s} " + " ".join(f"{c:8.3g}" for c in cells) + f"   all: {every}")


if __name__ == "__main__":
    main()
