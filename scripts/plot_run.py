#!/usr/bin/python3
"""Training curves of a budvln run, drawn with matplotlib from its
metrics.jsonl (docs/metrics.md): one column per phase (pretraining,
fine-tuning), x in optimizer updates (env steps on the top axis), each
per-update series raw and smoothed, and the evaluations' SR and SPL with
their 95% intervals at the updates they were made. `budvln train` writes
<run>/curves.png with it at the end of a run; run it by hand on a running or
finished run:

    scripts/plot_run.py runs/quickstart            # -> runs/quickstart/curves.png
    scripts/plot_run.py results/r2r/budvln-s1 --out /tmp/budvln-s1.png
"""
import argparse
import gzip
import json
import os
import sys

PHASES = [("pretrain", "pretraining (IL)"), ("finetune", "fine-tuning")]
# (row title, [(key path, label)]): the per-update series, one axis per row.
ROWS = [
    ("loss", [("loss.total", "total"), ("loss.il", "IL"), ("loss.grpo", "GRPO"),
              ("loss.rect", "rectification")]),
    ("routes per update", [("routes.groups", "groups"), ("routes.degenerate_groups", "degenerate"),
                           ("routes.rectifications", "rectifications"), ("routes.demos", "demos")]),
    ("GRPO", [("kl", "KL to reference"), ("clip_fraction", "clip fraction"),
              ("advantage_abs_mean", "mean |advantage|")]),
]


def read(run):
    for name in ("metrics.jsonl", "metrics.jsonl.gz"):
        path = os.path.join(run, name)
        if os.path.exists(path):
            opener = gzip.open if name.endswith(".gz") else open
            with opener(path, "rt") as f:
                return [json.loads(line) for line in f if line.strip()]
    sys.exit(f"plot_run: {run} has no metrics.jsonl")


def value(j, dotted):
    for part in dotted.split("."):
        if not isinstance(j, dict) or part not in j:
            return None
        j = j[part]
    return j if isinstance(j, (int, float)) else None


def smooth(y, span):
    """Exponential moving average with the given span (in updates)."""
    alpha, out, s = 2.0 / (span + 1), [], None
    for v in y:
        s = v if s is None else alpha * v + (1 - alpha) * s
        out.append(s)
    return out


def evaluations(lines, phase):
    """(update, tag, {split: eval line}) of a phase's evaluations: those
    tagged <phase>-<update>, and the end-of-phase one (pretrained: after
    pretraining, and fine-tuning's start; the method's tag: after
    fine-tuning)."""
    updates = [j["update"] for j in lines if j.get("phase") == phase]
    if not updates:
        return []
    last = max(updates)
    found = {}
    for j in lines:
        if j.get("phase") != "eval" or j.get("blind", "none") != "none":
            continue
        tag = str(j["tag"])
        if tag.startswith(phase + "-"):
            u = int(tag.split("-", 1)[1])
        elif phase == "finetune" and tag == "pretrained":
            u = 0  # where fine-tuning starts from
        elif (phase == "pretrain" and tag == "pretrained") or (
                phase == "finetune" and not tag.startswith(("pretrain", "finetune", "untrained"))):
            u = last
        else:
            continue
        found.setdefault((u, tag), {})[j["split"]] = j
    return [(u, tag, splits) for (u, tag), splits in sorted(found.items())]


def plot(lines, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    phases = [(p, title) for p, title in PHASES if any(j.get("phase") == p for j in lines)]
    if not phases:
        sys.exit("plot_run: no training updates in metrics.jsonl yet")
    rows = len(ROWS) + 1
    fig, axes = plt.subplots(rows, len(phases), figsize=(6.5 * len(phases), 2.6 * rows),
                             squeeze=False)
    for col, (phase, title) in enumerate(phases):
        ups = [j for j in lines if j.get("phase") == phase]
        x = [j["update"] for j in ups]
        span = max(5, len(ups) // 30)
        for row, (name, series) in enumerate(ROWS):
            ax = axes[row][col]
            for k, (key, label) in enumerate(series):
                pts = [(u, value(j, key)) for u, j in zip(x, ups) if value(j, key) is not None]
                if not pts or all(v == 0 for _, v in pts):
                    continue
                xs, ys = zip(*pts)
                ax.plot(xs, ys, color=f"C{k}", alpha=0.2, linewidth=0.8)
                ax.plot(xs, smooth(ys, span), color=f"C{k}", label=label)
            ax.set_ylabel(name)
            ax.grid(alpha=0.3)
            if ax.lines:
                ax.legend(fontsize=7, loc="upper right")
            else:
                ax.text(0.5, 0.5, "none in this phase", ha="center", va="center",
                        transform=ax.transAxes, color="0.5")
        ax = axes[rows - 1][col]
        for split_k, split in enumerate(sorted({s for _, _, ss in evaluations(lines, phase)
                                                for s in ss})):
            for m_k, metric in enumerate(("sr", "spl")):
                pts = [(u, ss[split]) for u, _, ss in evaluations(lines, phase) if split in ss]
                if not pts:
                    continue
                xs = [u for u, _ in pts]
                ys = [100 * j["metrics"][metric] for _, j in pts]
                bounds = [interval(j, metric, y) for (_, j), y in zip(pts, ys)]
                lo, hi = [b[0] for b in bounds], [b[1] for b in bounds]
                color = f"C{2 * split_k + m_k}"
                ax.errorbar(xs, ys, yerr=[[y - l for y, l in zip(ys, lo)],
                                          [h - y for y, h in zip(ys, hi)]],
                            marker="o", capsize=3, color=color,
                            label=f"{split} {metric.upper()}")
        ax.set_ylabel("evaluation (%), 95% CI")
        ax.grid(alpha=0.3)
        if ax.lines or ax.containers:
            ax.legend(fontsize=7, loc="lower right")
        axes[0][col].set_title(title)
        axes[rows - 1][col].set_xlabel("optimizer updates")
        # Env steps at the top of the column, read from the same updates.
        steps = [j.get("env_steps", 0) for j in ups]
        if steps and x:
            top = axes[0][col].secondary_xaxis(
                "top", functions=(lambda u, x=x, s=steps: _interp(u, x, s),
                                  lambda e, x=x, s=steps: _interp(e, s, x)))
            top.set_xlabel("env steps", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=100)


def interval(j, metric, y):
    """An evaluation's 95% interval of `metric` in %, (y, y) when it has none."""
    ci = j.get("ci95", {}).get(metric)
    return (100 * ci[0], 100 * ci[1]) if ci else (y, y)


def _interp(v, xs, ys):
    import numpy as np
    return np.interp(v, xs, ys)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="a run directory (or a results folder's run)")
    ap.add_argument("--out", help="the PNG (default: <run>/curves.png)")
    a = ap.parse_args()
    out = a.out or os.path.join(a.run, "curves.png")
    plot(read(a.run), out)
    print(f"plot_run: wrote {out}")


if __name__ == "__main__":
    main()
