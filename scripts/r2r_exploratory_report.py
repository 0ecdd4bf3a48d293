"""The exploratory section of docs/results.md: arms run after the
pre-registered r2r result (configs/experiments/r2r_exploratory/
preregistration.md), from what their runs committed under
results/r2r_exploratory/. Each arm is compared, paired by episode with the
same path-clustered bootstrap, with the pre-registered IL-continued and
BudVLN arms of the same seeds (results/r2r/), and never replaces them.
Every sentence of the discussion is assembled from the numbers.
"""
import os
import statistics

import r2r_report as r2r

PREREGISTRATION = "configs/experiments/r2r_exploratory/preregistration.md"
ARMS = [("budvln_public_rect", "E1: BudVLN, the public code's rectification weights")]
SHORT = {"budvln_public_rect": "E1"}


def comparison_rows(x, a, b, seeds):
    """Markdown rows of b - a on the unseen episodes: pooled, then per seed."""
    rows = []
    pooled = x.compare(a, b, r2r.UNSEEN, seeds=seeds)["difference"]["metrics"]
    for name, d in [("pooled", pooled)] + [
            (f"seed {s}", x.compare(a, b, r2r.UNSEEN, seeds=[s])["difference"]["metrics"])
            for s in seeds]:
        rows.append(f"| {name} | {r2r.diff_cell(d['sr'], True)} | {d['sr']['p']:.3f} | "
                    f"{r2r.verdict(d['sr'])} | {r2r.diff_cell(d['spl'], True)} | "
                    f"{d['spl']['p']:.3f} | {r2r.verdict(d['spl'])} |")
    return rows, pooled


def arm_section(x, arm, label, seeds):
    short = SHORT[arm]
    out = [f"\n### {label}\n",
           f"Seeds {', '.join(map(str, seeds))}; every number is paired by episode with the "
           "pre-registered arms of the same seeds, on the pooled unseen episodes (val_unseen and "
           "test), points, mean [95% interval].\n"]
    header = ["| | SR (points) | p | reading | SPL (points) | p | reading |",
              "|---|---|---|---|---|---|---|"]
    vs_ilc, d_ilc = comparison_rows(x, "il_continued", arm, seeds)
    out += [f"\n**{short} − IL-continued** (read with the pre-registration's words; "
            "exploratory)\n"] + header + vs_ilc
    vs_bud, d_bud = comparison_rows(x, "budvln", arm, seeds)
    out += [f"\n**{short} − BudVLN** (does the weighting matter)\n"] + header + vs_bud

    out += ["\n**Final evaluations**, unseen episodes, pooled over those seeds: mean [95% "
            "interval]. NE in m, the rest in %.\n",
            "| method | " + " | ".join(f"{n} {u}" for _, n, u, _ in r2r.TABLE) + " |",
            "|---|" + "---|" * len(r2r.TABLE)]
    for m, name in (("il", "IL (start)"), ("il_continued", "IL-continued"),
                    ("budvln", "BudVLN"), (arm, short)):
        side = x.compare("il", m, r2r.UNSEEN, seeds=seeds)["b"]
        out.append(f"| {name} | " + " | ".join(r2r.cell(side["metrics"][k], p)
                                              for k, _, _, p in r2r.TABLE) + " |")

    routes = {m: [r2r.routing(x.run(m, s)) for s in seeds] for m in ("budvln", arm)}
    costs = {m: [r2r.cost(x.run(m, s)) for s in seeds] for m in ("budvln", arm)}
    out += ["\n**Routing and cost** over fine-tuning (as in the tables above; routing summed "
            "over seeds, cost mean ± sd)\n",
            "| arm | probe success by quarter (%) | groups | degenerate | rectifications | "
            "continuation (actions) | process CPU (s) | wall (min) |",
            "|---|---|---|---|---|---|---|---|"]
    for m, name in (("budvln", "BudVLN"), (arm, short)):
        rs, cs = routes[m], costs[m]
        q = " / ".join(r2r.pct(statistics.mean(r["quarters"][i] for r in rs), 0)
                       for i in range(4))
        groups = sum(r["groups"] for r in rs)
        degenerate = sum(r["degenerate"] for r in rs)
        out.append(f"| {name} | {q} | {groups:,} | {degenerate:,} "
                   f"({r2r.pct(degenerate / max(1, groups))}%) | "
                   f"{sum(r['rectifications'] for r in rs):,} | "
                   f"{statistics.mean(r['continuation'] for r in rs):.1f} | "
                   f"{r2r.mean_sd([c['cpu'] for c in cs])} | "
                   f"{r2r.mean_sd([c['wall'] / 60 for c in cs], 1)} |")

    # The discussion, from the numbers above.
    sr, spl = d_ilc["sr"], d_ilc["spl"]
    above = sum(1 for s in seeds if x.compare("il_continued", arm, r2r.UNSEEN, seeds=[s])
                ["difference"]["metrics"]["sr"]["mean"] > 0)
    q_arm = [statistics.mean(r["quarters"][i] for r in routes[arm]) for i in (0, 3)]
    q_bud = [statistics.mean(r["quarters"][i] for r in routes["budvln"]) for i in (0, 3)]
    cpu_ratio = (statistics.mean(c["cpu"] for c in costs[arm]) /
                 statistics.mean(c["cpu"] for c in costs["budvln"]))
    out += ["\n**Reading** (exploratory: chosen after the pre-registered result, so no "
            "interval here tests a hypothesis):\n",
            f"- {short} − IL-continued: SR {r2r.diff_cell(sr, True)} points is "
            f"{r2r.verdict(sr)} by the pre-registration's rule ({above} of {len(seeds)} seeds "
            f"above 0); SPL {r2r.diff_cell(spl, True)} is {r2r.verdict(spl)}.",
            f"- {short} − BudVLN: SR {r2r.diff_cell(d_bud['sr'], True)} points "
            f"({r2r.verdict(d_bud['sr'])}), SPL {r2r.diff_cell(d_bud['spl'], True)} "
            f"({r2r.verdict(d_bud['spl'])}), nDTW {r2r.diff_cell(d_bud['ndtw'], True)}.",
            f"- The probe's success on training instructions went from "
            f"{r2r.pct(q_arm[0], 0)}% in the first quarter of fine-tuning to "
            f"{r2r.pct(q_arm[1], 0)}% in the last ({r2r.pct(q_bud[0], 0)}% to "
            f"{r2r.pct(q_bud[1], 0)}% in the pre-registered BudVLN arm), at "
            f"{cpu_ratio:.2f}x BudVLN's process CPU-seconds."]
    gain = 100 * sr["low"] > 0 and 100 * sr["mean"] >= r2r.TARGET
    out.append("- " + ("This meets the size of gain the pre-registration asks for; being "
                       "exploratory, it is a reason to pre-register a replication on new "
                       "seeds, not a finding." if gain else
                       "This does not meet the size of gain the pre-registration asks for "
                       f"(+{r2r.TARGET:.1f} points with the interval above 0)."))
    return out


def section(r2r_results, results, budvln):
    """The exploratory section as markdown lines ([] before its
    pre-registration exists)."""
    if not os.path.exists(PREREGISTRATION):
        return []
    with open(PREREGISTRATION) as f:
        text = f.read().rstrip("\n")
    out = ["", text]
    x = r2r.Experiment(r2r_results, budvln)
    try:
        extra = r2r.load_runs(results) if os.path.isdir(results) else {}
        x.runs.update({k: v for k, v in extra.items() if k[1] in x.seeds})
        for arm, label in ARMS:
            seeds = [s for s in x.seeds if (arm, s) in extra]
            if not seeds:
                out.append(f"\n### {label}\n\nNot run yet.\n")
                continue
            out += arm_section(x, arm, label, seeds)
            commits = sorted({extra[(arm, s)].commit[:10] for s in seeds})
            out.append(f"\nCommit: the runs used the binary of {', '.join(commits)}; each run's "
                       f"files are in `{results}/<run>/`.\n")
        out += r2r.conduct(results)
    finally:
        x.comparer.close()
    return out
