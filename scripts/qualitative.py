#!/usr/bin/python3
"""The paper's Figure 3 on our benchmark: one val_unseen episode as the IL
baseline and BudVLN ran it (scripts/experiments, same seed): top-down paths
over the scene's map, a strip of first-person frames along each agent's path,
and each episode's video (docs/results.md).

The episode: the lowest id among those BudVLN finished successfully and the
IL baseline did not; if there is none, the one where BudVLN's navigation
error is lowest relative to IL's. Everything is drawn by `budvln dataset map`
and `budvln render` from the runs' predictions files.

Usage: scripts/qualitative.py [--root runs/experiments] [--seed 1]
                              [--data data/quickstart] [--out docs/figures]
"""
import argparse
import gzip
import json
import os
import subprocess
import sys
import textwrap

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
METHODS = [("il", "pretrained", "IL baseline"), ("budvln", "budvln", "BudVLN")]


def fail(msg):
    print(f"qualitative: error: {msg}", file=sys.stderr)
    sys.exit(1)


def per_episode(run, tag):
    path = os.path.join(run, f"eval_{tag}_val_unseen.jsonl")
    if not os.path.exists(path):
        fail(f"{path} is missing (has scripts/experiments run this method and seed?)")
    with open(path) as f:
        return {j["episode_id"]: j for j in (json.loads(l) for l in f if l.strip())}


def pick(il, ours):
    both = sorted(set(il) & set(ours))
    if not both:
        fail("the two runs share no evaluated episode")
    wins = [e for e in both if ours[e]["success"] > 0 and il[e]["success"] == 0]
    if wins:
        return wins[0], "the lowest id BudVLN finished and the IL baseline did not"
    e = min(both, key=lambda e: ours[e]["ne"] - il[e]["ne"])
    return e, "no episode where only BudVLN succeeded: the largest NE improvement"


def run(cmd):
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        fail(f"{' '.join(cmd[:3])}: {out.stderr.strip()}")
    return out.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", default="runs/experiments")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--data", default="data/quickstart")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "release", "budvln"))
    ap.add_argument("--out", default="docs/figures")
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--size", default="128x128")
    a = ap.parse_args()
    runs = {m: os.path.join(a.root, f"{m}-s{a.seed}") for m, _, _ in METHODS}
    evals = {m: per_episode(runs[m], tag) for m, tag, _ in METHODS}
    episode, why = pick(evals["il"], evals["budvln"])
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.data, "val_unseen", "val_unseen.json.gz"), "rb") as f:
        data = json.loads(gzip.decompress(f.read()))
    ep = next(e for e in data["episodes"] if int(e["episode_id"]) == episode)
    instruction = ep["instruction"]["instruction_text"]
    panels = []
    for m, tag, label in METHODS:
        pred = os.path.join(runs[m], f"predictions_{tag}_val_unseen.json")
        base = os.path.join(a.out, f"qualitative_{m}")
        common = ["--config", os.path.join(runs[m], "config.yaml"), "--dataset", a.data,
                  "--split", "val_unseen", "--episode", str(episode), "--predictions", pred]
        run([a.bin, "dataset", "map"] + common + ["--out", base + "_map.png"])
        run([a.bin, "render"] + common + ["--size", a.size, "--strip", base + "_strip.png",
                                          "--strip-frames", str(a.frames), "--video",
                                          base + ".mp4"])
        panels.append((m, label, base, evals[m][episode]))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.image as mpimg
        import matplotlib.pyplot as plt
    except ImportError:
        fail("python3-matplotlib is not installed")
    fig, axes = plt.subplots(2, 2, figsize=(14, 8.5), gridspec_kw={"width_ratios": [1.3, 2.6]})
    for row, (m, label, base, e) in enumerate(panels):
        verdict = "success" if e["success"] > 0 else "failure"
        axes[row][0].imshow(mpimg.imread(base + "_map.png"))
        axes[row][0].set_title(f"{label}: {verdict}, NE {e['ne']:.2f} m, SPL {100 * e['spl']:.0f}",
                               fontsize=9)
        axes[row][1].imshow(mpimg.imread(base + "_strip.png"))
        axes[row][1].set_title(f"{label}: {a.frames} frames evenly spaced over its "
                               f"{e['steps']} steps", fontsize=9)
        for ax in axes[row]:
            ax.axis("off")
    wrapped = "\n".join(textwrap.wrap(instruction, 140))
    fig.suptitle(f"val_unseen episode {episode} (seed {a.seed}): \"{wrapped}\"", fontsize=9)
    fig.tight_layout()
    out_png = os.path.join(a.out, "qualitative.png")
    fig.savefig(out_png, dpi=100)
    with open(os.path.join(a.out, "qualitative.json"), "w") as f:
        json.dump({"episode_id": episode, "seed": a.seed, "chosen": why,
                   "instruction": instruction,
                   "runs": {m: evals[m][episode] for m, _, _ in METHODS}}, f, indent=1)
    print(f"qualitative: episode {episode} ({why}); wrote {out_png}, "
          f"{a.out}/qualitative_{{il,budvln}}{{_map.png,_strip.png,.mp4}}")


if __name__ == "__main__":
    main()
