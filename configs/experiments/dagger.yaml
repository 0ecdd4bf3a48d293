# Experiment row "dagger" (scripts/experiments; docs/results.md). Identical data,
# start and evaluation for every row: the quickstart dataset, the IL
# checkpoint of the same seed (pretrain.checkpoint, set by the script),
# val_seen and val_unseen evaluated in full, every 50 fine-tuning updates and
# at the end. One process, in-process actors over the memory transport, so
# the cost figures of the rows compare like with like.
run:
  name: dagger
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
  method: dagger
  instructions_per_update: 8
  # VLN-CE's protocol at this dataset's scale: 4 iterations of 300 episodes
  # (beta = 0.75^(i+1)), each followed by 2 epochs over the aggregate.
  dagger_iterations: 4
  dagger_episodes_per_iteration: 300
  dagger_epochs: 2
  dagger_memory_mb: 4096
  eval_every: 150
