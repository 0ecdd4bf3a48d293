# Pre-registered r2r experiment (docs/results.md, "Pre-registration"; issue
# 25), one of its five fine-tuning arms, each from the IL checkpoint of its
# seed (pretrain.checkpoint, set by scripts/experiments) with the same
# number of training instructions: about one pass over the 10,819 train
# episodes. Every episode of val_seen, val_unseen and test is evaluated at 0,
# 25, 50, 75 and 100% of fine-tuning. Settings not written here are
# configs/defaults.yaml's (the paper's rules where it states one).
# DAgger as VLN-CE: 4 iterations of 2,705 episodes (10,820 in all; beta =
# 0.75^(i+1), the expert the shortest path to the goal), each followed by 2
# epochs over the aggregate of every iteration; evaluated after iterations
# 1, 2 and 3 (25, 50, 75% of the episodes) and at the end.
run:
  name: dagger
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
  method: dagger
  instructions_per_update: 8
  dagger_iterations: 4
  dagger_episodes_per_iteration: 2705
  dagger_epochs: 2
  dagger_memory_mb: 4096
  eval_every: 1
