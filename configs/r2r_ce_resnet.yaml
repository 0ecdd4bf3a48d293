# R2R-CE (configs/r2r_ce.yaml's data, scenes and schedule) with VLN-CE's
# visual setting for RGB: 224x224 frames through a frozen ImageNet ResNet-50,
# its 2048 pooled features feeding the policy's state GRU (docs/encoders.md).
# Export the encoder once from torchvision's ImageNet weights, which you
# download yourself (budvln never downloads anything):
#
#   /usr/bin/python3 scripts/export_encoder.py --arch resnet50 --size 224 \
#       --weights resnet50-0676ba61.pth --out encoders/resnet50.onnx
#   budvln train --config configs/r2r_ce_resnet.yaml
#
# Not yet VLN-CE's CMA: its depth half (a frozen DD-PPO ResNet-50 over
# 256x256 depth) waits for depth inputs in the policy (issue 28, item 1).
# The encoder costs what its size says: on 2 cores an actor seeing through a
# ResNet-18 at 224x224 made 38 env steps/s (docs/benchmarks.md), so give
# the actors the cores you have. Every key and its default:
# configs/defaults.yaml.
run:
  name: r2r_ce_resnet
  seed: 1
  threads: 2
data:
  dir: data/datasets/R2R_VLNCE_v1-3_preprocessed
  generate_preset: ""
  eval_splits: [val_seen, val_unseen]
render:
  width: 224
  height: 224
env:
  scenes_dir: data/scene_datasets
  scene_frame: habitat
  navmesh:
    source: auto
actors:
  in_process: 2
  envs: 8
  threads: 1
pretrain:
  updates: 20000
  instructions_per_update: 16
learner:
  method: budvln
  updates: 5000
  instructions_per_update: 8
  group_size: 4
  temperature: 0.4
model:
  image_height: 224
  image_width: 224
  rgb_encoder:
    onnx: encoders/resnet50.onnx
    size: 0
    mean: [0.485, 0.456, 0.406]
    std: [0.229, 0.224, 0.225]
