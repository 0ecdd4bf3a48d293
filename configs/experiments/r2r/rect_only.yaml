# Pre-registered r2r experiment (docs/results.md, "Pre-registration"; issue
# 25), one of its five fine-tuning arms, each from the IL checkpoint of its
# seed (pretrain.checkpoint, set by scripts/experiments) with the same
# number of training instructions: about one pass over the 10,819 train
# episodes. Every episode of val_seen, val_unseen and test is evaluated at 0,
# 25, 50, 75 and 100% of fine-tuning. Settings not written here are
# configs/defaults.yaml's (the paper's rules where it states one).
# Rect only: the greedy probe of 1,352 x 8 instructions; failures are
# rectified, successes train nothing.
run:
  name: rect_only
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
  method: rect_only
  instructions_per_update: 8
  updates: 1352
  eval_every: 338
