# Pre-registered r2r experiment (docs/results.md, "Pre-registration"; issue
# 25): the IL start of every arm. `budvln pretrain` on the r2r preset (seed 1
# of the generator: 10,819 train episodes in 61 houses): 4,800 IL updates of
# 16 demonstrations (about 7 passes over the train split), evaluated on every
# episode of val_seen, val_unseen and test every 800 updates and at the end.
# Each seed's pretrained.ckpt is the start of its five fine-tuning arms.
run:
  name: il_r2r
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
  eval_every: 800
learner:
  method: il
  updates: 0
