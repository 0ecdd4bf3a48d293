"""The r2r section of docs/results.md: the pre-registered experiment
(configs/experiments/r2r/preregistration.md) reported from what its runs
committed under results/r2r/ (per-episode evaluations, metrics.jsonl, merged
config, commit and version of each run, gzipped), so it regenerates from the
repository alone.

Every interval and paired difference comes from `budvln compare --json`
(the path-clustered bootstrap of env/confidence.h), pooled over the seeds
whose six runs all finished, with a reference path being a (split,
trajectory_id) that brings its episodes of every seed; costs and routing
statistics come from the runs' metrics.jsonl. Every sentence of the
discussion is assembled from those numbers.
"""
import gzip
import json
import os
import shutil
import statistics
import subprocess
import tempfile

ARMS = [("il_continued", "IL-continued"), ("dagger", "DAgger"), ("rect_only", "Rect only"),
        ("grpo_only", "GRPO only"), ("budvln", "BudVLN")]
METHODS = [("il", "IL (start)")] + ARMS
LABEL = dict(METHODS)
UNSEEN = ("val_unseen", "test")  # the pooled unseen episodes of the primary comparison
GROUPS = [("val_seen", ("val_seen",)), ("val_unseen", ("val_unseen",)), ("test", ("test",)),
          ("unseen (val_unseen + test)", UNSEEN)]
TABLE = [("ne", "NE", "↓", False), ("os", "OS", "↑", True), ("sr", "SR", "↑", True),
         ("spl", "SPL", "↑", True), ("ndtw", "nDTW", "↑", True)]
RESAMPLES = 10000  # as pre-registered
TARGET = 2.0  # SR points: the pre-registered size of a gain
TRIGGERS = ("off_track", "premature_stop", "forced_stop", "stall")


def read_jsonl_gz(path):
    with gzip.open(path, "rt") as f:
        return [json.loads(line) for line in f if line.strip()]


class Run:
    """One run's committed files: results/r2r/<method>-s<seed>/."""

    def __init__(self, directory):
        self.dir = directory
        name = os.path.basename(directory)
        self.method, seed = name.rsplit("-s", 1)
        self.seed = int(seed)
        with open(os.path.join(directory, "commit")) as f:
            self.commit = f.read().strip()
        with open(os.path.join(directory, "version")) as f:
            self.version = f.read().strip()
        self.lines = read_jsonl_gz(os.path.join(directory, "metrics.jsonl.gz"))
        # Evaluation tags in the order they ran; the last is the run's end.
        self.tags = []
        for j in self.lines:
            if j.get("phase") == "eval" and j["tag"] not in self.tags:
                self.tags.append(j["tag"])
        self.final = self.tags[-1]

    def evaluation(self, tag, split):
        return os.path.join(self.dir, f"eval_{tag}_{split}.jsonl.gz")

    def finetune(self):
        return [j for j in self.lines if j.get("phase") == "finetune"]


def config_value(run, dotted):
    """A key of a run's merged config (config.yaml.gz), e.g. "model.init_seed"."""
    import yaml
    with gzip.open(os.path.join(run.dir, "config.yaml.gz"), "rt") as f:
        value = yaml.safe_load(f)
    for part in dotted.split("."):
        value = value[part]
    return value


def load_runs(results):
    runs = {}
    for name in sorted(os.listdir(results)):
        d = os.path.join(results, name)
        if os.path.isdir(d) and os.path.exists(os.path.join(d, "metrics.jsonl.gz")):
            r = Run(d)
            runs[(r.method, r.seed)] = r
    return runs


class Comparer:
    """`budvln compare --json` over gzipped evaluation files, decompressed
    once into a temporary directory; results cached by their arguments."""

    def __init__(self, budvln):
        self.budvln = budvln
        self.tmp = tempfile.mkdtemp(prefix="budvln-results-")
        self.plain = {}
        self.cache = {}

    def close(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def _file(self, gz):
        if gz not in self.plain:
            out = os.path.join(self.tmp, f"{len(self.plain)}.jsonl")
            with gzip.open(gz, "rb") as src, open(out, "wb") as dst:
                shutil.copyfileobj(src, dst)
            self.plain[gz] = out
        return self.plain[gz]

    def compare(self, pairs):
        """pairs: [(a file, b file, stratum)] -> the command's JSON."""
        key = tuple(pairs)
        if key not in self.cache:
            files = [f for a, b, _ in pairs for f in (self._file(a), self._file(b))]
            cmd = [self.budvln, "compare", "--json", "--resamples", str(RESAMPLES),
                   "--strata", ",".join(s for _, _, s in pairs)] + files
            out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
            self.cache[key] = json.loads(out)
        return self.cache[key]


class Experiment:
    """The runs of the seeds whose six runs all finished, and the
    comparisons between their evaluations."""

    def __init__(self, results, budvln):
        self.all_runs = load_runs(results)
        seeds = sorted({s for _, s in self.all_runs})
        self.seeds = [s for s in seeds if all((m, s) in self.all_runs for m, _ in METHODS)]
        self.partial = [s for s in seeds if s not in self.seeds]
        self.runs = {k: r for k, r in self.all_runs.items() if k[1] in self.seeds}
        self.comparer = Comparer(budvln)

    def run(self, method, seed):
        return self.runs[(method, seed)]

    def end(self, method, seed, split, tag=None):
        """The evaluation file of a method's end (IL: its final checkpoint,
        which starts every arm), or of one of its tags."""
        r = self.run(method, seed)
        return r.evaluation(tag or r.final, split)

    def compare(self, a, b, splits, seeds=None, a_tag=None, b_tag=None):
        """b - a pooled over seeds and splits (a, b: methods)."""
        pairs = [(self.end(a, s, split, a_tag), self.end(b, s, split, b_tag), split)
                 for s in (seeds or self.seeds) for split in splits]
        return self.comparer.compare(pairs)


def pct(x, digits=1):
    return f"{100 * x:.{digits}f}"


def cell(v, percent):
    """'mean [low, high]' of a summary metric."""
    if v["mean"] is None:
        return "inf"
    k, d = (100, 1) if percent else (1, 2)
    return f"{k * v['mean']:.{d}f} [{k * v['low']:.{d}f}, {k * v['high']:.{d}f}]"


def diff_cell(v, percent):
    if v["mean"] is None:
        return "not finite"
    k, d = (100, 1) if percent else (1, 2)
    return f"{k * v['mean']:+.{d}f} [{k * v['low']:+.{d}f}, {k * v['high']:+.{d}f}]"


def mean_sd(values, digits=0):
    if not values:
        return "-"
    m = statistics.mean(values)
    if len(values) == 1:
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} ± {statistics.stdev(values):.{digits}f}"


def verdict(d):
    """The pre-registered reading of a difference in SR or SPL points."""
    lo, hi, m = 100 * d["low"], 100 * d["high"], 100 * d["mean"]
    if lo > 0:
        return "a gain" if m >= TARGET else "a gain smaller than the target"
    if hi < 0:
        return "a loss"
    return "a null result"


# ---- costs and routing, from metrics.jsonl ----------------------------------

def cost(run):
    """Fine-tuning cost of a run with its evaluations taken out, and the
    same figures at each of its evaluation points. An evaluation's cost is
    the difference between its line and the line before it (the three
    splits of a point follow each other)."""
    lines = run.lines
    start = max(i for i, j in enumerate(lines) if j.get("tag") == "pretrained")
    base = lines[start]
    out_cpu = out_wall = 0.0  # taken by the in-phase evaluations so far
    points = {}  # tag -> (cpu, wall, env steps) of fine-tuning before it
    last_ft = None
    for i in range(start + 1, len(lines)):
        j, prev = lines[i], lines[i - 1]
        if j.get("phase") == "eval":
            if j["tag"] not in points:
                points[j["tag"]] = (prev["cpu_seconds"] - base["cpu_seconds"] - out_cpu,
                                    prev["wall_seconds"] - base["wall_seconds"] - out_wall,
                                    prev["env_steps"] - base["env_steps"])
            out_cpu += j["cpu_seconds"] - prev["cpu_seconds"]
            out_wall += j["wall_seconds"] - prev["wall_seconds"]
        elif j.get("phase") == "finetune":
            last_ft = j
    ft = run.finetune()
    # The learner's clock starts with fine-tuning; the actors' counts from
    # the process start, so they include the 0% and in-phase evaluations
    # (every arm evaluates the same episodes as often) and DAgger's
    # collection before its first update.
    return {
        "cpu": points[run.final][0], "wall": points[run.final][1],
        "env_steps": points[run.final][2], "updates": len(ft),
        "learner_busy": last_ft["learner_seconds"],
        "actors_busy": sum(last_ft["actors"]["seconds"][k] for k in ("render", "env", "inference")),
        "points": points}


def routing(run):
    """The routing statistics of a fine-tuning run (None for the arms that
    route nothing): probe outcomes, groups, rectifications by trigger, the
    mean oracle continuation and |advantage|, and the probe's success rate
    in each quarter of fine-tuning."""
    ft = run.finetune()
    probes = [sum(j.get("triggers", {}).values()) for j in ft]
    if sum(probes) == 0:
        return None
    succeeded = [j.get("triggers", {}).get("stop", 0) for j in ft]
    groups = sum(j["routes"]["groups"] for j in ft)  # groups with an advantage
    degenerate = sum(j["routes"]["degenerate_groups"] for j in ft)
    rects = [j["routes"]["rectifications"] for j in ft]
    quarters = []
    for q in range(4):
        lo, hi = q * len(ft) // 4, (q + 1) * len(ft) // 4
        quarters.append(sum(succeeded[lo:hi]) / max(1, sum(probes[lo:hi])))
    return {
        "probes": sum(probes), "succeeded": sum(succeeded), "quarters": quarters,
        "groups": groups + degenerate, "degenerate": degenerate, "rectifications": sum(rects),
        "triggers": {t: sum(j.get("triggers", {}).get(t, 0) for j in ft) for t in TRIGGERS},
        "continuation": sum(j["rect_continuation_steps"] * n for j, n in zip(ft, rects)) /
        max(1, sum(rects)),
        "advantage": sum(j["advantage_abs_mean"] * j["routes"]["groups"] for j in ft) /
        max(1, groups)}


# ---- sections ----------------------------------------------------------------

def status(x, prereg_commit):
    commits = sorted({r.commit for r in x.all_runs.values()})
    out = []
    seeds = ", ".join(map(str, x.seeds)) or "none"
    if len(x.seeds) < 2:
        out.append(f"**Incomplete.** The pre-registration needs at least 2 seeds whose six runs "
                   f"all finished; {len(x.seeds)} {'has' if len(x.seeds) == 1 else 'have'} (seeds: {seeds}). What follows reports "
                   "them without a verdict.\n")
    elif len(x.seeds) < 3:
        out.append(f"**Interim report: seeds {seeds} of the pre-registered 1, 2 and 3.** Seed 3 "
                   "has not run yet; every number below changes when it has.\n")
    else:
        out.append(f"All pre-registered runs have finished (seeds {seeds}).\n")
    if x.partial:
        out.append("Runs of seeds not yet complete, left out of every number: " + ", ".join(
            f"{m}-s{s}" for (m, s) in sorted(x.all_runs) if s in x.partial) + ".\n")
    frozen = ("every run used the binary of the pre-registration commit"
              if commits == [prereg_commit] else
              "the runs used binaries of " + ", ".join(c[:10] for c in commits) +
              f" (the pre-registration commit is {prereg_commit[:10]})")
    # What a seed changes: run.seed drives task order, sampling and the
    # actors' streams; the initial weights come from model.init_seed.
    init = sorted({config_value(x.run("il", s), "model.init_seed") for s in x.seeds})
    if len(init) == 1 and len(x.seeds) > 1:
        out.append(f"What the seeds vary: `run.seed` (the order of training instructions, "
                   f"sampling and every actor's random stream); the IL start's initial weights "
                   f"are the same for every seed (`model.init_seed` {init[0]}, which `run.seed` "
                   "does not change), so the spread over seeds understates what a new "
                   "initialisation would add.\n")
    versions = sorted({r.version for r in x.all_runs.values()})
    out.append(f"Commit: {frozen} (`{prereg_commit[:10]}`, {'; '.join(versions)}); each run's "
               "`commit` and `version` are in `results/r2r/<run>/`. Intervals: 95%, paired "
               f"where they are differences, from {RESAMPLES:,} bootstrap resamples of reference "
               "paths by `budvln compare` (a path brings its episodes of every seed).\n")
    return out


def start_check(x):
    """Every arm's 0% evaluation is of its seed's IL checkpoint: it must
    equal the IL run's own final evaluation, episode by episode."""
    bad = []
    for (m, s), r in sorted(x.runs.items()):
        if m == "il":
            continue
        for split in ("val_seen",) + UNSEEN:
            own = {j["episode_id"]: j for j in read_jsonl_gz(r.evaluation("pretrained", split))}
            il = {j["episode_id"]: j for j in read_jsonl_gz(x.end("il", s, split))}
            if own != il:
                bad.append(f"{m}-s{s} {split}")
    if bad:
        return ["The 0% evaluations of " + ", ".join(bad) + " do NOT equal their IL run's final "
                "evaluation: these arms did not start from the checkpoint the table reports.\n"]
    return [f"Every arm's 0% evaluation equals its seed's IL evaluation on all "
            f"{len(x.runs) - len(x.seeds)} arm runs and every episode: all arms of a seed start "
            "from the same checkpoint.\n"]


def il_curve(x):
    """The IL start's val_seen curve, and whether it had stopped improving
    (SR at 4,000 and 4,800 updates within each other's intervals)."""
    out = ["\n### The IL start\n",
           "val_seen SR (%) of each seed's IL pretraining at its evaluations, with the 95% "
           "interval the run logged (2,000 resamples of paths).\n"]
    tags = [t for t in x.run("il", x.seeds[0]).tags]
    names = [t.replace("pretrain-", "") if t != "pretrained" else "final" for t in tags]
    out += ["| seed | " + " | ".join(names) + " | plateau |", "|---|" + "---|" * (len(tags) + 1)]
    plateaued = []
    for s in x.seeds:
        ev = {j["tag"]: j for j in x.run("il", s).lines
              if j.get("phase") == "eval" and j["split"] == "val_seen"}
        cells = [f"{pct(ev[t]['metrics']['sr'])} [{pct(ev[t]['ci95']['sr'][0])}, "
                 f"{pct(ev[t]['ci95']['sr'][1])}]" for t in tags]
        a, b = ev[tags[-2]], ev[tags[-1]]
        within = (b["ci95"]["sr"][0] <= a["metrics"]["sr"] <= b["ci95"]["sr"][1] and
                  a["ci95"]["sr"][0] <= b["metrics"]["sr"] <= a["ci95"]["sr"][1])
        plateaued.append(within)
        out.append(f"| {s} | " + " | ".join(cells) + f" | {'yes' if within else 'no'} |")
    n = sum(plateaued)
    out.append(f"\nOn {n} of {len(x.seeds)} seeds the SR at {names[-2]} updates and at the end "
               "lie within each other's intervals" +
               (", so pretraining had stopped improving measurably." if n == len(x.seeds) else
                "; on the others the two differ by more than their intervals allow: pretraining "
                "had not settled when the arms started.") + "\n")
    return out


def main_table(x):
    out = ["\n### Final evaluations (the paper's Table 1 layout)\n",
           "Each method's end (IL: the start of every arm) on every episode of each split, "
           f"pooled over seeds {', '.join(map(str, x.seeds))}: mean [95% interval]. NE in m, "
           "the rest in %.\n"]
    for title, splits in GROUPS:
        first = x.compare("il", "il", splits)
        out.append(f"\n**{title}** ({first['a']['episodes'] // len(x.seeds):,} episodes on "
                   f"{first['a']['paths']:,} paths per seed)\n")
        out.append("| method | " + " | ".join(f"{n} {u}" for _, n, u, _ in TABLE) + " |")
        out.append("|---|" + "---|" * len(TABLE))
        for m, label in METHODS:
            side = first["a"] if m == "il" else x.compare("il", m, splits)["b"]
            out.append(f"| {label} | " + " | ".join(cell(side["metrics"][k], p)
                                                   for k, _, _, p in TABLE) + " |")
    return out


def primary(x):
    """The pre-registered primary comparison and its reading."""
    c = x.compare("il_continued", "budvln", UNSEEN)
    d = c["difference"]
    out = ["\n### Primary comparison: BudVLN − IL-continued on the unseen episodes\n",
           f"Pooled over val_unseen and test and seeds {', '.join(map(str, x.seeds))}: "
           f"{d['episodes']:,} paired episodes on {d['paths']:,} paths.\n",
           "| | SR (points) | p | reading | SPL (points) | p | reading |", "|---|---|---|---|---|---|---|"]
    sr, spl = d["metrics"]["sr"], d["metrics"]["spl"]
    out.append(f"| pooled | {diff_cell(sr, True)} | {sr['p']:.3f} | {verdict(sr)} | "
               f"{diff_cell(spl, True)} | {spl['p']:.3f} | {verdict(spl)} |")
    per_seed = []
    for s in x.seeds:
        e = x.compare("il_continued", "budvln", UNSEEN, seeds=[s])["difference"]["metrics"]
        per_seed.append(e["sr"]["mean"])
        out.append(f"| seed {s} | {diff_cell(e['sr'], True)} | {e['sr']['p']:.3f} | "
                   f"{verdict(e['sr'])} | {diff_cell(e['spl'], True)} | {e['spl']['p']:.3f} | "
                   f"{verdict(e['spl'])} |")
    return out, sr, spl, per_seed


def differences(x):
    out = ["\n### Paired differences\n",
           "Each arm minus its seed's IL start and minus IL-continued, paired by episode, "
           "pooled over seeds: points, mean [95% interval] (descriptive: the intervals are not "
           "adjusted for the number of comparisons).\n"]
    for title, splits in (("unseen (val_unseen + test)", UNSEEN), ("val_seen", ("val_seen",))):
        out.append(f"\n**{title}**\n")
        out.append("| arm | vs | SR | SPL | nDTW |")
        out.append("|---|---|---|---|---|")
        for m, label in ARMS:
            for ref in ("il", "il_continued"):
                if m == ref:
                    continue
                d = x.compare(ref, m, splits)["difference"]["metrics"]
                out.append(f"| {label} | {LABEL[ref]} | {diff_cell(d['sr'], True)} | "
                           f"{diff_cell(d['spl'], True)} | {diff_cell(d['ndtw'], True)} |")
    out.append("\n**Routing against either route alone** (BudVLN minus the arm, unseen)\n")
    out.append("| BudVLN − | SR | SPL | nDTW |")
    out.append("|---|---|---|---|")
    for m in ("rect_only", "grpo_only", "dagger"):
        d = x.compare(m, "budvln", UNSEEN)["difference"]["metrics"]
        out.append(f"| {LABEL[m]} | {diff_cell(d['sr'], True)} | {diff_cell(d['spl'], True)} | "
                   f"{diff_cell(d['ndtw'], True)} |")
    return out


def cost_table(x, costs):
    out = ["\n### Cost of fine-tuning\n",
           "Per arm, mean ± sd over seeds, from the start of fine-tuning to its last update with "
           "the in-phase evaluations taken out (each evaluation's cost is its metrics line minus "
           "the line before it). Process CPU: the run's process, in-process actors included. "
           "Busy: the learner's optimizer updates; the actors' render, env and inference "
           "sections summed over actors from the process start to the last update (so with the "
           "0% and in-phase evaluations, the same episodes for every arm). To reach final SR: the process "
           "CPU-seconds at the first evaluation point (25, 50, 75, 100%) whose unseen SR is at "
           "least the final one.\n",
           "| arm | wall (min) | process CPU (s) | env steps | updates | learner busy (s) | "
           "actors busy (s) | CPU s to reach final SR |", "|---|---|---|---|---|---|---|---|"]
    for m, label in ARMS:
        cs = [costs[(m, s)] for s in x.seeds]
        reach = [reach_cpu(x, m, s, costs[(m, s)]) for s in x.seeds]
        out.append(f"| {label} | {mean_sd([c['wall'] / 60 for c in cs], 1)} | "
                   f"{mean_sd([c['cpu'] for c in cs])} | {mean_sd([c['env_steps'] for c in cs])} | "
                   f"{mean_sd([c['updates'] for c in cs])} | "
                   f"{mean_sd([c['learner_busy'] for c in cs])} | "
                   f"{mean_sd([c['actors_busy'] for c in cs])} | {mean_sd(reach)} |")
    return out


def unseen_sr(run, tag):
    """Plain unseen SR of one evaluation (val_unseen and test episodes)."""
    v = [j["success"] for split in UNSEEN for j in read_jsonl_gz(run.evaluation(tag, split))]
    return sum(v) / len(v)


def reach_cpu(x, m, s, c):
    r = x.run(m, s)
    points = [t for t in r.tags if t != "pretrained"]
    final = unseen_sr(r, r.final)
    first = next(t for t in points if unseen_sr(r, t) >= final)
    return c["points"][first][0]


def routing_table(x, routes):
    out = ["\n### Routing statistics\n",
           "Over each arm's fine-tuning, summed over seeds (probe success per quarter: mean over "
           "seeds). A probe is the greedy rollout of one training instruction; its success here "
           "is its ending at the agent's own STOP with no trigger firing (the probes BudVLN "
           "sends to GRPO; the others are rectified in BudVLN and Rect only). Degenerate: a group whose "
           "members all earned the same reward (no advantage). Continuation: oracle actions "
           "after the rollback point. |A|: mean absolute group advantage.\n",
           "| arm | probes | probe success by quarter (%) | groups | degenerate | "
           "rectifications | off-track / premature stop / forced stop / stall | continuation "
           "(actions) | mean abs advantage |", "|---|---|---|---|---|---|---|---|---|"]
    for m, label in ARMS:
        rs = [routes[(m, s)] for s in x.seeds]
        if rs[0] is None:
            out.append(f"| {label} | - | - | - | - | - | - | - | - |")
            continue
        tot = {k: sum(r[k] for r in rs) for k in ("probes", "groups", "degenerate",
                                                  "rectifications")}
        q = " / ".join(pct(statistics.mean(r["quarters"][i] for r in rs), 0) for i in range(4))
        trig = " / ".join(f"{sum(r['triggers'][t] for r in rs):,}" for t in TRIGGERS)
        deg = (f"{tot['degenerate']:,} ({pct(tot['degenerate'] / tot['groups'])}%)"
               if tot["groups"] else "-")
        cont = (f"{statistics.mean(r['continuation'] for r in rs):.1f}"
                if tot["rectifications"] else "-")
        adv = f"{statistics.mean(r['advantage'] for r in rs):.3f}" if tot["groups"] else "-"
        out.append(f"| {label} | {tot['probes']:,} | {q} | {tot['groups']:,} | {deg} | "
                   f"{tot['rectifications']:,} | {trig} | {cont} | {adv} |")
    return out


def curves(x, costs, out_png):
    """SR and SPL on the unseen episodes against fine-tuning CPU-seconds and
    env steps: per arm the pooled value at each evaluation point with its
    interval, x the mean over seeds."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    for i, (m, label) in enumerate(ARMS):
        tags = [t for t in x.run(m, x.seeds[0]).tags]
        xs_cpu, xs_steps, ys = [], [], []
        for t in tags:
            if t == "pretrained":
                xs_cpu.append(0.0)
                xs_steps.append(0.0)
            else:
                xs_cpu.append(statistics.mean(costs[(m, s)]["points"][t][0] for s in x.seeds))
                xs_steps.append(statistics.mean(costs[(m, s)]["points"][t][2] for s in x.seeds))
            ys.append(x.compare("il", m, UNSEEN, b_tag=t)["b"]["metrics"])
        for row, key in enumerate(("sr", "spl")):
            y = [100 * v[key]["mean"] for v in ys]
            lo = [100 * v[key]["low"] for v in ys]
            hi = [100 * v[key]["high"] for v in ys]
            for col, xs in enumerate((xs_cpu, xs_steps)):
                ax = axes[row][col]
                ax.plot(xs, y, marker="o", color=f"C{i}", label=label)
                ax.fill_between(xs, lo, hi, color=f"C{i}", alpha=0.12)
    for row, key in enumerate(("SR", "SPL")):
        axes[row][0].set_xlabel("fine-tuning process CPU-seconds (evaluations out)")
        axes[row][1].set_xlabel("fine-tuning env steps")
        for col in range(2):
            axes[row][col].set_ylabel(f"unseen {key} (%), 95% interval")
            axes[row][col].grid(alpha=0.3)
    axes[0][1].legend(fontsize=8)
    fig.suptitle(f"r2r: val_unseen + test, seeds {', '.join(map(str, x.seeds))}")
    fig.tight_layout()
    fig.savefig(out_png, dpi=100)
    plt.close(fig)
    return True


def discussion(x, sr, spl, per_seed, costs, routes):
    """Sentences assembled from the numbers above: the hypotheses' readings
    and, when BudVLN does not beat IL-continued, what the routing says."""
    out = ["\n### Discussion\n"]
    seeds = len(x.seeds)
    positive = sum(1 for v in per_seed if v > 0)
    h1 = verdict(sr)
    consistent = ("consistent over seeds (every seed's difference is above 0)"
                  if positive == seeds else f"not consistent over seeds ({positive} of {seeds} "
                  "seeds above 0)")
    out.append(f"- **H1** (BudVLN above IL-continued on unseen houses): SR "
               f"{diff_cell(sr, True)} points is **{h1}**" +
               (f", {consistent}" if h1.startswith("a gain") else "") +
               f"; SPL {diff_cell(spl, True)} is {verdict(spl)}.")
    dag = x.compare("dagger", "budvln", UNSEEN)["difference"]["metrics"]["sr"]
    ratio = statistics.mean(costs[("budvln", s)]["cpu"] for s in x.seeds) / statistics.mean(
        costs[("dagger", s)]["cpu"] for s in x.seeds)
    reaches = dag["high"] >= 0
    out.append(f"- **H2** (BudVLN reaches DAgger's SR at <= 25% of its CPU-seconds): BudVLN − "
               f"DAgger SR is {diff_cell(dag, True)} points, whose interval "
               f"{'reaches' if reaches else 'lies below'} 0, at {100 * ratio:.0f}% of DAgger's "
               f"process CPU-seconds: H2 {'holds' if reaches and ratio <= 0.25 else 'does not hold'}"
               + ("" if reaches and ratio <= 0.25 else " (" + "; ".join(
                   (["BudVLN's SR is below DAgger's"] if not reaches else []) +
                   ([f"BudVLN costs {ratio:.2f}x DAgger, above 0.25x"] if ratio > 0.25 else []))
                   + ")") + ".")
    b = [routes[("budvln", s)] for s in x.seeds]
    groups = sum(r["groups"] for r in b)
    deg = sum(r["degenerate"] for r in b) / groups if groups else float("nan")
    out.append(f"- **H3** (at most 50% degenerate groups in BudVLN): {pct(deg)}% of its {groups:,} "
               f"groups were degenerate: H3 {'holds' if deg <= 0.5 else 'does not hold'}.")
    if seeds < 3:
        out.append(f"- These readings are interim: {seeds} of the 3 pre-registered seeds have run, "
                   "and the pre-registered analysis is of all three.")
    if h1 == "a gain":
        return out
    # Diagnosis from the routing statistics, as pre-registered.
    probes = sum(r["probes"] for r in b)
    rect = sum(r["rectifications"] for r in b)
    q0 = statistics.mean(r["quarters"][0] for r in b)
    q3 = statistics.mean(r["quarters"][3] for r in b)
    out.append(f"\nWhy BudVLN does not beat IL-continued by the target, from the routing "
               f"statistics and the arms that take one route each:")
    out.append(f"- Both routes were used: of {probes:,} probes, {pct(1 - rect / probes, 0)}% went "
               f"to GRPO and {pct(rect / probes, 0)}% to rectification, and the probe's success "
               f"on training instructions went from {pct(q0, 0)}% in the first quarter of "
               f"fine-tuning to {pct(q3, 0)}% in the last" +
               (": training performance rose." if q3 > q0 else
                ": training performance did not rise.") +
               (" Degenerate groups were rare, so GRPO had an advantage to follow on most "
                "groups." if deg <= 0.1 else ""))
    for m in ("rect_only", "grpo_only"):
        d = x.compare(m, "budvln", UNSEEN)["difference"]["metrics"]["sr"]
        v = x.compare("il_continued", m, UNSEEN)["difference"]["metrics"]["sr"]
        out.append(f"- {LABEL[m]} − IL-continued is {diff_cell(v, True)} SR points "
                   f"({verdict(v)}), and BudVLN − {LABEL[m]} is {diff_cell(d, True)} "
                   f"({verdict(d)}): routing between both routes "
                   + ("adds to this route alone." if d["low"] > 0 else
                      "does not measurably add to this route alone." if d["high"] >= 0 else
                      "does worse than this route alone."))
    il = x.compare("il", "il_continued", UNSEEN)["difference"]["metrics"]["sr"]
    ilb = x.compare("il", "budvln", UNSEEN)["difference"]["metrics"]["sr"]
    out.append(f"- Against the IL start, IL-continued moves SR by {diff_cell(il, True)} points "
               f"({verdict(il)}) and BudVLN by {diff_cell(ilb, True)} ({verdict(ilb)})" +
               (": BudVLN's gain over the start is about what more imitation gives."
                if il["low"] <= ilb["mean"] <= il["high"] else
                ": BudVLN moves the start more than more imitation does, but not by the "
                "pre-registered margin over it." if ilb["mean"] > il["mean"] else
                ": BudVLN moves the start less than more imitation does."))
    return out


def conduct(results):
    """results/r2r/conduct.md: facts about how the runs were made that their
    files do not record (interruptions, resumptions), verbatim."""
    path = os.path.join(results, "conduct.md")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return ["\n### How the runs were made\n", f.read().rstrip("\n")]


def section(results, budvln, docs, prereg_commit):
    """The r2r section as a list of markdown lines (figure beside `docs`)."""
    x = Experiment(results, budvln)
    out = ["\n## The r2r experiment: results\n"]
    try:
        out += status(x, prereg_commit)
        if not x.seeds:
            return out
        costs = {(m, s): cost(x.run(m, s)) for m, _ in ARMS for s in x.seeds}
        routes = {(m, s): routing(x.run(m, s)) for m, _ in ARMS for s in x.seeds}
        out += start_check(x)
        prim, sr, spl, per_seed = primary(x)
        out += prim
        out += main_table(x)
        out += differences(x)
        out += cost_table(x, costs)
        if curves(x, costs, os.path.join(docs, "results_r2r_curves.png")):
            out.append("\n![SR and SPL on the unseen episodes against fine-tuning CPU-seconds and "
                       "env steps](results_r2r_curves.png)\n")
        else:
            out.append("\n(curves: python3-matplotlib is not installed)\n")
        out += routing_table(x, routes)
        out += il_curve(x)
        if len(x.seeds) >= 2:
            out += discussion(x, sr, spl, per_seed, costs, routes)
        else:
            out.append("\n(No discussion: fewer than 2 complete seeds.)\n")
        out += conduct(results)
    finally:
        x.comparer.close()
    return out
