#!/usr/bin/python3
"""PyTorch peer of budvln's pretrained encoder (bench/model/encoder_bench.cc):
the ResNet-18 that scripts/export_encoder.py exports to ONNX, run by PyTorch
itself on batches of B = 8 frames, preprocessing (uint8 HWC -> normalised NCHW)
included, under no_grad in eval mode. Prints one JSON object per measurement.

  OPENBLAS_NUM_THREADS=1 /usr/bin/python3 bench/peers/torch_encoder.py --threads 1
(bench/peers/run_encoder_peer.sh runs it next to the C++ benchmark.)
"""
import argparse
import json
import os
import sys
import time

import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "scripts"))
import export_encoder  # noqa: E402

BATCH = 8
MEAN = torch.tensor([0.485, 0.456, 0.406])[None, :, None, None]
STD = torch.tensor([0.229, 0.224, 0.225])[None, :, None, None]


def rate(fn, min_time):
    fn()  # warm-up
    n, start = 0, time.perf_counter()
    while True:
        fn()
        n += 1
        elapsed = time.perf_counter() - start
        if elapsed >= min_time:
            return n * BATCH / elapsed


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--min-time", type=float, default=2.0)
    p.add_argument("--no-mkldnn", action="store_true", help="PyTorch's own convolutions")
    a = p.parse_args()
    torch.set_num_threads(a.threads)
    torch.backends.mkldnn.enabled = not a.no_mkldnn
    net = export_encoder.build("resnet18", "", seed=1)
    for size in (112, 224):
        frames = torch.randint(0, 256, (BATCH, size, size, 3), dtype=torch.uint8)

        def step():
            with torch.no_grad():
                x = (frames.permute(0, 3, 1, 2).float() / 255.0 - MEAN) / STD
                return net(x)

        print(json.dumps({"bench": "encoder", "size": size, "threads": a.threads,
                          "mkldnn": not a.no_mkldnn,
                          "items_per_second": rate(step, a.min_time)}), flush=True)


if __name__ == "__main__":
    main()
