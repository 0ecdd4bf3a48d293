"""Pretrained visual encoders (model/onnx_encoder.h) against PyTorch: a
torchvision ResNet-18 with fixed random weights is exported to ONNX by
scripts/export_encoder.py, and budvln's features of rendered frames (OpenCV's
DNN module, as the actors compute them) must match PyTorch's own forward pass.
Then the encoder's errors, and tiny training runs that see through it."""
import os
import subprocess
import sys

import numpy as np
import pytest
import torch

import budvln

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import export_encoder  # noqa: E402  (scripts/ is not a package)

BIN = os.environ.get("BUDVLN_BINARY", "")
MEAN = np.array([0.485, 0.456, 0.406], dtype=np.float32)
STD = np.array([0.229, 0.224, 0.225], dtype=np.float32)


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    root = tmp_path_factory.mktemp("data") / "tiny"
    budvln.generate("tiny", str(root), seed=3, threads=1)
    return str(root)


@pytest.fixture(scope="module")
def resnet(tmp_path_factory):
    """(torch module, its ONNX file) of a seeded ResNet-18."""
    path = tmp_path_factory.mktemp("encoders") / "resnet18.onnx"
    net = export_encoder.build("resnet18", "", seed=7)
    export_encoder.export(net, str(path), 112)
    return net, str(path)


def frames_of(data, n, size):
    """n rendered views of the tiny dataset's scenes, [n, size, size, 3] uint8."""
    episodes = budvln.read_dataset(data, "val_seen")
    config = {"render": {"width": size, "height": size}}
    views = []
    for i in range(n):
        e = episodes[i % len(episodes)]
        rgb, _ = budvln.render(data, e["scene_id"], e["start_position"], 0.7 * i, config)
        views.append(rgb)
    return np.stack(views)


def torch_features(net, frames):
    x = torch.from_numpy(frames).permute(0, 3, 1, 2).float() / 255.0
    x = (x - torch.from_numpy(MEAN)[None, :, None, None]) / torch.from_numpy(STD)[None, :, None, None]
    with torch.no_grad():
        return net(x).numpy()


def test_features_equal_pytorchs(data, resnet):
    net, onnx = resnet
    frames = frames_of(data, 6, 112)
    assert frames.std() > 10, "the views should not be blank"
    ours = budvln.encode_frames(onnx, frames)
    theirs = torch_features(net, frames)
    assert ours.shape == theirs.shape == (6, 512)
    scale = np.abs(theirs).max()
    assert scale > 0
    assert np.abs(ours - theirs).max() <= 1e-4 * scale
    # Different frames give different features (the comparison is not of constants).
    assert np.abs(theirs[0] - theirs[1]).max() > 1e-2 * scale


def test_features_do_not_depend_on_threads_or_batch(data, resnet):
    _, onnx = resnet
    frames = frames_of(data, 5, 112)
    one = budvln.encode_frames(onnx, frames, threads=1)
    two = budvln.encode_frames(onnx, frames, threads=2)
    assert np.array_equal(one, two)
    alone = np.concatenate([budvln.encode_frames(onnx, frames[i:i + 1]) for i in range(5)])
    assert np.array_equal(one, alone)


def test_frames_are_resized_to_the_encoders_input(data, resnet):
    net, onnx = resnet
    big = frames_of(data, 3, 224)
    ours = budvln.encode_frames(onnx, big, size=112)
    # Halving by area averaging is a 2x2 mean; OpenCV rounds it to uint8.
    halved = big.reshape(3, 112, 2, 112, 2, 3).astype(np.float32).mean(axis=(2, 4))
    theirs = torch_features(net, np.round(halved).astype(np.uint8))
    assert np.abs(ours - theirs).max() <= 2e-2 * np.abs(theirs).max()


def test_bad_encoders_are_one_line_errors_naming_the_file(tmp_path, resnet):
    _, onnx = resnet
    frames = np.zeros((1, 32, 32, 3), dtype=np.uint8)
    missing = str(tmp_path / "none.onnx")
    with pytest.raises(budvln.Error, match="none.onnx: no such encoder file"):
        budvln.encode_frames(missing, frames)
    garbage = tmp_path / "garbage.onnx"
    garbage.write_bytes(b"not a network at all" * 10)
    with pytest.raises(budvln.Error, match="garbage.onnx: OpenCV's DNN module cannot read"):
        budvln.encode_frames(str(garbage), frames)
    # Two identical weights: the exporter shares them through Identity nodes,
    # an operator OpenCV 4.6 cannot read.
    twins = torch.nn.Sequential(torch.nn.Conv2d(3, 4, 3), torch.nn.Conv2d(4, 4, 3),
                                torch.nn.Conv2d(4, 4, 3))
    with torch.no_grad():
        for m in twins:
            m.weight.fill_(0.1)
            m.bias.fill_(0.0)
    shared = str(tmp_path / "shared.onnx")
    export_encoder.export(twins, shared, 32)
    with pytest.raises(budvln.Error, match=r"shared.onnx: .*Identity") as e:
        budvln.encode_frames(shared, frames)
    assert "\n" not in str(e.value)
    # A network made for 64x64 frames (a fixed-size linear layer) given 32x32.
    fixed = torch.nn.Sequential(torch.nn.Conv2d(3, 2, 3, stride=2), torch.nn.Flatten(),
                                torch.nn.Linear(2 * 31 * 31, 8))
    fixed_path = str(tmp_path / "fixed.onnx")
    export_encoder.export(fixed.eval(), fixed_path, 64)
    assert budvln.encode_frames(fixed_path, np.zeros((2, 64, 64, 3), np.uint8)).shape == (2, 8)
    with pytest.raises(budvln.Error, match=r"fixed.onnx: the network does not run on a "
                                           r"\[1, 3, 32, 32\] input"):
        budvln.encode_frames(fixed_path, frames)
    with pytest.raises(budvln.Error, match="mean and std need 3 values"):
        budvln.encode_frames(onnx, frames, mean=[0.5])
    with pytest.raises(budvln.Error, match="no layer named 'nope'"):
        budvln.encode_frames(onnx, frames, output="nope")
    with pytest.raises(ValueError, match="frames: expected"):
        budvln.encode_frames(onnx, np.zeros((2, 32, 32), np.uint8))


def write_config(path, data, runs, onnx, name):
    path.write_text(
        f"run: {{root: {runs}, name: {name}, seed: 5, threads: 1, log_level: warn}}\n"
        f"data: {{dir: {data}, generate_preset: '', eval_splits: [val_unseen], "
        f"eval_max_episodes: 4}}\n"
        f"env: {{scenes_dir: {os.path.join(data, 'scenes')}}}\n"
        "transport: {backend: memory}\n"
        "actors: {in_process: 1, envs: 4}\n"
        "pretrain: {updates: 3, instructions_per_update: 4}\n"
        "learner: {updates: 2, instructions_per_update: 4, group_size: 3}\n"
        f"model: {{rgb_encoder: {{onnx: {onnx}}}}}\n")


@pytest.mark.skipif(not BIN, reason="needs BUDVLN_BINARY (set by ctest)")
def test_a_tiny_run_trains_and_evaluates_through_the_encoder(data, tmp_path):
    encoders = []
    for seed in (1, 2):
        path = str(tmp_path / f"r18_64_s{seed}.onnx")
        export_encoder.export(export_encoder.build("resnet18", "", seed), path, 64)
        encoders.append(path)
    runs = tmp_path / "runs"
    config = tmp_path / "config.yaml"
    write_config(config, data, runs, encoders[0], "a")
    r = subprocess.run([BIN, "train", "--config", str(config)], capture_output=True, text=True,
                       timeout=900)
    assert r.returncode == 0, r.stderr
    ckpt = runs / "a" / "pretrained.ckpt"
    head = ckpt.read_bytes()[:12]
    assert head[:8] == b"BUDVLNCK" and int.from_bytes(head[8:12], "little") == 2
    metrics = (runs / "a" / "metrics.jsonl").read_text()
    assert '"phase":"finetune"' in metrics.replace(" ", "")
    assert (runs / "a" / "eval_pretrained_val_unseen.jsonl").exists()
    # The same run again, its actors on 2 threads, is the same run.
    write_config(config, data, runs, encoders[0], "b")
    r = subprocess.run([BIN, "train", "--config", str(config), "--set", "actors.threads=2"],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    assert (runs / "b" / "pretrained.ckpt").read_bytes() == ckpt.read_bytes()
    # A checkpoint made with one encoder refuses another.
    write_config(config, data, runs, encoders[1], "c")
    r = subprocess.run([BIN, "train", "--config", str(config), "--set",
                        f"pretrain.checkpoint={ckpt}"], capture_output=True, text=True,
                       timeout=900)
    assert r.returncode != 0
    assert "another encoder file" in r.stderr and str(ckpt) in r.stderr
