# Exploratory arm E1 of the r2r experiment (preregistration.md beside this
# file; docs/results.md, "Exploratory arms"), written after the
# pre-registered result and never replacing it. It is the pre-registered
# BudVLN arm (configs/experiments/r2r/budvln.yaml) with one change, the
# rectification weights of the paper's public code: every oracle step after
# the rollback point weighs 1 (STOP included) and the weighted terms are
# averaged over the continuation instead of summed. Started from the
# pre-registered IL checkpoints (results/r2r/il-s<seed>/pretrained.ckpt) and
# run with the pre-registration's binary by
# `scripts/experiments --configs configs/experiments/r2r_exploratory`.
run:
  name: budvln_public_rect
  seed: 1
  threads: 2
data:
  dir: data/r2r
  generate_preset: r2r
  eval_splits: [val_seen, val_unseen, test]
env:
  scenes_dir: data/r2r/scenes
actors:
  in_process: 2
  envs: 8
  threads: 1
pretrain:
  updates: 4800
  instructions_per_update: 16
  lr: 0.001
  finetune_lr: 0.0001
learner:
  method: budvln
  instructions_per_update: 8
  updates: 1352
  group_size: 4
  temperature: 0.4
  eval_every: 338
  rect_decay: 1.0
  rect_stop_weight: 1.0
  rect_combine: mean
