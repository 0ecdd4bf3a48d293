#!/usr/bin/python3
"""How long the reference path itself stays in the goal zone before its STOP.

The forced-stop trigger (actors.triggers.forced_stop_grace_steps) fires when
an agent spends that many consecutive actions within the success radius of
the goal without calling STOP. A grace shorter than what the ground-truth
path spends there would fire on an agent that imitates it exactly. For each
episode of a split this counts the consecutive actions the ground truth
takes, up to its STOP, from positions within `--radius` of the goal in the
horizontal plane (a straight-line distance: never more than the geodesic
one, so the count is an upper bound of the trigger's, equal to it in an
open room), and prints the median, the 90th percentile and the share of
episodes at or above each grace.

Usage: scripts/goal_zone_steps.py data/r2r [--split train] [--grace 12 25]
"""
import argparse
import gzip
import json
import math
import os
import statistics


def zone_run(episode, gt, radius):
    goal = episode["goals"][0]["position"]
    locations, run, at = gt["locations"], 0, 0
    for action in gt["actions"]:
        if action == 0:  # STOP
            break
        p = locations[at]
        inside = math.hypot(p[0] - goal[0], p[2] - goal[2]) < radius
        run = run + 1 if inside else 0
        if action == 1:  # MOVE_FORWARD: the next location
            at += 1
    return run


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset", help="dataset root (<root>/<split>/<split>.json.gz)")
    ap.add_argument("--split", default="train")
    ap.add_argument("--radius", type=float, default=3.0, help="success radius (m)")
    ap.add_argument("--grace", type=int, nargs="+", default=[12, 25])
    a = ap.parse_args()
    base = os.path.join(a.dataset, a.split, a.split)
    with gzip.open(base + ".json.gz") as f:
        episodes = json.load(f)["episodes"]
    with gzip.open(base + "_gt.json.gz") as f:
        gt = json.load(f)
    runs = sorted(zone_run(e, gt[str(e["episode_id"])], a.radius) for e in episodes)
    n = len(runs)
    print(f"{a.split}: {n} episodes; actions in the goal zone before STOP: "
          f"median {statistics.median(runs):g}, 90th percentile {runs[int(0.9 * n)]}, max {runs[-1]}")
    for g in a.grace:
        share = sum(r >= g for r in runs) / n
        print(f"  {100 * share:.1f}% of episodes take {g} or more")


if __name__ == "__main__":
    main()
