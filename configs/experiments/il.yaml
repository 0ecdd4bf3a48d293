# Experiment row "il" (scripts/experiments; docs/results.md). Identical data,
# start and evaluation for every row: the quickstart dataset, the IL
# checkpoint of the same seed (pretrain.checkpoint, set by the script),
# val_seen and val_unseen evaluated in full, every 50 fine-tuning updates and
# at the end. One process, in-process actors over the memory transport, so
# the cost figures of the rows compare like with like.
run:
  name: il
  seed: 1
  threads: 2
data:
  dir: data/quickstart
  generate_preset: quickstart
  eval_splits: [val_seen, val_unseen]
env:
  scenes_dir: data/quickstart/scenes
transport:
  backend: memory
actors:
  in_process: 2
  envs: 8
  threads: 1
pretrain:
  updates: 800
  instructions_per_update: 16
  lr: 0.001
  finetune_lr: 0.0001
learner:
  method: il
  updates: 0
