# The quickstart run: `budvln train --config configs/quickstart.yaml`.
# One process: the learner and actors.in_process actor threads meet over the
# in-memory transport (actors.external: false); the transport section is for
# `budvln learner` and `budvln actor` (scripts/launch-local), which meet over
# DDS (loopback profile). The quickstart dataset is generated into data.dir
# on the first run. Every key and its default: configs/defaults.yaml.
run:
  name: quickstart
  seed: 1
  threads: 2
data:
  dir: data/quickstart
  generate_preset: quickstart
  eval_splits: [val_unseen]
  eval_untrained: true
env:
  scenes_dir: data/quickstart/scenes
transport:
  backend: dds
  profile: loopback
  domain_id: 42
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
  method: budvln
  updates: 150
  instructions_per_update: 8
  group_size: 4
  temperature: 0.4
