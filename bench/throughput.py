#!/usr/bin/python3
"""End-to-end training throughput on a fixed number of cores, next to its
limits and its peer, in one run (figures in docs/benchmarks.md).

What it runs, all pinned to cores 0..C-1 with taskset:

  e2e     the real BudVLN fine-tuning loop (`budvln train`, frozen visual
          encoder, features shipped, 64x64 RGB rendered by Embree) from one
          shared pretrained checkpoint, for a fixed number of updates, with N
          actors as threads of the learner's process and as N `budvln actor`
          processes next to `budvln learner` (DDS loopback for both),
          N = 1, 2, 4, 8. Measured between the first and the last update.
  alone   actors alone (bench/actors, 16 envs on C threads) and the learner
          alone (bench/model BM_TrainFrozen / BM_Train: forward, backward,
          AdamW over B trajectories of 50 steps).
  limits  raw Embree ray casting at 64x64 (frames/s per core, no shading),
          the single-precision GEMM peak, memcpy bandwidth.
  peer    the same policy's training step in PyTorch (bench/peers).

It writes <out>/throughput.json, throughput.md and throughput.png.
A benchmark, not a test: `--quick` runs it at a tiny size (CI checks that it
works, never how fast).

  bench/throughput.py                       # the figures of docs/benchmarks.md
  bench/throughput.py --quick --out /tmp/t  # seconds-long smoke run
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import provenance  # bench/provenance.py

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TICK = os.sysconf("SC_CLK_TCK")


def log(msg):
    print(f"throughput: {msg}", file=sys.stderr, flush=True)


def fail(msg):
    print(f"throughput: error: {msg}", file=sys.stderr)
    sys.exit(1)


class Job:
    """The processes of one case, their CPU time and the run's metrics.jsonl."""

    def __init__(self, pin, run_dir):
        self.pin, self.run_dir, self.procs = pin, run_dir, []

    def start(self, args, log_path):
        with open(log_path, "wb") as err:
            self.procs.append(subprocess.Popen(self.pin + args, stdout=subprocess.DEVNULL,
                                               stderr=err))

    def cpu_seconds(self):
        total = 0.0
        for p in self.procs:
            try:
                with open(f"/proc/{p.pid}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
                total += (int(fields[11]) + int(fields[12])) / TICK  # utime, stime
            except (FileNotFoundError, ProcessLookupError, IndexError):
                pass  # exited: its last sample stands
        return total

    def lines(self):
        path = os.path.join(self.run_dir, "metrics.jsonl")
        if not os.path.exists(path):
            return []
        # Read while the job appends: a last line without its newline is
        # still being written, and is left for the next poll.
        with open(path) as f:
            return [json.loads(l) for l in f if l.endswith("\n") and l.strip()]


def run_case(bin_, pin, config, mode, n, envs, updates, work, timeout):
    """Runs one case; returns (finetune metric lines, cpu samples {update: s})."""
    name = f"{mode}-{n}"
    run_dir = os.path.join(work, "runs", name)
    # A repetition must not read the previous one's metrics.jsonl.
    shutil.rmtree(run_dir, ignore_errors=True)
    job = Job(pin, run_dir)
    common = ["--config", config, "--set", f"run.name={name}", "--overwrite"]
    domain = 100 + (os.getpid() * 7 + n * 3 + (mode == "processes")) % 100
    dds = ["--set", f"transport.domain_id={domain}"]
    if mode == "threads":
        job.start([bin_, "train"] + common + dds + ["--set", f"actors.in_process={n}"],
                  os.path.join(work, name + ".err"))
    else:
        job.start([bin_, "learner"] + common + dds, os.path.join(work, name + ".err"))
        for i in range(n):
            job.start([bin_, "actor", "--config", config, "--envs", str(envs), "--threads", "1",
                       "--set", f"actors.join={name}"] + dds,
                      os.path.join(work, f"{name}.actor{i}.err"))
    cpu, start = {}, time.time()
    learner = job.procs[0]
    while learner.poll() is None:
        lines = [j for j in job.lines() if j.get("phase") == "finetune"]
        if lines and lines[-1]["update"] not in cpu:
            cpu[lines[-1]["update"]] = job.cpu_seconds()
        if time.time() - start > timeout:
            for p in job.procs:
                p.kill()
            fail(f"{name}: no end after {timeout} s (see {work}/{name}*.err)")
        time.sleep(0.05)
    for p in job.procs[1:]:
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            log(f"{name}: an actor did not stop within 30 s of the learner's end")
    if learner.returncode != 0:
        with open(os.path.join(work, name + ".err")) as f:
            tail = f.read().strip().splitlines()[-3:]
        fail(f"{name}: the learner exited with {learner.returncode}: {' | '.join(tail)}")
    lines = [j for j in job.lines() if j.get("phase") == "finetune"]
    if len(lines) != updates:
        fail(f"{name}: {len(lines)} fine-tuning updates in metrics.jsonl, expected {updates}")
    return lines, cpu


def summarize(lines, cpu, cores):
    """The case's figures, from its first to its last update whose line the
    CPU sampler saw appear (normally the first and the last)."""
    sampled = [i for i, j in enumerate(lines) if j["update"] in cpu]
    if len(sampled) < 2:
        fail(f"the CPU time was sampled at {len(sampled)} update(s); need 2 (updates too fast?)")
    lines = lines[sampled[0]:sampled[-1] + 1]
    a, b = lines[0], lines[-1]
    wall = b["wall_seconds"] - a["wall_seconds"]
    body = lines[1:]  # the updates inside the measured interval
    roles = {k: b["actors"]["seconds"][k] - a["actors"]["seconds"][k]
             for k in ("render", "env", "inference", "transport")}
    roles["learner"] = b["learner_seconds"] - a["learner_seconds"]
    used = cpu[b["update"]] - cpu[a["update"]]  # sampled when those lines appeared
    available = cores * wall
    share = {k: v / available for k, v in roles.items()}
    share["other"] = max(0.0, used - sum(roles.values())) / available
    share["idle"] = max(0.0, 1 - used / available)
    lag = {}
    for j in body:
        for k, v in j.get("policy_lag", {}).items():
            lag[k] = lag.get(k, 0) + v
    lat = [j["weights_latency"] for j in body if j["weights_latency"]["samples"] > 0]
    samples = sum(x["samples"] for x in lat)
    return {
        "updates": len(lines),  # those measured
        "wall_seconds": wall,
        "updates_per_s": len(body) / wall,
        "env_steps_generated_per_s": (b["actors"]["env_steps"] - a["actors"]["env_steps"]) / wall,
        "env_steps_consumed_per_s": (b["env_steps"] - a["env_steps"]) / wall,
        "rollouts_per_s": (b["actors"]["rollouts"] - a["actors"]["rollouts"]) / wall,
        "trajectory_steps_per_s": sum(j["trajectory_steps"] for j in body) / wall,
        "learner_trajectory_steps_per_learner_s":
            sum(j["trajectory_steps"] for j in body) / roles["learner"] if roles["learner"] else 0,
        "weights_latency": {
            "samples": samples,
            "mean_seconds": sum(x["mean_seconds"] * x["samples"] for x in lat) / samples
            if samples else None,
            "median_of_update_max_seconds":
            statistics.median(x["max_seconds"] for x in lat) if lat else None,
            "max_seconds": max((x["max_seconds"] for x in lat), default=None)},
        "policy_lag": dict(sorted(lag.items())),
        "cpu_used_cores": used / wall,
        "share": share,
        "routes": {k: sum(j["routes"][k] for j in body)
                   for k in ("groups", "rectifications", "degenerate_groups")},
    }


def gbench(binary, filt, min_time, pin, extra=()):
    """Runs a Google Benchmark binary; returns (context, {name: benchmark})."""
    if not os.path.exists(binary):
        fail(f"{binary} is not built (scripts/build release)")
    out = subprocess.run(pin + [binary, f"--benchmark_filter={filt}",
                                f"--benchmark_min_time={min_time}", "--benchmark_format=json",
                                *extra], capture_output=True, text=True)
    if out.returncode != 0:
        fail(f"{os.path.basename(binary)} failed: {out.stderr.strip()[-300:]}")
    j = json.loads(out.stdout)
    return j["context"], {b["name"]: b for b in j["benchmarks"]}


def measure_alone_limits_peer(build, pin, cores, min_time, peer):
    bench = os.path.join(build, "bench")
    r = {}
    log("actors alone (bench/actors)")
    _, actors = gbench(f"{bench}/actors/budvln_bench_actors",
                       f"BM_ActorTick/envs:16/threads:{min(cores, 2)}/", min_time, pin,
                       ["--benchmark_min_time=" + str(min_time)])
    r["actors_alone_env_steps_per_s"] = next(iter(actors.values()))["steps_per_s"]
    log("learner alone and the GEMM peak (bench/model)")
    ctx, model = gbench(f"{bench}/model/budvln_bench_model",
                        "BM_(Train|TrainFrozen)/B:(8|32)/threads:(1|2)/", min_time, pin)
    r["sgemm_peak_gflops_per_core"] = float(ctx["sgemm_peak_gflops_1thread"])
    learner = {}
    for name, b in model.items():
        kind, batch, threads = name.split("/")[:3]
        key = ("frozen" if kind == "BM_TrainFrozen" else "full", int(batch[2:]), int(threads[8:]))
        learner["%s/B%d/t%d" % key] = {"steps_per_s": b["items_per_second"],
                                       "gflops": b["GFLOP/s"]}
    r["learner_alone"] = learner
    log("raw Embree ray casting (bench/env/render)")
    _, render = gbench(f"{bench}/env/render/budvln_bench_env_render",
                       "BM_EmbreeShadedVsRaw/64/threads:1$", min_time, pin)
    b = next(iter(render.values()))
    r["embree_raw_frames_per_s_per_core"] = b["raw_fps_core"]
    r["embree_shaded_frames_per_s_per_core"] = b["shaded_fps_core"]
    log("memcpy (bench/transport)")
    _, mem = gbench(f"{bench}/transport/budvln_bench_transport", "BM_Memcpy/10485760", min_time,
                    pin)
    r["memcpy_bytes_per_s"] = next(iter(mem.values()))["bytes_per_second"]
    if peer:
        log("PyTorch peer (bench/peers/torch_policy.py)")
        torch = {}
        for t in sorted({1, min(cores, 2)}):
            env = dict(os.environ, OPENBLAS_NUM_THREADS=str(t))
            env.pop("OPENBLAS_CORETYPE", None)
            env.pop("OPENBLAS_L2_SIZE", None)
            out = subprocess.run(pin + ["/usr/bin/python3", f"{ROOT}/bench/peers/torch_policy.py",
                                        "--threads", str(t), "--min-time", str(min_time),
                                        "--inference-batches", ""], capture_output=True,
                                 text=True, env=env)
            if out.returncode != 0:
                fail(f"the PyTorch peer failed: {out.stderr.strip()[-300:]}")
            for line in out.stdout.splitlines():
                p = json.loads(line)
                kind = "frozen" if p["bench"] == "train_frozen" else "full"
                torch[f"{kind}/B{p['B']}/t{t}"] = {"steps_per_s": p["items_per_second"]}
        r["pytorch"] = torch
    return r


def best(d, kind):
    """(key, steps/s) of the fastest configuration of a kind in a learner table."""
    k = max((k for k in d if k.startswith(kind + "/")), key=lambda k: d[k]["steps_per_s"])
    return k, d[k]["steps_per_s"]


def paired_ratios(cases):
    """{N: [processes / threads of repetition 1, 2, ...]}: the two kinds of a
    repetition ran back to back (in alternating order)."""
    reps = {(c["mode"], c["n"]): c["consumed_per_s_of_each_repetition"] for c in cases}
    return {n: [p / t for p, t in zip(reps[("processes", n)], reps[("threads", n)])]
            for (m, n) in reps if m == "processes" and ("threads", n) in reps}


def headline(res, cores):
    """Each headline figure with the limit or peer it is compared to."""
    cases, alone = res["cases"], res["alone"]
    rows = []
    top = max(cases, key=lambda c: c["env_steps_consumed_per_s"])
    gen_limit = alone["actors_alone_env_steps_per_s"]
    rows.append(("End-to-end env steps/s consumed by the learner "
                 f"(best: {top['mode']}, N = {top['n']})", top["env_steps_consumed_per_s"],
                 "actors alone on the same cores", gen_limit, 1500))
    render_limit = alone["embree_raw_frames_per_s_per_core"] * cores
    rows.append((f"Actors alone: env steps/s (16 envs, {min(cores, 2)} threads)", gen_limit,
                 f"raw Embree ray casting, {cores} cores (frames/s)", render_limit, 2500))
    for kind, target, label in (("frozen", 5000, "frozen encoder, features in"),
                                ("full", 1500, "whole network, 64x64 pixels")):
        k, ours = best(alone["learner_alone"], kind)
        peer = alone.get("pytorch", {}).get(k)
        rows.append((f"Learner alone, {label}: trajectory steps/s ({k})", ours,
                     "PyTorch, same B and threads" if peer else "no peer run",
                     peer["steps_per_s"] if peer else None, target))
        g = alone["learner_alone"][k]["gflops"]
        threads = int(k.rsplit("t", 1)[1])
        rows.append((f"Learner alone, {label}: GFLOP/s ({k})", g,
                     f"SGEMM peak x {threads} thread(s)",
                     alone["sgemm_peak_gflops_per_core"] * threads, None))
    by = {(c["mode"], c["n"]): c["env_steps_consumed_per_s"] for c in cases}
    paired = paired_ratios(cases)
    if paired:
        # The median of the repetitions' own ratios: the two kinds of a
        # repetition run back to back, so the machine's drift between
        # repetitions (tens of percent on a shared VM) cancels in each ratio.
        med = {n: statistics.median(r) for n, r in paired.items()}
        n = min(med, key=med.get)
        rows.append((f"Actor processes / actor threads at equal N, the worst N ({n}; the median "
                     "of each repetition's ratio, all: " +
                     ", ".join(f"N={k}: {v:.2f}" for k, v in sorted(med.items())) + ")",
                     by[("processes", n)], f"{n} actor threads", by[("threads", n)], None))
    procs = [c for c in cases if c["mode"] == "processes" and c["weights_latency"]["samples"]]
    if procs:
        c = max(procs, key=lambda c: c["n"])
        lat = c["weights_latency"]["median_of_update_max_seconds"]
        copy = res["weights_bytes"] * c["n"] / alone["memcpy_bytes_per_s"]
        rows.append((f"Weight broadcast to {c['n']} actor processes: s until the last has them "
                     "(median over updates)", lat,
                     f"memcpy of the weights x {c['n']} (the copy alone)", copy, None))
    return [{"figure": f, "value": v, "against": what, "limit": lim,
             "ratio": (v / lim if lim else None), "target": t} for f, v, what, lim, t in rows]


def fmt(v, digits=0):
    if v is None:
        return "-"
    if abs(v) < 10 and digits == 0:
        return f"{v:.3g}"
    return f"{v:,.{digits}f}"


def write_markdown(res, path):
    cores = res["cores"]
    out = [f"# Throughput ({cores} cores)", "",
           "Written by `" + res["command"] + "` at commit " + res["commit"] + ", " +
           res["date"] + "; load average before the run: " + res["load_before"] + ".", "",
           "## Headline figures, each against its limit or peer", "",
           "| figure | value | against | limit / peer | ratio | target |",
           "|---|---:|---|---:|---:|---:|"]
    for h in res["headline"]:
        out.append(f"| {h['figure']} | {fmt(h['value'])} | {h['against']} | {fmt(h['limit'])} | "
                   f"{fmt(h['ratio'], 2) if h['ratio'] is not None else '-'} | "
                   f"{fmt(h['target'])} |")
    out += ["", "## End-to-end BudVLN fine-tuning, by actor count and kind", "",
            f"{res['updates']} updates of {res['instructions_per_update']} instructions "
            f"(group size {res['group_size']}), actors of {res['envs']} envs and 1 thread, "
            f"learner on {res['learner_threads']} threads, everything pinned to cores "
            f"0-{cores - 1}; rates between the first and the last update; the median of "
            f"{res['repeat']} repetition(s) per case (consumed rates of each in the last "
            "column). Generated steps come from the actors' heartbeats, sampled up to a second "
            "late, so over a short run they can trail the consumed ones. Trained steps are those "
            "of the trajectories that reach the loss: a GRPO group whose members all earn the "
            "same reward has no advantage and is skipped.", "",
            "| actors | N | consumed env steps/s | generated env steps/s | rollouts/s | "
            "updates/s | trained steps/s | learner steps per learner-s | weights latency "
            "(median max, ms) | policy lag | CPU cores used | consumed, each repetition |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---|"]
    for c in res["cases"]:
        lat = c["weights_latency"]["median_of_update_max_seconds"]
        lag = ", ".join(f"{k}: {v}" for k, v in c["policy_lag"].items())
        out.append(f"| {c['mode']} | {c['n']} | {fmt(c['env_steps_consumed_per_s'])} | "
                   f"{fmt(c['env_steps_generated_per_s'])} | {fmt(c['rollouts_per_s'], 1)} | "
                   f"{fmt(c['updates_per_s'], 2)} | {fmt(c['trajectory_steps_per_s'])} | "
                   f"{fmt(c['learner_trajectory_steps_per_learner_s'])} | "
                   f"{fmt(lat * 1000 if lat is not None else None, 1)} | {lag} | "
                   f"{c['cpu_used_cores']:.2f} | "
                   f"{', '.join(fmt(v) for v in c['consumed_per_s_of_each_repetition'])} |")
    paired = paired_ratios(res["cases"])
    if paired:
        out += ["", "Processes / threads at equal N, each repetition's own ratio (the two "
                "kinds of a repetition ran back to back), and their median:", "",
                "| N | each repetition | median |", "|---:|---|---:|"]
        for n, r in sorted(paired.items()):
            out.append(f"| {n} | {', '.join(f'{v:.2f}' for v in r)} | "
                       f"{statistics.median(r):.2f} |")
    roles = ["render", "env", "inference", "transport", "learner", "other", "idle"]
    out += ["", "## Where the cores' time goes (share of cores x wall time)", "",
            "render, env, inference: the actors' tick sections; transport: the actors' taking "
            "tasks and weights and writing rollouts; learner: optimizer updates; other: process "
            "CPU time outside those sections (DDS threads, the learner's polling, logging); "
            "idle: cores not used. Section times are thread wall time, so with more threads "
            "than cores they include waiting for a core, and other is then understated.", "",
            "| actors | N | " + " | ".join(roles) + " |", "|---|---:|" + "---:|" * len(roles)]
    for c in res["cases"]:
        out.append(f"| {c['mode']} | {c['n']} | " +
                   " | ".join(f"{100 * c['share'][r]:.0f}%" for r in roles) + " |")
    a = res["alone"]
    out += ["", "## Alone, limits and peer", "",
            f"- Actors alone (16 envs): {fmt(a['actors_alone_env_steps_per_s'])} env steps/s.",
            f"- Raw Embree ray casting at 64x64: {fmt(a['embree_raw_frames_per_s_per_core'])} "
            f"frames/s per core (shaded: {fmt(a['embree_shaded_frames_per_s_per_core'])}).",
            f"- SGEMM peak: {a['sgemm_peak_gflops_per_core']:.1f} GFLOP/s per core.",
            f"- memcpy (10 MiB): {a['memcpy_bytes_per_s'] / 1e9:.1f} GB/s.",
            f"- Weights: {res['weights_bytes'] / 2**20:.1f} MiB.", "",
            "| learner alone | ours steps/s | ours GFLOP/s | PyTorch steps/s | ours / PyTorch |",
            "|---|---:|---:|---:|---:|"]
    for k in sorted(a["learner_alone"]):
        o = a["learner_alone"][k]
        p = a.get("pytorch", {}).get(k)
        out.append(f"| {k} | {fmt(o['steps_per_s'])} | {o['gflops']:.1f} | "
                   f"{fmt(p['steps_per_s']) if p else '-'} | "
                   f"{o['steps_per_s'] / p['steps_per_s']:.2f} |" if p else
                   f"| {k} | {fmt(o['steps_per_s'])} | {o['gflops']:.1f} | - | - |")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def write_plot(res, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        log("python3-matplotlib is not installed: no plot")
        return
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    for mode, style in (("threads", "o-"), ("processes", "s--")):
        cs = [c for c in res["cases"] if c["mode"] == mode]
        if not cs:
            continue
        ns = [c["n"] for c in cs]
        ax1.plot(ns, [c["env_steps_consumed_per_s"] for c in cs], style, label=f"{mode}: consumed")
        ax1.plot(ns, [c["env_steps_generated_per_s"] for c in cs], style, alpha=0.5,
                 label=f"{mode}: generated")
    ax1.axhline(res["alone"]["actors_alone_env_steps_per_s"], color="gray", ls=":",
                label="actors alone")
    ax1.axhline(1500, color="red", ls=":", label="target (consumed)")
    ax1.set_xscale("log", base=2)
    ax1.set_xlabel("actors (N)")
    ax1.set_ylabel("env steps / s")
    ax1.set_title(f"BudVLN fine-tuning on {res['cores']} cores")
    ax1.legend(fontsize=7)
    roles = ["render", "env", "inference", "transport", "learner", "other", "idle"]
    labels = [f"{c['mode'][0]}{c['n']}" for c in res["cases"]]
    bottom = [0.0] * len(labels)
    for r in roles:
        v = [100 * c["share"][r] for c in res["cases"]]
        ax2.bar(labels, v, bottom=bottom, label=r)
        bottom = [b + x for b, x in zip(bottom, v)]
    ax2.set_ylabel("% of cores x wall time")
    ax2.set_title("time by role (t = threads, p = processes)")
    ax2.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--actors", default="1,2,4,8", help="actor counts N")
    ap.add_argument("--modes", default="threads,processes")
    ap.add_argument("--envs", type=int, default=8, help="env copies per actor")
    ap.add_argument("--updates", type=int, default=24, help="fine-tuning updates per case")
    ap.add_argument("--repeat", type=int, default=3,
                    help="repetitions of every case (the median is reported)")
    ap.add_argument("--pretrain-updates", type=int, default=800,
                    help="imitation updates of the shared start (those of "
                         "configs/experiments/il.yaml)")
    ap.add_argument("--start", default="",
                    help="use this checkpoint as the shared start instead of pretraining one "
                         "(e.g. runs/experiments/il-s1/pretrained.ckpt)")
    ap.add_argument("--data", default=os.path.join(ROOT, "data", "quickstart"))
    ap.add_argument("--preset", default="quickstart", help="generated into --data if missing")
    ap.add_argument("--min-time", type=float, default=1.0, help="per module benchmark")
    ap.add_argument("--no-peer", action="store_true", help="skip the PyTorch peer")
    ap.add_argument("--quick", action="store_true",
                    help="tiny size: tiny preset in the work dir, N = 1, 2, 3 updates")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"))
    ap.add_argument("--keep", action="store_true", help="keep the work directory")
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="budvln_throughput_")
    if args.quick:
        args.actors, args.updates, args.pretrain_updates, args.repeat = "1,2", 3, 4, 1
        args.data, args.preset, args.min_time = os.path.join(work, "data"), "tiny", 0.01
    if args.cores < 1 or args.cores > os.cpu_count():
        fail(f"--cores {args.cores}: this machine has {os.cpu_count()}")
    pin = ["taskset", "-c", f"0-{args.cores - 1}"]
    bin_ = os.path.join(args.build, "budvln")
    if not os.path.exists(bin_):
        fail(f"{bin_} is not built (scripts/build release)")
    if not args.no_peer and subprocess.run(["/usr/bin/python3", "-c", "import torch"],
                                           capture_output=True).returncode != 0:
        fail("/usr/bin/python3 cannot import torch (apt-get install python3-torch, "
             "or --no-peer)")
    load_before = provenance.load()
    try:
        config = os.path.join(work, "throughput.yaml")

        def write_config(checkpoint):
            with open(config, "w") as f:
                f.write(f"""run: {{root: {work}/runs, name: start, seed: 1, threads: {args.cores},
      log_level: warn}}
data: {{dir: {args.data}, generate_preset: {args.preset}, eval_splits: []}}
env: {{scenes_dir: {args.data}/scenes}}
transport: {{backend: dds, profile: loopback}}
actors: {{in_process: 1, envs: {args.envs}, threads: 1}}
pretrain: {{updates: {args.pretrain_updates}, instructions_per_update: 16,
           checkpoint: '{checkpoint}'}}
learner: {{method: budvln, updates: {args.updates}, instructions_per_update: 8,
          group_size: 4, temperature: 0.4, eval_every: 0}}
""")

        write_config("")
        if args.start:
            if not os.path.exists(args.start):
                fail(f"--start {args.start}: no such checkpoint")
            ckpt = os.path.abspath(args.start)
            log(f"shared start: {ckpt}")
        else:
            log(f"shared start: {args.pretrain_updates} imitation updates ({args.data})")
            start = subprocess.run(pin + [bin_, "pretrain", "--config", config, "--set",
                                          "transport.backend=memory", "--set",
                                          "actors.in_process=2"], capture_output=True, text=True)
            if start.returncode != 0:
                fail(f"pretraining the shared start failed: {start.stderr.strip()[-300:]}")
            ckpt = os.path.join(work, "runs", "start", "pretrained.ckpt")
        write_config(ckpt)
        # Repetitions interleave the kinds (and swap their order every other
        # repetition), so a slow drift of the machine does not favour one;
        # each case reports its median repetition (by consumed env steps/s).
        modes = args.modes.split(",")
        runs = {}
        for rep in range(args.repeat):
            for n in [int(x) for x in args.actors.split(",")]:
                for mode in (modes if rep % 2 == 0 else modes[::-1]):
                    log(f"e2e: {n} actor {mode} (repetition {rep + 1} of {args.repeat})")
                    lines, cpu = run_case(bin_, pin, config, mode, n, args.envs, args.updates,
                                          work, timeout=max(600, 30 * args.updates))
                    c = summarize(lines, cpu, args.cores)
                    c.update(mode=mode, n=n)
                    runs.setdefault((mode, n), []).append(c)
                    log(f"  {c['env_steps_consumed_per_s']:.0f} env steps/s consumed, "
                        f"{c['env_steps_generated_per_s']:.0f} generated, "
                        f"{c['updates_per_s']:.2f} updates/s")
        cases = []
        for mode in modes:
            for n in [int(x) for x in args.actors.split(",")]:
                reps = sorted(runs[(mode, n)], key=lambda c: c["env_steps_consumed_per_s"])
                c = dict(reps[len(reps) // 2])
                c["consumed_per_s_of_each_repetition"] = [
                    r["env_steps_consumed_per_s"] for r in runs[(mode, n)]]
                cases.append(c)
        alone = measure_alone_limits_peer(args.build, pin, args.cores, args.min_time,
                                          not args.no_peer)
        res = {
            "command": "bench/throughput.py " + " ".join(sys.argv[1:]),
            "commit": provenance.commit(),
            "date": provenance.now(),
            "load_before": load_before,
            "load_after": provenance.load(),
            "cpu": next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo")
                         if l.startswith("model name")), "unknown"),
            "cores": args.cores, "envs": args.envs, "updates": args.updates,
            "instructions_per_update": 8, "group_size": 4, "learner_threads": args.cores,
            "repeat": args.repeat,
            "weights_bytes": os.path.getsize(ckpt),
            "start": args.start or f"{args.pretrain_updates} imitation updates in this run",
            "cases": cases, "alone": alone,
        }
        res["headline"] = headline(res, args.cores)
        os.makedirs(args.out, exist_ok=True)
        with open(os.path.join(args.out, "throughput.json"), "w") as f:
            json.dump(res, f, indent=1)
        write_markdown(res, os.path.join(args.out, "throughput.md"))
        write_plot(res, os.path.join(args.out, "throughput.png"))
        for h in res["headline"]:
            ratio = f"{h['ratio']:.2f} x {h['against']}" if h["ratio"] is not None else "-"
            print(f"{h['figure']}: {fmt(h['value'])}  ({ratio})")
        log(f"wrote {args.out}/throughput.{{json,md,png}}")
    finally:
        if args.keep:
            log(f"kept {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
