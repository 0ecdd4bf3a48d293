#!/usr/bin/python3
"""Exports a torchvision ResNet as an ONNX visual encoder for budvln.

The network ends at the global average pool, flattened: one feature vector per
frame (512 floats for resnet18/34, 2048 for resnet50), the input of
model.rgb_encoder.onnx. Weights come from --weights (a state dict saved with
torch.save, e.g. torchvision's ImageNet file) or, without it, from a seeded
random initialisation (what the tests use: no download is ever made).

  /usr/bin/python3 scripts/export_encoder.py --arch resnet18 --size 224 \\
      --weights resnet18-f37072fd.pth --out encoders/resnet18.onnx

The export has a dynamic batch dimension and opset 11, which OpenCV 4.6's DNN
module reads. The last layer is a Flatten, not an Identity: OpenCV 4.6 cannot
read Identity nodes (torchvision's usual `model.fc = nn.Identity()` trick
exports one).
"""
import argparse
import sys

import torch
import torchvision


def build(arch, weights, seed):
    """The ResNet up to its pooled, flattened features, in eval mode."""
    torch.manual_seed(seed)
    net = getattr(torchvision.models, arch)(weights=None)
    if weights:
        net.load_state_dict(torch.load(weights, map_location="cpu"))
    else:
        # Fresh batch norms are all alike (scale 1, shift 0, statistics 0 and 1):
        # the exporter would share their folded constants through Identity nodes,
        # which OpenCV 4.6 cannot read, and the test would not exercise the folding.
        with torch.no_grad():
            for m in net.modules():
                if isinstance(m, torch.nn.BatchNorm2d):
                    m.weight.uniform_(0.5, 1.5)
                    m.bias.uniform_(-0.2, 0.2)
                    m.running_mean.uniform_(-0.2, 0.2)
                    m.running_var.uniform_(0.5, 2.0)
    body = torch.nn.Sequential(*list(net.children())[:-1], torch.nn.Flatten())
    return body.eval()


def export(model, path, size, channels=3):
    """Writes `model` to `path` for [N, channels, size, size] inputs."""
    example = torch.zeros(2, channels, size, size)
    torch.onnx.export(model, example, path, input_names=["frames"], output_names=["features"],
                      dynamic_axes={"frames": {0: "n"}, "features": {0: "n"}}, opset_version=11)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--arch", default="resnet18",
                   choices=["resnet18", "resnet34", "resnet50"], help="torchvision network")
    p.add_argument("--weights", default="", help="state dict (.pth); default: seeded random")
    p.add_argument("--seed", type=int, default=1, help="seed of the random initialisation")
    p.add_argument("--size", type=int, default=224, help="side of the square input frames")
    p.add_argument("--out", required=True, help="the .onnx file to write")
    a = p.parse_args(argv)
    export(build(a.arch, a.weights, a.seed), a.out, a.size)
    print(f"export_encoder: {a.arch} ({'weights ' + a.weights if a.weights else f'seed {a.seed}'})"
          f" -> {a.out}")


if __name__ == "__main__":
    main(sys.argv[1:])
