#!/usr/bin/env bash
# Runs the policy benchmark (bench/model/policy_bench.cc) and its PyTorch peer
# (bench/peers/torch_policy.py, Debian's python3-torch on OpenBLAS) on 1 and 2
# threads, and prints ours / PyTorch for inference (B = 1, 8, 32) and training
# (T = 50, B = 8, 32; whole network, and with the encoder frozen). The peer
# runs with oneDNN convolutions (PyTorch's default) and without; the faster
# of the two counts.
# The two sides alternate for `rounds` rounds (ours, PyTorch, ours, ...) and
# each figure is the median over the rounds: on a shared VM the speed of the
# machine drifts by tens of percent within minutes, and one run of each side,
# minutes apart, measured that drift as often as the code.
# Two rates are compared: wall-clock items/s, and items per second of process
# CPU time (1 thread only), which other load on a shared machine distorts less.
#
# Usage: bench/peers/run_model_peer.sh [build-dir] [min-time-seconds] [rounds]
#        (defaults: build/release, 2, 3)
# OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE are unset for the peer only
# (docs/benchmarks.md, section "model").
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/release}
min_time=${2:-2}
rounds=${3:-3}
bench="$build/bench/model/budvln_bench_model"
[ -x "$bench" ] || { echo "run_model_peer: $bench not built" >&2; exit 1; }
/usr/bin/python3 -c 'import torch' 2>/dev/null ||
  { echo "run_model_peer: /usr/bin/python3 cannot import torch (apt-get install python3-torch)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq "$rounds"); do
  "$bench" --benchmark_filter='BM_(Inference|Train|TrainFrozen)/' --benchmark_min_time="$min_time" \
    --benchmark_format=json > "$out/ours.$r.json" 2> "$out/ours.err"
  for t in 1 2; do
    for variant in "" "--no-mkldnn"; do
      env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OPENBLAS_NUM_THREADS=$t \
        /usr/bin/python3 bench/peers/torch_policy.py --threads $t --min-time "$min_time" $variant |
        sed "s/^{/{\"round\": $r, /" >> "$out/torch.jsonl"
    done
  done
done
cat "$out/ours.err"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" "$rounds" <<'PY'
import json, re, statistics, sys
out, rounds = sys.argv[1], int(sys.argv[2])
ours = {}  # key -> list over rounds of (items/s, items/cpu-s, GFLOP/s)
for r in range(1, rounds + 1):
    for b in json.load(open(f'{out}/ours.{r}.json'))['benchmarks']:
        m = re.match(r'BM_(Inference|Train|TrainFrozen)/B:(\d+)/threads:(\d+)', b['name'])
        if m:
            name = {'Inference': 'inference', 'Train': 'train', 'TrainFrozen': 'train_frozen'}[m[1]]
            key = (name, int(m[2]), int(m[3]))
            ours.setdefault(key, []).append(
                (b['items_per_second'], b.get('items_per_cpu_second') or 0, b.get('GFLOP/s') or 0))
best = {}  # (key, round) -> the faster PyTorch variant's record
for line in open(f'{out}/torch.jsonl'):
    rec = json.loads(line)
    k = ((rec['bench'], rec['B'], rec['threads']), rec['round'])
    if k not in best or rec['items_per_second'] > best[k]['items_per_second']:
        best[k] = rec
peer = {}
for (key, _), rec in best.items():
    peer.setdefault(key, []).append(rec)
med = statistics.median
print(f"medians of {rounds} alternated rounds; ratio = the median of the rounds' ratios (the")
print("two sides of a round run minutes apart, rounds further apart: the machine's drift between")
print("rounds cancels in a round's ratio, not in a ratio of medians)")
print(f"{'bench':12} {'B':>3} {'thr':>3} {'ours/s':>9} {'torch/s':>9} {'ratio':>6} "
      f"{'ours/cpu-s':>10} {'torch/cpu-s':>11} {'ratio':>6} {'GFLOP/s':>8}  ratio per round")
for key in sorted(ours):
    if key not in peer:
        continue
    o, p = ours[key], sorted(peer[key], key=lambda x: x['round'])
    wall = [a[0] / b['items_per_second'] for a, b in zip(o, p)]
    cpu = f"{'':10} {'':11} {'':6}"
    if key[2] == 1:
        cpu_ratio = med(a[1] / b['items_per_cpu_second'] for a, b in zip(o, p))
        cpu = (f"{med(x[1] for x in o):10.0f} {med(x['items_per_cpu_second'] for x in p):11.0f} "
               f"{cpu_ratio:6.2f}")
    print(f"{key[0]:12} {key[1]:3} {key[2]:3} {med(x[0] for x in o):9.0f} "
          f"{med(x['items_per_second'] for x in p):9.0f} {med(wall):6.2f} {cpu} "
          f"{med(x[2] for x in o):8.1f}  {' '.join(f'{r:.2f}' for r in wall)}")
PY
