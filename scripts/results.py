#!/usr/bin/python3
"""Writes docs/results.md (with --unimodal ROOT: prints the table of
scripts/unimodal's runs instead). Two experiments, each from its own runs:

- the pre-registered r2r experiment, the main one (scripts/r2r_report.py),
  from what its runs committed under results/r2r/, with intervals and paired
  differences from `budvln compare`, then the exploratory arms run after its
  result (scripts/r2r_exploratory_report.py, results/r2r_exploratory/);
- the quickstart comparison, the small one, from the runs of
  scripts/experiments under --root: the final evaluations (NE, OS, SR, SPL,
  nDTW on val_seen and val_unseen, mean and standard deviation over seeds),
  the fine-tuning cost (wall time, env steps, learner updates, learner and
  actor busy seconds, process CPU) and, when python3-matplotlib is
  installed, curves of SR and SPL against fine-tuning wall time and env
  steps; then the paper's claims checked per seed, the hyper-parameters that
  differ from the paper and the qualitative figure (scripts/qualitative.py).
"""
import argparse
import gzip
import json
import math
import os
import statistics
import subprocess
import sys

import r2r_exploratory_report
import r2r_report

ROWS = [("il", "IL (pretrained)"), ("dagger", "DAgger"), ("rect_only", "Rect only"),
        ("grpo_only", "GRPO only"), ("budvln", "BudVLN")]
SPLITS = ["val_seen", "val_unseen"]
METRICS = [("ne", "NE", False), ("os", "OS", True), ("sr", "SR", True), ("spl", "SPL", True),
           ("ndtw", "nDTW", True)]


def open_text(path):
    """A run's file, from a run directory (plain) or from a results folder
    (the same file gzipped by scripts/experiments)."""
    if not os.path.exists(path) and os.path.exists(path + ".gz"):
        return gzip.open(path + ".gz", "rt")
    return open(path)


def read_lines(path):
    with open_text(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def finished(d):
    """A finished run: scripts/experiments writes its `commit` when it ends
    (and copies it to the results folder)."""
    return os.path.exists(os.path.join(d, "commit"))


def runs_of(root, method):
    """(seed, run dir) of every finished run of a method."""
    out = []
    for name in sorted(os.listdir(root)) if os.path.isdir(root) else []:
        d = os.path.join(root, name)
        if os.path.isdir(d) and name.startswith(method + "-s") and finished(d):
            out.append((int(name[len(method) + 2:]), d))
    return out


def final_evals(lines, method):
    tag = "pretrained" if method == "il" else method
    return {j["split"]: j for j in lines if j.get("phase") == "eval" and j.get("tag") == tag
            and j.get("blind", "none") == "none"}


def cost(lines):
    ft = [j for j in lines if j.get("phase") == "finetune"]
    if not ft:
        return None
    # Fine-tuning starts after the last evaluation of the pretrained start.
    start = next((j for j in reversed(lines)
                  if j.get("phase") == "eval" and j.get("tag") == "pretrained"), None)
    w0 = start["wall_seconds"] if start else 0.0
    s0 = start["env_steps"] if start else 0
    last = ft[-1]
    # In-phase evaluations: each eval line's wall time minus the previous
    # line's is (an upper bound of) the time that evaluation took.
    evals, prev = 0.0, None
    for j in lines:
        if j.get("phase") == "eval" and str(j.get("tag", "")).startswith("finetune-") and prev:
            evals += j["wall_seconds"] - prev["wall_seconds"]
        prev = j

    def actor_seconds(j):
        return sum(j["actors"]["seconds"][k] for k in ("render", "env", "inference"))
    # From the first update on (the counters are cumulative; in-phase
    # evaluations are included).
    actor = actor_seconds(last) - actor_seconds(ft[0])
    cpu = None
    if "cpu_seconds" in last and start is not None and "cpu_seconds" in start:
        cpu = last["cpu_seconds"] - start["cpu_seconds"]  # evaluations included
    return {"cpu": cpu, "wall": last["wall_seconds"] - w0 - evals, "env_steps": last["env_steps"] - s0,
            "updates": len(ft), "learner_busy": last["learner_seconds"] - ft[0]["learner_seconds"],
            "actors_busy": actor}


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
    for i, (method, label) in enumerate(ROWS[1:]):
        # One curve per method: the mean over seeds at each evaluation (the
        # seeds evaluate at the same updates), the band one standard
        # deviation. Wall time leaves the evaluations out, as the cost table.
        per_seed = []
        for seed, d in runs_of(root, method):
            lines = read_lines(os.path.join(d, "metrics.jsonl"))
            start = next((j for j in lines if j.get("tag") == "pretrained" and
                          j.get("split") == "val_unseen"), None)
            if start is None:
                continue
            pts, evals, prev = [(0.0, 0, start)], 0.0, start
            for j in lines[lines.index(start) + 1:]:
                tagged = str(j.get("tag", ""))
                if j.get("phase") == "eval" and (tagged.startswith("finetune-") or
                                                  tagged == method):
                    if j["split"] == "val_unseen":
                        wall = j["wall_seconds"] - start["wall_seconds"] - evals
                        pts.append((wall - (j["wall_seconds"] - prev["wall_seconds"]),
                                    j["env_steps"] - start["env_steps"], j))
                    evals += j["wall_seconds"] - prev["wall_seconds"]
                prev = j
            per_seed.append(pts)
        if not per_seed:
            continue
        n = min(len(p) for p in per_seed)
        color = f"C{i}"
        for row, key in enumerate(["sr", "spl"]):
            for col, pick in enumerate((lambda p: p[0] / 60, lambda p: p[1])):
                x = [statistics.mean(pick(p[k]) for p in per_seed) for k in range(n)]
                ys = [[100 * p[k][2]["metrics"][key] for p in per_seed] for k in range(n)]
                y = [statistics.mean(v) for v in ys]
                sd = [statistics.stdev(v) if len(v) > 1 else 0.0 for v in ys]
                ax = axes[row][col]
                ax.plot(x, y, marker="o", color=color,
                        label=f"{label} ({len(per_seed)} seeds)")
                ax.fill_between(x, [a - b for a, b in zip(y, sd)],
                                [a + b for a, b in zip(y, sd)], color=color, alpha=0.12)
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


def paired(values, a, b):
    """Per-seed differences b - a over the seeds both have."""
    return [values[b][s] - values[a][s] for s in sorted(set(values.get(a, {})) &
                                                        set(values.get(b, {})))]


def verdict(diffs, sign):
    """Whether per-seed differences have the claimed sign (+1 / -1)."""
    if not diffs:
        return "not run"
    agree = sum(1 for d in diffs if d * sign > 0)
    if agree == len(diffs):
        return "reproduced" + (" (one seed)" if len(diffs) == 1 else f" (all {len(diffs)} seeds)")
    if agree == 0:
        return "not reproduced" + ("" if len(diffs) == 1 else f" (no seed of {len(diffs)})")
    return f"mixed ({agree} of {len(diffs)} seeds)"


def claims(table, costs):
    """The paper's claims, each checked on the runs: per-seed paired
    differences (every method starts from its seed's IL checkpoint)."""
    def metric(split, key):
        return {m: table.get((m, split, key), {}) for m, _ in ROWS}

    sr, spl = metric("val_unseen", "sr"), metric("val_unseen", "spl")
    rows = [
        ("BudVLN raises SR over IL (Table 1)", paired(sr, "il", "budvln"), +1, 100, "points"),
        ("BudVLN raises SPL over IL (Table 1)", paired(spl, "il", "budvln"), +1, 100, "points"),
        ("Rectification alone raises SR over IL (Table 2)", paired(sr, "il", "rect_only"), +1,
         100, "points"),
        ("Rectification alone slightly lowers SPL (Table 2)", paired(spl, "il", "rect_only"), -1,
         100, "points"),
        ("Adding GRPO to rectification raises SPL (Table 2)", paired(spl, "rect_only", "budvln"),
         +1, 100, "points"),
        ("DAgger gains less SR than BudVLN (the paper's DAgger comparison)", paired(sr, "dagger", "budvln"), +1, 100,
         "points (BudVLN - DAgger)"),
    ]
    wall = {m: costs.get((m, "wall"), {}) for m, _ in ROWS}
    busy = {m: {s: costs.get((m, "learner_busy"), {}).get(s, 0) + v
               for s, v in costs.get((m, "actors_busy"), {}).items()} for m, _ in ROWS}
    episodes = [j for (m, split, key), v in table.items() if split == "val_unseen" and key == "sr"
                for j in v.values()]
    p = statistics.mean(episodes) if episodes else 0.0
    out = ["\n### The paper's claims, checked\n",
           "Differences on val_unseen, paired by seed (all methods of a seed start from "
           "the same IL checkpoint): mean, then each seed. A claim is reproduced when every "
           "seed shows the claimed sign.\n",
           "| claim | mean difference | per seed | verdict |", "|---|---|---|---|"]
    for text, diffs, sign, scale, unit in rows:
        mean = f"{statistics.mean(diffs) * scale:+.1f} {unit}" if diffs else "-"
        each = ", ".join(f"{d * scale:+.1f}" for d in diffs) or "-"
        out.append(f"| {text} | {mean} | {each} | {verdict(diffs, sign)} |")
    for what, table_ in (("wall time", wall), ("busy seconds (learner + actors)", busy)):
        ratios = [table_["dagger"][s] / table_["budvln"][s]
                  for s in sorted(set(table_["dagger"]) & set(table_["budvln"]))
                  if table_["budvln"][s] > 0]
        if ratios:
            v = ("reproduced" if all(r > 1 for r in ratios) else
                 "not reproduced" if all(r <= 1 for r in ratios) else "mixed")
            out.append(f"| DAgger costs more than BudVLN (paper: 114 vs 27 GPU-hours, 4.2x), "
                       f"{what} | {statistics.mean(ratios):.2f}x | "
                       f"{', '.join(f'{r:.2f}x' for r in ratios)} | {v} |")
    n = int(max((v for (m, split, key), seeds in table.items() if split == "val_unseen" and
                 key == "episodes" for v in seeds.values()), default=0))
    se = 100 * math.sqrt(2 * p * (1 - p) / n) if p > 0 else 0.0
    out.append(f"\nHow large a difference can be told from chance: val_unseen has {n} episodes and "
               f"SR is about {100 * p:.0f}% here, so the standard error of one difference of two "
               f"SRs is about {se:.1f} points (binomial, treating the two runs as independent; "
               "paired episodes make it somewhat smaller). Per-seed differences within about twice "
               "that are not evidence either way; the verdicts above only say whether the seeds "
               "agree in sign.")
    return out


# What the paper sets (section 4.1 and docs/reference.md "The BudVLN method") against what
# these runs used (read from the runs' merged config.yaml), and why.
HYPER = [
    ("fine-tuning learning rate", "5e-7 (AdamW, LoRA on a 7B model)", "pretrain.finetune_lr",
     "a small policy trained in full needs far larger steps; 5e-7 would not move it within "
     "the updates affordable on 2 cores"),
    ("pretraining learning rate", "StreamVLN's setup", "pretrain.lr",
     "our own imitation phase on the generated dataset"),
    ("group size G", "4", "learner.group_size", ""),
    ("sampling temperature", "0.4 (code: 0.5)", "learner.temperature", ""),
    ("rectification decay per step", "unspecified ('decay exponentially')",
     "learner.rect_decay", "the paper gives no rate"),
    ("KL weight beta", "unspecified", "learner.kl_beta", "the paper gives no value"),
    ("fine-tuning updates x instructions", "the R2R-CE training set", "learner.updates",
     "fits the 2-core budget (times learner.instructions_per_update instructions)"),
    ("DAgger iterations x episodes", "VLN-CE's schedule, p = 0.75", "learner.dagger_iterations",
     "scaled to the dataset (times learner.dagger_episodes_per_iteration episodes; "
     "learner.dagger_p as in VLN-CE)"),
]


def discussion(checked, costs):
    """Where the runs agree and disagree with the paper, from the claims'
    verdicts and the cost table."""
    rows = [line.split(" | ") for line in checked if line.startswith("| ") and
            not line.startswith("| claim") and not line.startswith("|---")]
    agree = [r[0][2:] for r in rows if r[-1].startswith("reproduced")]
    differ = [f"{r[0][2:]} ({r[-1].rstrip(' |')}, mean {r[1]})" for r in rows
              if not r[-1].startswith("reproduced")]

    def mean(method, key):
        v = list(costs.get((method, key), {}).values())
        return statistics.mean(v) if v else None

    out = ["\n### Discussion\n"]
    out.append("Agrees with the paper: " + ("; ".join(agree) if agree else "none of the claims") +
               ".\n")
    out.append("Does not (or not on every seed): " + ("; ".join(differ) if differ else "none") +
               ".\n")
    actors, learner = mean("budvln", "actors_busy"), mean("budvln", "learner_busy")
    if actors is not None and learner is not None and actors + learner > 0:
        out.append(f"Where BudVLN's fine-tuning time goes: {actors:.0f} s in the actors and "
                   f"{learner:.0f} s in learner updates (means over seeds), so the "
                   f"{'rollouts' if actors > learner else 'updates'} take "
                   f"{100 * max(actors, learner) / (actors + learner):.0f}% of the busy time.\n")
    cpu_d, cpu_b = mean("dagger", "cpu"), mean("budvln", "cpu")
    learner_d = mean("dagger", "learner_busy")
    if cpu_d and cpu_b and learner_d is not None:
        ratio = cpu_d / cpu_b
        out.append(f"In process CPU time DAgger costs {cpu_d:.0f} s against BudVLN's {cpu_b:.0f} s "
                   f"({ratio:.2f}x; the paper: 4.2x, 114 against 27 GPU-hours), its learner "
                   f"{learner_d:.0f} s against BudVLN's {learner:.0f} s: "
                   + ("the paper's ordering holds here." if ratio > 1 else
                      "the ordering is the reverse of the paper's, where retraining a 7B model "
                      "on the aggregate dominates DAgger's cost." if learner_d > learner else
                      "the ordering is the reverse of the paper's.") + "\n")
    return out


def hyper_parameters(root):
    try:
        import yaml
    except ImportError:
        return ["\n(hyper-parameters: python3-yaml is not installed)\n"]

    def value(config, dotted):
        for part in dotted.split("."):
            config = config.get(part, {}) if isinstance(config, dict) else {}
        return config

    configs = {}
    for method in ("budvln", "dagger"):
        runs = runs_of(root, method)
        if runs:
            with open_text(os.path.join(runs[0][1], "config.yaml")) as f:
                configs[method] = yaml.safe_load(f)
    if not configs:
        return []
    size = os.path.getsize(os.path.join(runs_of(root, "il")[0][1], "pretrained.ckpt")) \
        if runs_of(root, "il") else 0
    out = ["\n### Hyper-parameters that differ from the paper\n",
           "Ours as the runs used them (their merged `config.yaml`); the model itself differs "
           f"most: a 64x64 RGB CNN + GRU policy of about {size / 4e6:.2f}M parameters (its "
           f"float32 checkpoint is {size / 1e6:.1f} MB) trained in full, instead of a 7B "
           "video-language model fine-tuned with LoRA.\n",
           "| setting | paper | ours | why |", "|---|---|---|---|"]
    for name, paper, key, why in HYPER:
        config = configs.get("dagger" if key.startswith("learner.dagger") else "budvln")
        if config is None:
            continue
        ours = value(config, key)
        if key == "learner.updates":
            ours = f"{ours} x {value(config, 'learner.instructions_per_update')}"
        if key == "learner.dagger_iterations":
            ours = f"{ours} x {value(config, 'learner.dagger_episodes_per_iteration')}, " \
                   f"p = {value(config, 'learner.dagger_p')}"
        out.append(f"| {name} | {paper} | `{ours}` | {why} |")
    return out


def qualitative(docs):
    path = os.path.join(docs, "figures", "qualitative.json")
    if not os.path.exists(path):
        return ["\n(qualitative figure: run scripts/qualitative.py)\n"]
    with open(path) as f:
        q = json.load(f)
    r = q["runs"]
    out = ["\n### Qualitative comparison (the paper's Figure 3)\n",
           f"val_unseen episode {q['episode_id']}, seed {q['seed']} ({q['chosen']}), drawn by "
           "`scripts/qualitative.py`: reference path in blue, the agent's in red, the goal's "
           "success radius as a circle.\n",
           f"> {q['instruction']}\n"]
    for m, label in (("il", "IL baseline"), ("budvln", "BudVLN")):
        e = r[m]
        out.append(f"- {label}: {'success' if e['success'] > 0 else 'failure'}, NE "
                   f"{e['ne']:.2f} m, SPL {100 * e['spl']:.0f}, {e['steps']} steps "
                   f"([video](figures/qualitative_{m}.mp4))")
    out.append("\n![IL baseline (top) and BudVLN (bottom) on the same episode]"
               "(figures/qualitative.png)\n")
    return out


def ablation(root, table):
    """The "What the agents rely on" section from scripts/ablation's runs."""
    got = {}  # (method, blind, split, key) -> {seed: value}
    for name in sorted(os.listdir(root)) if os.path.isdir(root) else []:
        d = os.path.join(root, name)
        if not (name.startswith("ablation-") and finished(d)):
            continue
        method, seed, blind, split = name[len("ablation-"):].rsplit("-", 3)
        for j in read_lines(os.path.join(d, "metrics.jsonl")):
            if j.get("phase") == "eval" and j.get("blind", "none") == blind:
                for key in ("sr", "spl"):
                    got.setdefault((method, blind, split, key), {})[int(seed[1:])] = \
                        j["metrics"][key]
    if not got:
        return []
    out = ["\n### What the agents rely on\n",
           "Each seed's IL and BudVLN checkpoints evaluated as trained, with the instruction "
           "hidden (every word replaced by the unknown token, its length kept) and with vision "
           "hidden (uniform grey frames) by `scripts/ablation` (`budvln eval --set "
           "data.eval_blind=...`). SR / SPL in %, mean ± sd over seeds.\n",
           "| agent | split | as trained | instruction hidden | vision hidden |",
           "|---|---|---|---|---|"]
    mismatches = []
    for method, label in (("il", "IL (pretrained)"), ("budvln", "BudVLN")):
        for split in SPLITS:
            cells = []
            for blind in ("none", "instruction", "vision"):
                sr = list(got.get((method, blind, split, "sr"), {}).values())
                spl = list(got.get((method, blind, split, "spl"), {}).values())
                cells.append(f"{mean_sd(sr, 100.0)} / {mean_sd(spl, 100.0)}")
            out.append(f"| {label} | {split} | " + " | ".join(cells) + " |")
            # The re-evaluation must reproduce the experiment's own table.
            for seed, v in got.get((method, "none", split, "sr"), {}).items():
                ref = table.get((method, split, "sr"), {}).get(seed)
                if ref is not None and abs(ref - v) > 1e-12:
                    mismatches.append(f"{method} seed {seed} {split}: {v} vs {ref}")
    for method, label in (("il", "IL"), ("budvln", "BudVLN")):
        for blind, what in (("instruction", "the instruction"), ("vision", "vision")):
            a = got.get((method, "none", "val_unseen", "sr"), {})
            b = got.get((method, blind, "val_unseen", "sr"), {})
            drops = [100 * (a[k] - b[k]) for k in sorted(a) if k in b]
            if drops:
                out.append(f"\n- {label} without {what}: val_unseen SR "
                           f"{'drops' if statistics.mean(drops) > 0 else 'changes'} by "
                           f"{statistics.mean(drops):.1f} points on average (per seed: "
                           + ", ".join(f"{d:+.1f}" for d in drops) + ").")
    out.append("\n- Re-evaluating the checkpoints as trained " +
               ("reproduces the experiments' own SR on every seed and split."
                if not mismatches else "does NOT reproduce the experiments' SR: " +
                "; ".join(mismatches) + "."))
    return out


def unimodal(root):
    """The table of scripts/unimodal's runs: the IL agent trained seeing
    everything, trained without the instruction and without vision, and the
    first evaluated with either hidden; mean ± sd over seeds."""
    rows = [("il-none", "pretrained", "none", "instruction and vision"),
            ("il-instruction", "pretrained", "instruction", "trained without the instruction"),
            ("il-vision", "pretrained", "vision", "trained without vision"),
            ("hidden-instruction", "blind-instruction", "instruction",
             "trained with both, instruction hidden"),
            ("hidden-vision", "blind-vision", "vision", "trained with both, vision hidden")]
    got = {}  # (row, split, key) -> {seed: value}
    commits = set()
    for name in sorted(os.listdir(root)):
        d = os.path.join(root, name)
        if not os.path.exists(os.path.join(d, "done")):
            continue
        with open(os.path.join(d, "commit")) as f:
            commits.add(f.read().strip()[:7])
        for prefix, tag, blind, _ in rows:
            if not name.startswith(prefix + "-s"):
                continue
            seed = int(name[len(prefix) + 2:].split("-")[0])
            for j in read_lines(os.path.join(d, "metrics.jsonl")):
                if j.get("phase") == "eval" and j.get("tag") == tag and j.get("blind") == blind:
                    for key, _, _ in METRICS:
                        got.setdefault((prefix, j["split"], key), {})[seed] = j["metrics"][key]
    out = ["| agent | split | seeds | " + " | ".join(
        f"{name} {'↑' if up else '↓'}" for _, name, up in METRICS) + " |",
        "|---|---|---|" + "---|" * len(METRICS)]
    for split in SPLITS:
        for prefix, _, _, label in rows:
            cells = []
            for key, _, _ in METRICS:
                v = list(got.get((prefix, split, key), {}).values())
                cells.append(mean_sd(v, 1.0, 2) if key == "ne" else mean_sd(v, 100.0))
            n = len(got.get((prefix, split, "sr"), {}))
            if n:
                out.append(f"| {label} | {split} | {n} | " + " | ".join(cells) + " |")
    out.append(f"\n(runs under {root}, commit(s) {', '.join(sorted(commits)) or 'none'})")
    return "\n".join(out)


PREREGISTRATION = "configs/experiments/r2r/preregistration.md"


def preregistration():
    """The r2r experiment's pre-registration, verbatim from its file, and
    the commit that last changed its folder (the frozen binary's)."""
    with open(PREREGISTRATION) as f:
        text = f.read().rstrip("\n")
    commit = subprocess.run(["git", "log", "-1", "--format=%H", "--",
                             os.path.dirname(PREREGISTRATION)],
                            check=True, capture_output=True, text=True).stdout.strip()
    return ["", text], commit


def quickstart(a):
    """The quickstart comparison's section from its runs under --root."""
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
            seed = int(os.path.basename(d).rsplit("-s", 1)[1])
            for split, j in final_evals(lines, method).items():
                for key, _, _ in METRICS + [("episodes", "", False)]:
                    table.setdefault((method, split, key), {})[seed] = j["metrics"][key]
            c = cost(lines)
            if c:
                for k, v in c.items():
                    if v is not None:
                        costs.setdefault((method, k), {})[seed] = v
    if not any(seeds.values()):
        return ["\n## The quickstart comparison\n",
                f"No quickstart runs are under `{a.root}` yet: scripts/experiments collects them "
                "there. The tables of the previous measurement (runs at commit fdd75b3) are in "
                "this file's history (`git show 9f712c4:docs/results.md`).\n"]
    out = ["\n## The quickstart comparison\n",
           "The small benchmark of the main job (the `quickstart` preset): runs of "
           "`scripts/experiments` with `configs/experiments/*.yaml`, read from `" + a.root +
           "`; commit(s): " + ", ".join(c[:10] for c in sorted(commits) or ["none"]) +
           ". Mean ± standard deviation over the seeds listed; NE in metres, the rest in %.\n"]
    for split in SPLITS:
        out.append(f"\n### {split}\n")
        out.append("| method | seeds | " + " | ".join(
            f"{name} {'↑' if up else '↓'}" for _, name, up in METRICS) + " |")
        out.append("|---|---|" + "---|" * len(METRICS))
        for method, label in ROWS:
            cells = []
            for key, _, _ in METRICS:
                v = list(table.get((method, split, key), {}).values())
                cells.append(mean_sd(v, 1.0, 2) if key == "ne" else mean_sd(v, 100.0))
            out.append(f"| {label} | {len(seeds[method])} | " + " | ".join(cells) + " |")
    out.append("\n### Training cost (fine-tuning only, as the paper's Table 3)\n")
    out.append("Wall time and env steps from the start of fine-tuning to its last update, the "
               "in-phase evaluations' wall time taken out. Busy seconds (from the first update): "
               "the learner's optimizer updates, and the actors' render, env and inference "
               "sections summed over actors (thread wall time; in-phase evaluations "
               "included, the run does not record them apart). Process CPU: the CPU time of the "
               "run's process (in-process actors included) over the fine-tuning phase, "
               "evaluations included.\n")
    out.append("| method | wall time (min) | env steps | learner updates | learner busy (s) | "
               "actors busy (s) | process CPU (s) |")
    out.append("|---|---|---|---|---|---|---|")
    for method, label in ROWS[1:]:
        def c(key, scale=1.0, digits=0):
            return mean_sd(list(costs.get((method, key), {}).values()), scale, digits)
        out.append(f"| {label} | {c('wall', 1 / 60, 1)} | {c('env_steps')} | {c('updates')} | "
                   f"{c('learner_busy')} | {c('actors_busy')} | {c('cpu')} |")
    png = os.path.join(os.path.dirname(a.out), "results_curves.png")
    if curves(a.root, png):
        out.append("\n![SR and SPL on val_unseen against fine-tuning wall time and env steps]"
                   "(results_curves.png)\n")
    else:
        out.append("\n(curves: python3-matplotlib is not installed)\n")
    checked = claims(table, costs)
    out += checked
    out += discussion(checked, costs)
    out += ablation(a.root, table)
    out += hyper_parameters(a.root)
    out += qualitative(os.path.dirname(a.out))
    out += r2r_report.conduct(a.root)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--unimodal", metavar="ROOT",
                    help="print the table of scripts/unimodal's runs under ROOT instead")
    ap.add_argument("--root", default="results/quickstart",
                    help="the quickstart comparison's runs (a results folder or run directory)")
    ap.add_argument("--r2r", default="results/r2r", help="the r2r experiment's results folder")
    ap.add_argument("--exploratory", default="results/r2r_exploratory",
                    help="the r2r exploratory arms' results folder")
    ap.add_argument("--budvln", default="build/release/budvln",
                    help="the binary whose `budvln compare` computes the intervals")
    ap.add_argument("--out", default="docs/results.md")
    a = ap.parse_args()
    if a.unimodal:
        print(unimodal(a.unimodal))
        return
    if not os.access(a.budvln, os.X_OK):
        sys.exit(f"results: {a.budvln} is not built (scripts/build release budvln)")
    prereg, prereg_commit = preregistration()
    out = ["# Results: does BudVLN fine-tuning help?\n",
           "Two experiments, each compared the way the paper's Tables 1-3 are: the "
           "pre-registered r2r experiment (the main one: 10,819 training episodes in 61 houses, "
           "every arm from the same IL checkpoint per seed) and the quickstart comparison (the "
           "main job's small benchmark). Written by `scripts/results.py` from the committed "
           "results folders (`results/r2r/`, `results/r2r_exploratory/`, `results/quickstart/`), so every number here "
           "regenerates from the repository.\n"]
    out += prereg
    out += r2r_report.section(a.r2r, a.budvln, os.path.dirname(a.out), prereg_commit)
    out += r2r_exploratory_report.section(a.r2r, a.exploratory, a.budvln)
    out += quickstart(a)
    with open(a.out, "w") as f:
        f.write("\n".join(out) + "\n")
    print(f"results: wrote {a.out}")


if __name__ == "__main__":
    main()
