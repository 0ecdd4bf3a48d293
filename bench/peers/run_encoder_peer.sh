#!/usr/bin/env bash
# Runs the encoder benchmark (bench/model/encoder_bench.cc: OpenCV's DNN on an
# ONNX ResNet-18) and its PyTorch peer (bench/peers/torch_encoder.py: the same
# network in PyTorch, with oneDNN convolutions and without; the faster counts)
# on 1 and 2 threads at 112x112 and 224x224, alternated for `rounds` rounds,
# and prints frames/s and ours / PyTorch as the median of the rounds' ratios.
# The networks are exported first by scripts/export_encoder.py (seed 1).
#
# Usage: bench/peers/run_encoder_peer.sh [build-dir] [min-time-seconds] [rounds]
#        (defaults: build/release, 2, 3)
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/release}
min_time=${2:-2}
rounds=${3:-3}
bench="$build/bench/model/budvln_bench_model"
[ -x "$bench" ] || { echo "run_encoder_peer: $bench not built" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for s in 112 224; do
  /usr/bin/python3 scripts/export_encoder.py --arch resnet18 --size $s --seed 1 \
    --out "$out/resnet18_$s.onnx" > /dev/null
done
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq "$rounds"); do
  BUDVLN_BENCH_ENCODERS="$out" "$bench" --benchmark_filter='BM_OnnxEncoder' \
    --benchmark_min_time="$min_time" --benchmark_format=json > "$out/ours.$r.json" 2> "$out/ours.err"
  for t in 1 2; do
    for variant in "" "--no-mkldnn"; do
      env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OPENBLAS_NUM_THREADS=$t \
        /usr/bin/python3 bench/peers/torch_encoder.py --threads $t --min-time "$min_time" $variant |
        sed "s/^{/{\"round\": $r, /" >> "$out/torch.jsonl"
    done
  done
done
cat "$out/ours.err"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" "$rounds" <<'PY'
import json, re, statistics, sys
out, rounds = sys.argv[1], int(sys.argv[2])
ours = {}
for r in range(1, rounds + 1):
    for b in json.load(open(f'{out}/ours.{r}.json'))['benchmarks']:
        m = re.match(r'BM_OnnxEncoder/size:(\d+)/threads:(\d+)', b['name'])
        if m and 'error_occurred' not in b:
            ours.setdefault((int(m[1]), int(m[2])), {})[r] = b['items_per_second']
best = {}
for line in open(f'{out}/torch.jsonl'):
    rec = json.loads(line)
    k = (rec['size'], rec['threads'])
    cur = best.setdefault(k, {}).get(rec['round'])
    if cur is None or rec['items_per_second'] > cur:
        best[k][rec['round']] = rec['items_per_second']
med = statistics.median
print(f"frames/s, batches of 8; medians of {rounds} alternated rounds; ratio = median of the")
print("rounds' ratios (PyTorch: the faster of oneDNN and its own convolutions per round)")
print(f"{'size':>5} {'thr':>3} {'opencv/s':>9} {'torch/s':>9} {'ratio':>6}  ratio per round")
for key in sorted(ours):
    o, p = ours[key], best.get(key, {})
    rs = sorted(set(o) & set(p))
    ratios = [o[r] / p[r] for r in rs]
    print(f"{key[0]:5} {key[1]:3} {med(o[r] for r in rs):9.1f} {med(p[r] for r in rs):9.1f} "
          f"{med(ratios):6.2f}  {' '.join(f'{x:.2f}' for x in ratios)}")
PY
