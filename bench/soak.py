#!/usr/bin/python3
"""Soak benchmark: one long distributed BudVLN fine-tuning run with an actor
process killed (SIGKILL) and replaced every minute; how its throughput,
memory, rollouts and weights lag hold up over time (docs/reliability.md).

What it runs, pinned to cores 0..C-1 with taskset: `budvln learner` and N
`budvln actor` processes over DDS loopback, from a briefly pretrained start,
fine-tuning until --minutes have passed; then the learner is stopped with
SIGINT, as a user would (it keeps its last checkpoint). Every --kill-every
seconds one actor, chosen by a seeded generator, is killed and a new one
started in its place. Every --sample-every seconds it records the resident
memory of the learner and of each actor process. The fine-tuning learning
rate is 0 unless --finetune-lr says otherwise: every update still runs (the
GRPO / rectification losses, the optimizer, the weights broadcast), but the
policy, hence the episodes and the work per env step, stays the same, so a
change of throughput is the system's. (A learning run's throughput swings
with its episodes: the first hour-long soak, learning at the default
fine-tuning rate, rose and fell by a third over ~20-minute waves.)

Reported (soak.json, soak.md, soak.png in --out), over minutes of
fine-tuning wall time:
  throughput   env steps consumed by the learner per second, per minute
               (cumulative steps interpolated at the minute boundaries), and
               updates per second
  memory       learner RSS, and the RSS of the actor processes alive
  rollouts     accepted, and rejected by reason (duplicate, stale, unknown
               task, malformed), tasks re-sent after a lease expired, and
               lost: updates x instructions per update - accepted (each task
               of an update is answered by exactly one accepted rollout)
  weights lag  rollouts by how many updates their weights were behind
Targets: learner memory growth after the first 10 minutes < 5%, throughput
of the last 10 minutes >= 90% of the first 10, no accepted rollout lost.

  bench/soak.py                          # one hour, 8 actors (docs/reliability.md)
  bench/soak.py --quick --out /tmp/soak  # three minutes, 3 actors, a kill every 30 s
"""
import argparse
import bisect
import json
import os
import random
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

import provenance  # bench/provenance.py

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def log(msg):
    print(f"soak: {msg}", file=sys.stderr, flush=True)


def fail(msg):
    print(f"soak: error: {msg}", file=sys.stderr)
    sys.exit(1)


def rss_kib(pid):
    """Resident memory of a live process in KiB, None once it has exited."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except (FileNotFoundError, ProcessLookupError):
        pass
    return None


def read_metrics(run_dir):
    path = os.path.join(run_dir, "metrics.jsonl")
    if not os.path.exists(path):
        return []
    with open(path) as f:  # a last line without its newline is still being written
        return [json.loads(l) for l in f if l.endswith("\n") and l.strip()]


def window(series, t0, t1):
    return [v for t, v in series if t0 <= t < t1]


def analyse(lines, samples, kills, args):
    """The report's figures from the fine-tuning lines and the RSS samples.
    Times are seconds since the first fine-tuning update (the learner's own
    wall_seconds for the lines, the sampler's clock aligned to it)."""
    ft = [j for j in lines if j.get("phase") == "finetune"]
    if len(ft) < 3:
        fail(f"only {len(ft)} fine-tuning updates were recorded: nothing to report")
    t_first = ft[0]["wall_seconds"]
    times = [j["wall_seconds"] - t_first for j in ft]
    steps = [j["env_steps"] for j in ft]

    def steps_at(t):
        """Env steps consumed by time t, linear between update lines: a window's
        count then includes the pause after a kill (the killed actor's tasks
        wait for their lease) even when no line falls inside it. Counting only
        between the first and last line inside each minute left those pauses
        out, since kills fall on minute boundaries."""
        i = bisect.bisect_right(times, t)
        if i == 0:
            return steps[0]
        if i == len(times):
            return steps[-1]
        a, b = times[i - 1], times[i]
        return steps[i - 1] + (steps[i] - steps[i - 1]) * (t - a) / (b - a)

    def rate(t0, t1):
        t1 = min(t1, times[-1])
        return (steps_at(t1) - steps_at(t0)) / (t1 - t0) if t1 > t0 else None

    span = times[-1]
    minutes = int(span // 60)
    per_minute = [{"minute": m, "updates": sum(m * 60 <= t < (m + 1) * 60 for t in times),
                   "env_steps_per_s": rate(m * 60, (m + 1) * 60)} for m in range(minutes)]
    edge = min(600.0, span / 3)  # 10 minutes, or a third of a short run
    first, last = rate(0, edge), rate(span - edge, span)

    def updates_per_s(t0, t1):
        return sum(t0 <= t < t1 for t in times) / (t1 - t0)
    # Memory: the learner's RSS, and over the actors alive at each sample.
    learner = [(s["t"], s["learner"]) for s in samples if s["learner"] is not None]
    actors = [(s["t"], sum(s["actors"]) / len(s["actors"])) for s in samples if s["actors"]]
    settled = window(learner, edge, edge + 60) or window(learner, edge, span + 1)
    after = window(learner, edge, span + 1)
    growth = (max(after) / statistics.median(settled) - 1) if settled and after else None
    actor_settled = window(actors, edge, edge + 60) or window(actors, edge, span + 1)
    actor_after = window(actors, edge, span + 1)
    actor_growth = (max(actor_after) / statistics.median(actor_settled) - 1
                    if actor_settled and actor_after else None)
    inbox = {}
    for j in ft:
        for k, v in j.get("inbox", {}).items():
            inbox[k] = inbox.get(k, 0) + v
    expected = len(ft) * args.instructions
    lag = {}
    for j in ft:
        for k, v in j.get("policy_lag", {}).items():
            lag[k] = lag.get(k, 0) + v
    rejected = dict(ft[-1].get("rejected_samples", {}))
    return {
        "updates": len(ft), "minutes": span / 60, "kills": len(kills),
        "env_steps_per_s_by_minute": per_minute,
        "env_steps_per_s_first": first, "env_steps_per_s_last": last,
        # Updates per second and env steps per update in both windows: with a
        # learning policy the episodes' lengths change, and with them the
        # steps an update consumes (its fixed costs weigh more on shorter ones).
        "updates_per_s_first": updates_per_s(0, edge),
        "updates_per_s_last": updates_per_s(span - edge, span + 1e-9),
        # The learner's cumulative env steps by its wall clock, every line.
        "series": {"seconds": [round(t, 3) for t in times], "env_steps": steps},
        "throughput_last_over_first": last / first if first and last else None,
        "window_seconds": edge,
        "learner_rss_kib": learner, "actor_rss_kib_mean": actors,
        "learner_rss_growth_after_window": growth,
        "actor_rss_growth_after_window": actor_growth,
        "inbox": inbox, "rollouts_expected": expected,
        "rollouts_lost": expected - inbox.get("accepted", 0),
        # Both counted since the learner started (one process: no resume here).
        "resent_tasks": ft[-1].get("resent_tasks", 0),
        "rejected_samples": rejected,
        "policy_lag": dict(sorted(lag.items(), key=lambda kv: int(kv[0]))),
    }


def verdicts(r):
    g, t = r["learner_rss_growth_after_window"], r["throughput_last_over_first"]
    return [
        ("learner memory growth after the first window < 5%",
         f"{100 * g:+.1f}%" if g is not None else "-", g is not None and g < 0.05),
        ("throughput of the last window >= 90% of the first",
         f"{t:.2f}" if t is not None else "-", t is not None and t >= 0.9),
        ("no accepted rollout lost", str(r["rollouts_lost"]), r["rollouts_lost"] == 0),
    ]


def write_markdown(res, path):
    r = res["report"]
    w = r["window_seconds"] / 60
    out = [f"# Soak ({res['actors']} actor processes, {res['cores']} cores)", "",
           "Written by `" + res["command"] + "` at commit " + res["commit"] + ", " +
           res["date"] + f": {r['minutes']:.1f} minutes of fine-tuning, {r['updates']} updates, "
           f"{r['kills']} actors killed with SIGKILL and replaced (one every "
           f"{res['kill_every']} s). Windows: the first and the last {w:.0f} minutes.", "",
           "| target | measured | met |", "|---|---:|---|"]
    for name, value, ok in verdicts(r):
        out.append(f"| {name} | {value} | {'yes' if ok else 'NO'} |")
    lag = ", ".join(f"{k}: {v}" for k, v in r["policy_lag"].items())
    inbox = ", ".join(f"{k} {v}" for k, v in sorted(r["inbox"].items()))
    out += ["",
            f"- Env steps/s consumed: first window {r['env_steps_per_s_first']:.0f}, last "
            f"{r['env_steps_per_s_last']:.0f}; updates/s {r['updates_per_s_first']:.2f} and "
            f"{r['updates_per_s_last']:.2f}. Fine-tuning learning rate "
            f"{res['finetune_lr']:g}" + (" (the policy never changes: a stationary workload)."
                                         if res["finetune_lr"] == 0 else "."),
            f"- Actor processes' mean RSS, growth after the first window: "
            + (f"{100 * r['actor_rss_growth_after_window']:+.1f}%."
               if r["actor_rss_growth_after_window"] is not None else "-."),
            f"- Rollouts: {inbox}; expected {r['rollouts_expected']} (updates x instructions "
            f"per update), lost {r['rollouts_lost']}; tasks re-sent after a lease expired: "
            f"{r['resent_tasks']}; samples the learner's readers dropped: "
            f"{r['rejected_samples'] or 'none'}.",
            f"- Weights lag (rollouts by updates behind): {lag}.", "",
            "![soak](soak.png)", ""]
    with open(path, "w") as f:
        f.write("\n".join(out))


def write_plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    r = res["report"]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 3.8))
    pm = r["env_steps_per_s_by_minute"]
    ax1.plot([p["minute"] + 0.5 for p in pm], [p["env_steps_per_s"] for p in pm], "o-", ms=3)
    for k in res["kill_minutes"]:
        ax1.axvline(k, color="red", alpha=0.15, lw=1)
    ax1.set_xlabel("minutes of fine-tuning (red: an actor killed)")
    ax1.set_ylabel("env steps / s consumed")
    ax1.set_ylim(bottom=0)
    ax1.set_title("throughput, per minute")
    ax2.plot([t / 60 for t, _ in r["learner_rss_kib"]],
             [v / 1024 for _, v in r["learner_rss_kib"]], label="learner")
    ax2.plot([t / 60 for t, _ in r["actor_rss_kib_mean"]],
             [v / 1024 for _, v in r["actor_rss_kib_mean"]], label="actor (mean of those alive)")
    ax2.set_xlabel("minutes of fine-tuning")
    ax2.set_ylabel("resident memory (MiB)")
    ax2.set_ylim(bottom=0)
    ax2.set_title("memory")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--minutes", type=float, default=60, help="fine-tuning wall time")
    ap.add_argument("--actors", type=int, default=8, help="actor processes")
    ap.add_argument("--envs", type=int, default=4, help="env copies per actor")
    ap.add_argument("--kill-every", type=float, default=60, help="seconds between actor kills")
    ap.add_argument("--sample-every", type=float, default=5, help="seconds between RSS samples")
    ap.add_argument("--instructions", type=int, default=8, help="instructions per update")
    ap.add_argument("--pretrain-updates", type=int, default=50)
    ap.add_argument("--finetune-lr", type=float, default=0.0,
                    help="0 (default): the fine-tuned policy never changes, so its episodes, "
                         "and the work per env step, are the same all hour and throughput over "
                         "time measures the system; > 0 soaks a learning run, whose episodes "
                         "change as it learns")
    ap.add_argument("--seed", type=int, default=1, help="of the kill schedule and the run")
    ap.add_argument("--data", default=os.path.join(ROOT, "data", "quickstart"))
    ap.add_argument("--preset", default="quickstart", help="generated into --data if missing")
    ap.add_argument("--quick", action="store_true",
                    help="3 minutes, 3 actors, a kill every 30 s, the tiny preset")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "soak"))
    ap.add_argument("--keep", action="store_true", help="keep the work directory")
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="budvln_soak_")
    if args.quick:
        args.minutes, args.actors, args.kill_every, args.pretrain_updates = 3, 3, 30, 5
        args.data, args.preset = os.path.join(work, "data"), "tiny"
    if args.actors < 1 or args.minutes <= 0 or args.kill_every <= 0:
        fail("--actors must be >= 1 and --minutes, --kill-every > 0")
    if args.cores < 1 or args.cores > os.cpu_count():
        fail(f"--cores {args.cores}: this machine has {os.cpu_count()}")
    pin = ["taskset", "-c", f"0-{args.cores - 1}"]
    bin_ = os.path.join(args.build, "budvln")
    if not os.path.exists(bin_):
        fail(f"{bin_} is not built (scripts/build release)")
    rng = random.Random(args.seed)
    config = os.path.join(work, "soak.yaml")
    domain = 100 + os.getpid() % 100
    with open(config, "w") as f:
        f.write(f"""run: {{root: {work}/runs, name: soak, seed: {args.seed}, threads: {args.cores},
      log_level: info}}
data: {{dir: {args.data}, generate_preset: {args.preset}, eval_splits: []}}
env: {{scenes_dir: {args.data}/scenes}}
transport: {{backend: dds, profile: loopback, domain_id: {domain}}}
actors: {{envs: {args.envs}, threads: 1, join: soak}}
pretrain: {{updates: {args.pretrain_updates}, instructions_per_update: 16,
          finetune_lr: {args.finetune_lr}}}
learner: {{method: budvln, updates: 1000000, instructions_per_update: {args.instructions},
          group_size: 4, temperature: 0.4, eval_every: 0}}
""")
    run_dir = os.path.join(work, "runs", "soak")
    procs, logs = {}, []

    def start_actor(slot):
        path = os.path.join(work, f"actor{slot}-{len(logs)}.err")
        logs.append(path)
        with open(path, "wb") as err:
            procs[slot] = subprocess.Popen(pin + [bin_, "actor", "--config", config],
                                           stdout=subprocess.DEVNULL, stderr=err)

    load_before = provenance.load()
    try:
        with open(os.path.join(work, "learner.err"), "wb") as err:
            learner = subprocess.Popen(pin + [bin_, "learner", "--config", config],
                                       stdout=subprocess.DEVNULL, stderr=err)
        for slot in range(args.actors):
            start_actor(slot)
        log(f"learner and {args.actors} actors started ({work}); pretraining "
            f"{args.pretrain_updates} updates first")
        samples, kills = [], []
        t_ft = None  # the sampler's clock at the first fine-tuning update
        deadline_setup = time.time() + 1800
        next_sample = next_kill = None
        while learner.poll() is None:
            now = time.time()
            if t_ft is None:
                if any(j.get("phase") == "finetune" for j in read_metrics(run_dir)):
                    t_ft = now
                    next_sample, next_kill = now, now + args.kill_every
                    log("fine-tuning started: the clock runs")
                elif now > deadline_setup:
                    fail(f"no fine-tuning update within 30 minutes (see {work}/learner.err)")
                time.sleep(0.2)
                continue
            if now - t_ft > args.minutes * 60:
                break
            if now >= next_sample:
                alive = [rss_kib(p.pid) for p in procs.values() if p.poll() is None]
                samples.append({"t": now - t_ft, "learner": rss_kib(learner.pid),
                                "actors": [v for v in alive if v is not None]})
                next_sample += args.sample_every
            if now >= next_kill:
                slot = rng.randrange(args.actors)
                procs[slot].kill()
                procs[slot].wait()
                kills.append(now - t_ft)
                start_actor(slot)
                next_kill += args.kill_every
            for slot, p in list(procs.items()):
                if p.poll() is not None:  # ended by itself: a fault worth a line, replaced
                    log(f"actor {slot} exited with {p.returncode} (see {logs[-1]}); replaced")
                    start_actor(slot)
            time.sleep(0.1)
        if learner.poll() is not None:
            with open(os.path.join(work, "learner.err")) as f:
                tail = f.read().strip().splitlines()[-3:]
            fail(f"the learner ended by itself ({learner.returncode}): {' | '.join(tail)}")
        learner.send_signal(signal.SIGINT)
        try:
            learner.wait(timeout=120)
        except subprocess.TimeoutExpired:
            learner.kill()
            fail("the learner did not stop within 120 s of SIGINT")
        for p in procs.values():
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                log("an actor did not stop within 30 s of the learner's end")
        # Seconds on the learner's clock since its first fine-tuning update
        # and the sampler's agree to the sampler's 0.2 s poll.
        report = analyse(read_metrics(run_dir), samples, kills, args)
        res = {"command": "bench/soak.py " + " ".join(sys.argv[1:]),
               "commit": provenance.commit(),
               "date": provenance.now(),
               "load_before": load_before, "cores": args.cores, "actors": args.actors,
               "envs": args.envs, "kill_every": args.kill_every,
               "finetune_lr": args.finetune_lr,
               "kill_minutes": [k / 60 for k in kills], "report": report}
        os.makedirs(args.out, exist_ok=True)
        with open(os.path.join(args.out, "soak.json"), "w") as f:
            json.dump(res, f, indent=1)
        write_markdown(res, os.path.join(args.out, "soak.md"))
        write_plot(res, os.path.join(args.out, "soak.png"))
        met = True
        for name, value, ok in verdicts(report):
            print(f"{name}: {value} ({'met' if ok else 'NOT met'})")
            met = met and ok
        log(f"wrote {args.out}/soak.{{json,md,png}}")
        sys.exit(0 if met else 3)
    finally:
        for p in list(procs.values()) + ([learner] if "learner" in locals() else []):
            if p.poll() is None:
                p.kill()
        if args.keep:
            log(f"kept {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
