#!/usr/bin/python3
"""Writes docs/results.md from the runs of scripts/experiments.

Every number comes from the runs' metrics.jsonl: the final evaluations
(NE, OS, SR, SPL, nDTW on val_seen and val_unseen, mean and standard
deviation over seeds), the fine-tuning cost (wall time, env steps, learner
updates, learner and actor CPU seconds) and, when python3-matplotlib is
installed, curves of SR and SPL against fine-tuning wall time and env steps.
"""
import argparse
import json
import math
import os
import statistics
import subprocess

ROWS = [("il", "IL (pretrained)"), ("dagger", "DAgger"), ("rect_only", "Rect only"),
        ("grpo_only", "GRPO only"), ("budvln", "BudVLN")]
SPLITS = ["val_seen", "val_unseen"]
METRICS = [("ne", "NE", False), ("os", "OS", True), ("sr", "SR", True), ("spl", "SPL", True),
           ("ndtw", "nDTW", True)]


def read_lines(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def runs_of(root, method):
    """(seed, run dir) of every finished run of a method."""
    out = []
    for name in sorted(os.listdir(root)):
        d = os.path.join(root, name)
        if not (os.path.isdir(d) and name.startswith(method + "-s")):
            continue
        if os.path.exists(os.path.join(d, "done")):
            out.append((int(name[len(method) + 2:]), d))
    return out


def final_evals(lines, method):
    tag = "pretrained" if method == "il" else method
    return {j["split"]: j for j in lines if j.get("phase") == "eval" and j.get("tag") == tag}


def cost(lines):
    ft = [j for j in lines if j.get("phase") == "finetune"]
    if not ft:
        return None
    start = next((j for j in lines if j.get("phase") == "eval" and j.get("tag") == "pretrained"),
                 None)
    w0 = start["wall_seconds"] if start else 0.0
    s0 = start["env_steps"] if start else 0
    last = ft[-1]
    def actor_seconds(j):
        return sum(j["actors"]["seconds"][k] for k in ("render", "env", "inference"))
    # From the first update on (the counters are cumulative; in-phase
    # evaluations are included).
    actor = actor_seconds(last) - actor_seconds(ft[0])
    return {"wall": last["wall_seconds"] - w0, "env_steps": last["env_steps"] - s0,
            "updates": len(ft), "learner_cpu": last["learner_seconds"] - ft[0]["learner_seconds"],
            "actor_cpu": actor}


def mean_sd(values, scale=1.0, digits=1):
    """'m ± sd' of values * scale ('m' alone for one value, '-' for none)."""
    if not values:
        return "-"
    m = statistics.mean(values) * scale
    if len(values) == 1:
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} ± {statistics.stdev(values) * scale:.{digits}f}"


def curves(root, out_png):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    for method, label in ROWS[1:]:
        for seed, d in runs_of(root, method):
            lines = read_lines(os.path.join(d, "metrics.jsonl"))
            start = next((j for j in lines if j.get("tag") == "pretrained"), None)
            if start is None:
                continue
            pts = [start] + [j for j in lines if j.get("phase") == "eval" and j.get("split") ==
                             "val_unseen" and (j["tag"].startswith("finetune-") or
                                               j["tag"] == method)]
            pts = [p for p in pts if p.get("split") == "val_unseen"]
            x_wall = [max(0.0, p["wall_seconds"] - start["wall_seconds"]) / 60 for p in pts]
            x_steps = [p["env_steps"] - start["env_steps"] for p in pts]
            for row, key in enumerate(["sr", "spl"]):
                y = [100 * p["metrics"][key] for p in pts]
                kw = dict(label=f"{label} s{seed}", marker="o", alpha=0.8)
                axes[row][0].plot(x_wall, y, **kw)
                axes[row][1].plot(x_steps, y, **kw)
    for row, key in enumerate(["SR", "SPL"]):
        axes[row][0].set_xlabel("fine-tuning wall time (min)")
        axes[row][1].set_xlabel("fine-tuning env steps")
        for col in range(2):
            axes[row][col].set_ylabel(f"val_unseen {key} (%)")
            axes[row][col].grid(alpha=0.3)
    axes[0][1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_png, dpi=100)
    return True


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", default="runs/experiments")
    ap.add_argument("--out", default="docs/results.md")
    a = ap.parse_args()
    commits = set()
    table = {}
    costs = {}
    seeds = {}
    for method, _ in ROWS:
        runs = runs_of(a.root, method)
        seeds[method] = [s for s, _ in runs]
        for _, d in runs:
            with open(os.path.join(d, "commit")) as f:
                commits.add(f.read().strip())
            lines = read_lines(os.path.join(d, "metrics.jsonl"))
            for split, j in final_evals(lines, method).items():
                for key, _, _ in METRICS:
                    table.setdefault((method, split, key), []).append(j["metrics"][key])
            c = cost(lines)
            if c:
                for k, v in c.items():
                    costs.setdefault((method, k), []).append(v)
    out = []
    out.append("# Results: IL vs DAgger vs Rect only vs GRPO only vs BudVLN\n")
    out.append("Produced by `scripts/experiments` (runs under `" + a.root + "`, configs in "
               "`configs/experiments/`), tables by `scripts/results.py`; commit(s): " +
               ", ".join(sorted(commits) or ["none"]) + ". Mean ± standard deviation over the "
               "seeds listed; NE in metres, the rest in %.\n")
    for split in SPLITS:
        out.append(f"\n## {split}\n")
        out.append("| method | seeds | " + " | ".join(
            f"{name} {'↑' if up else '↓'}" for _, name, up in METRICS) + " |")
        out.append("|---|---|" + "---|" * len(METRICS))
        for method, label in ROWS:
            cells = []
            for key, _, _ in METRICS:
                v = table.get((method, split, key), [])
                cells.append(mean_sd(v, 1.0, 2) if key == "ne" else mean_sd(v, 100.0))
            out.append(f"| {label} | {len(seeds[method])} | " + " | ".join(cells) + " |")
    out.append("\n## Training cost (fine-tuning only, as the paper's Table 3)\n")
    out.append("Wall time and env steps from the start of fine-tuning; CPU seconds from its first "
               "update (in-phase evaluations included).\n")
    out.append("| method | wall time (min) | env steps | learner updates | learner CPU (s) | "
               "actor CPU (s) |")
    out.append("|---|---|---|---|---|---|")
    for method, label in ROWS[1:]:
        def c(key, scale=1.0, digits=0):
            return mean_sd(costs.get((method, key), []), scale, digits)
        out.append(f"| {label} | {c('wall', 1 / 60, 1)} | {c('env_steps')} | {c('updates')} | "
                   f"{c('learner_cpu')} | {c('actor_cpu')} |")
    png = os.path.join(os.path.dirname(a.out), "results_curves.png")
    if curves(a.root, png):
        out.append("\n![SR and SPL on val_unseen against fine-tuning wall time and env steps]"
                   "(results_curves.png)\n")
    else:
        out.append("\n(curves: python3-matplotlib is not installed)\n")
    with open(a.out, "w") as f:
        f.write("\n".join(out) + "\n")
    print(f"results: wrote {a.out}")


if __name__ == "__main__":
    main()
