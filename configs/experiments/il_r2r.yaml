# The IL agent at R2R-CE scale, for the benchmark's quality bar
# (docs/benchmark-dataset.md "Does a trained agent need both?"):
# scripts/unimodal pretrains it three times on the `r2r` preset (10,819
# train episodes in 61 houses), seeing both the instruction and the frames,
# without the instruction (data.train_blind=instruction) and without vision
# (data.train_blind=vision), and evaluates each as trained on val_seen and
# val_unseen. Otherwise as il.yaml: same model, optimizer and evaluation.
run:
  name: il_r2r
  seed: 1
  threads: 2
data:
  dir: data/r2r
  generate_preset: r2r
  eval_splits: [val_seen, val_unseen]
env:
  scenes_dir: data/r2r/scenes
transport:
  backend: memory
actors:
  in_process: 2
  envs: 8
  threads: 1
pretrain:
  updates: 2400
  instructions_per_update: 16
  lr: 0.001
  finetune_lr: 0.0001
learner:
  method: il
  updates: 0
