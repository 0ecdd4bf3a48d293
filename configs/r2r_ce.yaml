# R2R-CE on Matterport3D, in habitat's folder layout (docs/real-data.md):
#
#   data/scene_datasets/mp3d/<scan>/<scan>.glb            the scans (and, from
#                                                         habitat, <scan>.navmesh)
#   data/datasets/R2R_VLNCE_v1-3_preprocessed/<split>/<split>.json.gz (+ _gt)
#
#   budvln train --config configs/r2r_ce.yaml
#
# The episodes' scene_id ("mp3d/<scan>/<scan>.glb") is relative to
# env.scenes_dir. Scene files are placed in the world by habitat's stage rules
# (a bare .glb is a Z-up Matterport mesh) and each scan's habitat .navmesh is
# used when it sits beside the .glb, so geodesic distances are those the
# episodes were made with. Motion and success rules are VLN-CE's, which are
# also budvln's defaults (0.25 m steps, 15 degree turns, 500 actions, success
# within 3 m). Every key and its default: configs/defaults.yaml.
run:
  name: r2r_ce
  seed: 1
  threads: 2
data:
  dir: data/datasets/R2R_VLNCE_v1-3_preprocessed
  generate_preset: ""
  eval_splits: [val_seen, val_unseen]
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
