#!/usr/bin/env bash
# Runs the policy benchmark (bench/model/policy_bench.cc) and its PyTorch peer
# (bench/peers/torch_policy.py, Debian's python3-torch on OpenBLAS) on 1 and 2
# threads, and prints ours / PyTorch for inference (B = 1, 8, 32) and training
# (T = 50, B = 8, 32; whole network, and with the encoder frozen). The peer runs with oneDNN convolutions (PyTorch's
# default) and without; the ratio is against the faster of the two.
# Two rates are compared: wall-clock items/s, and items per second of process
# CPU time (1 thread only), which other load on a shared machine distorts less.
#
# Usage: bench/peers/run_model_peer.sh [build-dir] [min-time-seconds]
#        (defaults: build/release, 2)
# OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE are unset for the peer only
# (docs/benchmarks.md, section "model").
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/release}
min_time=${2:-2}
bench="$build/bench/model/budvln_bench_model"
[ -x "$bench" ] || { echo "run_model_peer: $bench not built" >&2; exit 1; }
/usr/bin/python3 -c 'import torch' 2>/dev/null ||
  { echo "run_model_peer: /usr/bin/python3 cannot import torch (apt-get install python3-torch)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
"$bench" --benchmark_filter='BM_(Inference|Train|TrainFrozen)/' --benchmark_min_time="$min_time" \
  --benchmark_format=json > "$out/ours.json" 2> "$out/ours.err"
cat "$out/ours.err"
for t in 1 2; do
  for variant in "" "--no-mkldnn"; do
    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OPENBLAS_NUM_THREADS=$t \
      /usr/bin/python3 bench/peers/torch_policy.py --threads $t --min-time "$min_time" $variant \
      >> "$out/torch.jsonl"
  done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" <<'PY'
import json, re, sys
out = sys.argv[1]
ours = {}
for b in json.load(open(f'{out}/ours.json'))['benchmarks']:
    m = re.match(r'BM_(Inference|Train|TrainFrozen)/B:(\d+)/threads:(\d+)', b['name'])
    if m:
        name = {'Inference': 'inference', 'Train': 'train', 'TrainFrozen': 'train_frozen'}[m[1]]
        key = (name, int(m[2]), int(m[3]))
        ours[key] = (b['items_per_second'], b.get('items_per_cpu_second'), b.get('GFLOP/s'))
peer = {}
for line in open(f'{out}/torch.jsonl'):
    r = json.loads(line)
    key = (r['bench'], r['B'], r['threads'])
    best = peer.get(key)
    if best is None or r['items_per_second'] > best['items_per_second']:
        peer[key] = r
print(f"{'bench':10} {'B':>3} {'thr':>3} {'ours/s':>9} {'torch/s':>9} {'ratio':>6} "
      f"{'ours/cpu-s':>10} {'torch/cpu-s':>11} {'ratio':>6} {'GFLOP/s':>8}  peer")
for key in sorted(ours):
    o, p = ours[key], peer.get(key)
    if p is None:
        continue
    cpu = ''
    if key[2] == 1:
        cpu = f"{o[1]:10.0f} {p['items_per_cpu_second']:11.0f} {o[1] / p['items_per_cpu_second']:6.2f}"
    else:
        cpu = f"{'':10} {'':11} {'':6}"
    print(f"{key[0]:10} {key[1]:3} {key[2]:3} {o[0]:9.0f} {p['items_per_second']:9.0f} "
          f"{o[0] / p['items_per_second']:6.2f} {cpu} {o[2]:8.1f}  {p['peer']}")
PY
