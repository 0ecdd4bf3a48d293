run:
  # Name of the run: its directory is <root>/<name>
  name: quickstart
  # Directory that holds run directories
  root: runs
  # Master seed; every random stream derives from it
  seed: 1
  # CPU threads the whole process may use (learner and actors together)
  threads: 2
  # Terminal log level
  log_level: info
transport:
  # How processes meet: dds (Fast DDS) or memory (one process only)
  backend: dds
  # DDS domain id (runs sharing one are kept apart by their run partitions)
  domain_id: 0
  # DDS participant profile: default (UDP + SHM, multicast discovery) or loopback (127.0.0.1 only)
  profile: default
  # DDS XML profiles replacing the built-in configs/dds/budvln.xml (empty: built-in or FASTRTPS_DEFAULT_PROFILES_FILE)
  profiles_file: ""
  # IPv4 addresses DDS may use for UDP (empty: the profile's choice)
  interfaces: []
  # IP:port of Fast DDS discovery servers (`fastdds discovery -i K`, K = position in this list); empty: the profile's discovery (multicast by default)
  discovery_servers: []
  # Hosts to discover by unicast: IP (all participant slots) or IP:port
  initial_peers: []
  # Use shared memory between processes of one host (DDS data-sharing, SHM); false: UDP only, immune to processes killed with SIGKILL holding its locks
  shared_memory: true
  # Remove the Fast DDS shared-memory files (/dev/shm) of processes that ended without closing them (killed), when a transport opens and closes
  clean_dead_shm: true
security:
  # DDS Security: authenticated participants, encrypted topics, access control
  enabled: false
  # Directory made by `budvln security init DIR`
  dir: ""
  # Identity of actor participants (DIR/identities/<identity>); the learner's is 'learner'
  identity: actor-1
model:
  # What the policy sees: rgb, depth (normalised to [0, 1] by render.max_depth_m) or rgbd (both, as four channels of one CNN)
  inputs: rgb
  # Frame height in pixels
  image_height: 64
  # Frame width in pixels
  image_width: 64
  # Output channels of each conv layer
  conv_channels: [16, 32, 32, 32]
  # Conv kernel size (padding kernel/2)
  conv_kernel: 3
  # Conv stride
  conv_stride: 2
  # Per-frame feature size
  feature_dim: 256
  rgb_encoder:
    # Frozen pretrained RGB encoder (ONNX file) replacing the CNN; empty: none
    onnx: ""
    # Side of the encoder's square input (frames are resized); 0: the frame's size
    size: 0
    # Per-channel mean subtracted from [0, 1] RGB values
    mean: [0.485, 0.456, 0.406]
    # Per-channel divisor after the mean is subtracted
    std: [0.229, 0.224, 0.225]
    # The encoder layer whose output are the features; empty: the network's output
    output: ""
  # Instruction vocabulary size
  vocab_size: 2504
  # Longest instruction (tokens) accepted
  max_instruction_tokens: 200
  # Token embedding size
  embed_dim: 64
  # Hidden size of each direction of the instruction BiGRU
  instruction_hidden: 64
  # Previous-action embedding size
  action_embed_dim: 32
  # Hidden size of the step GRU
  state_hidden: 256
  # Query/key size of the attention
  attention_dim: 128
  # Hidden size of the action head
  head_hidden: 256
  # LoRA adapter rank (0: no adapters)
  lora_rank: 0
  # LoRA scale numerator (scale = alpha / rank)
  lora_alpha: 16.0
  # Linear maps that get LoRA adapters (visual.fc, instr_gru.{fwd,bwd}.{ih,hh}, state_gru.{ih,hh}, attn.q, attn.k, head.fc1, head.fc2)
  lora_targets: [state_gru.ih, state_gru.hh, attn.q, head.fc1, head.fc2]
  # Parameter groups not trained (visual, instruction, state, head, lora)
  frozen_groups: []
  # Seed of the parameter initialisation
  init_seed: 1
  optim:
    # AdamW beta1
    beta1: 0.9
    # AdamW beta2
    beta2: 0.999
    # AdamW epsilon
    eps: 1e-08
    # Decoupled weight decay (matrices only)
    weight_decay: 0.01
    # Clip the global gradient L2 norm to this (0: off)
    grad_clip_norm: 1.0
    # Learning-rate schedule
    lr_schedule: cosine
    # Linear warmup steps (each phase takes at most a tenth of its updates)
    warmup_steps: 100
    # Cosine floor as a fraction of lr
    min_lr_ratio: 0.1
env:
  # MOVE_FORWARD step length (m)
  forward_step_m: 0.25
  # TURN_LEFT / TURN_RIGHT angle (degrees)
  turn_deg: 15.0
  # Actions per episode, STOP included; running out is a failure
  max_steps: 500
  # Success and oracle success need distance_to_goal below this (m, strict)
  success_distance_m: 3.0
  # Distance threshold d_th of nDTW (m)
  ndtw_threshold_m: 3.0
  # The oracle calls STOP within this geodesic distance of the goal (m)
  oracle_stop_radius_m: 0.5
  # Waypoint-following oracle: switch to the next waypoint within this (m)
  oracle_waypoint_radius_m: 0.4
  # Directory that dataset scene_id paths are relative to
  scenes_dir: data/scenes
  # How a scene file's coordinates map to the world (Y up): habitat (its stage config, else a bare .glb is Z up; our own scenes as they are), y_up, z_up
  scene_frame: habitat
  # instruction_tokens are zero padded (or cut) to this length
  max_instruction_tokens: 200
  navmesh:
    # Recast cell size (m)
    cell_size_m: 0.05
    # Recast cell height (m)
    cell_height_m: 0.2
    # Agent cylinder height (m)
    agent_height_m: 1.5
    # Agent cylinder radius; the navmesh is eroded by it (m)
    agent_radius_m: 0.1
    # Highest step the agent climbs (m)
    agent_max_climb_m: 0.2
    # Steepest walkable slope (degrees)
    agent_max_slope_deg: 45.0
    # Regions smaller than this squared are removed (cells)
    region_min_size: 20.0
    # Regions smaller than this squared are merged (cells)
    region_merge_size: 20.0
    # Longest polygon edge (m)
    edge_max_len_m: 12.0
    # Contour simplification error (cells)
    edge_max_error: 1.3
    # Vertices per polygon
    verts_per_poly: 6
    # Detail mesh sample spacing (cells)
    detail_sample_dist: 6.0
    # Detail mesh height error (cell heights)
    detail_sample_max_error: 1.0
    # Where a scene's navmesh comes from: auto (habitat-sim's <stem>.navmesh beside the scene if there is one, else built and cached), habitat (that file, required), build (always built; a habitat file is never overwritten)
    source: auto
render:
  # Renderer: embree (ray caster, the fast one) or osmesa (llvmpipe rasterizer)
  backend: embree
  # Image width (pixels)
  width: 64
  # Image height (pixels)
  height: 64
  # Horizontal field of view (degrees); the vertical one follows the aspect
  hfov_deg: 90.0
  # Camera height above the agent's feet (m)
  camera_height_m: 1.25
  # Near clipping plane (m)
  near_m: 0.05
  # Depth is clipped to [0, max_depth_m]; empty pixels read max_depth_m
  max_depth_m: 10.0
  # Ambient light level
  ambient: 0.35
  # Intensity of each room's ceiling light (Lambert)
  light_intensity: 0.8
  # Light falloff k in 1 / (1 + k d^2) (1/m^2); 0 disables it
  light_falloff: 0.04
  # Distance of a room's light below the ceiling centre (m)
  light_drop_m: 0.2
  # Colour where no geometry is seen, [r, g, b] in 0..255
  background_rgb: [0, 0, 0]
  # llvmpipe threads per OSMesa context (0: draw in the calling thread)
  osmesa_raster_threads: 0
gen:
  # Fewest rooms of a house, hallway included
  min_rooms: 4
  # Most rooms of a house, hallway included
  max_rooms: 10
  # Layouts tried per house before generation fails
  max_house_attempts: 20
  # Shortest start-to-goal geodesic distance (m)
  min_geodesic_m: 5.0
  # Longest start-to-goal geodesic distance (m)
  max_geodesic_m: 20.0
  # Path lengths are drawn from a normal law with this mean (m)
  target_geodesic_mean_m: 11.0
  # ... and this standard deviation (m)
  target_geodesic_sd_m: 3.0
  # Goals tried per path; the one closest to the drawn length wins
  goal_candidates: 40
  # Spacing of reference-path waypoints along the geodesic path (m)
  waypoint_spacing_m: 2.5
  # Instructions (episodes) per path
  instructions_per_path: 3
  # Share of instructions in the long, step-by-step (RxR-like) style
  rxr_fraction: 0.0
  # Landmarks farther than this from the path are never named (m)
  landmark_max_distance_m: 4.5
  # A stopping landmark lies within this distance of the goal (m)
  stop_landmark_max_distance_m: 2.5
  # oneTBB workers for generation (the output never depends on it)
  threads: 2
  preset:
    quickstart:
      # Houses of the train (and val_seen) split
      train_houses: 30
      # Episodes of the train split
      train_episodes: 600
      # Episodes of val_seen (new paths in train houses)
      val_seen_episodes: 99
      # Held-out houses of val_unseen
      val_unseen_houses: 6
      # Episodes of val_unseen
      val_unseen_episodes: 100
      # Held-out houses of test
      test_houses: 6
      # Episodes of test
      test_episodes: 100
    r2r:
      # Houses of the train (and val_seen) split
      train_houses: 61
      # Episodes of the train split
      train_episodes: 10819
      # Episodes of val_seen (new paths in train houses)
      val_seen_episodes: 778
      # Held-out houses of val_unseen
      val_unseen_houses: 11
      # Episodes of val_unseen
      val_unseen_episodes: 1839
      # Held-out houses of test
      test_houses: 18
      # Episodes of test
      test_episodes: 3408
    tiny:
      # Houses of the train (and val_seen) split
      train_houses: 3
      # Episodes of the train split
      train_episodes: 30
      # Episodes of val_seen (new paths in train houses)
      val_seen_episodes: 6
      # Held-out houses of val_unseen
      val_unseen_houses: 2
      # Episodes of val_unseen
      val_unseen_episodes: 12
      # Held-out houses of test
      test_houses: 1
      # Episodes of test
      test_episodes: 6
actors:
  # Actors that `budvln train` runs as threads of its own process
  in_process: 2
  # false: `budvln train` and its in-process actors meet over an in-memory transport private to the process (no network; transport.* unused); true: over transport.*, so `budvln actor` processes can join the run too
  external: false
  # The run a `budvln actor` process serves: the learner's run.name or its 32-hex run id (both printed by `budvln learner`); empty: the first learner heard on the domain. An actor never switches runs
  join: ""
  # How long `budvln actor` waits to hear the learner of the run it joins (0: forever)
  join_wait_seconds: 0.0
  # M: env copies per actor, stepped with one batched policy call
  envs: 8
  # Threads per actor (render, env stepping, inference)
  threads: 1
  # Rows per batched policy call; envs are stepped in blocks of this size so results do not depend on actors.envs
  inference_block: 8
  # Idle env copies sample members of another copy's GRPO group (same rollouts, shorter rounds)
  help_groups: true
  # Interval of status heartbeats
  heartbeat_seconds: 1.0
  # How long an idle actor waits for a task before checking other topics
  task_wait_seconds: 0.05
  triggers:
    # Off-track: distance to the reference path (m) beyond which a step offends (the paper: 3.0)
    off_track_distance_m: 3.0
    # Off-track: heading error (degrees) beyond which a step offends (the paper: 120)
    max_heading_error_deg: 120.0
    # Off-track fires after more than this many consecutive offending steps (the paper gives none; the public code fires on the 8th; 10 is ours, kept from the runs of docs/results.md: a turn-around of 12 steps offends on 4)
    off_track_patience: 10
    # Progress stall: steps without reaching a new reference waypoint (the paper: 60)
    stall_steps: 60
    # Goal radius for premature and forced stop (m)
    success_distance_m: 3.0
    # Forced stop: steps inside the goal zone without STOP (the paper: a grace period, no length; the public code: 7 + 5; 25 is ours: on the r2r preset's train split the reference path itself takes a median of 13 actions within 3 m of the goal before its STOP and 75% take 12 or more, docs/design.md)
    forced_stop_grace_steps: 25
    # A reference point counts as reached within this distance (m)
    waypoint_reached_m: 1.0
    # Off-track: a heading error offends only farther than this from the reference path (m); 0: anywhere (the paper's rule; the public code: 3.0, which with off_track_distance_m 3.0 leaves the distance alone deciding)
    heading_guard_m: 0.0
    # Off-track may fire within success_distance_m of the goal (the paper's rule has no exception; the public code: false, leaving the goal zone to the stop triggers)
    off_track_in_goal_zone: true
    # Progress along the reference path: reached, a point counts within waypoint_reached_m (the paper: waypoints visited); nearest, the index of the reference point nearest the agent in the horizontal plane (the public code). The stall trigger and the rollback anchor follow it
    progress: reached
learner:
  # Training method: il, dagger, budvln, rect_only, grpo_only
  method: budvln
  # K: instructions (tasks) per optimizer step
  instructions_per_update: 8
  # G: trajectories of a GRPO group, probe included
  group_size: 4
  # Sampling temperature of group members (the paper: 0.4; the public code: 0.5); the actors record every member's behaviour log-probabilities, the greedy probe's too, at it
  temperature: 0.4
  # Rollouts older than current - lag versions are dropped (0: synchronous rounds)
  max_policy_lag: 0
  # Trajectories per forward/backward chunk
  max_batch_trajectories: 32
  # An update whose gradient norm exceeds this is rejected
  explode_grad_norm: 1000.0
  # GRPO reward: C_succ
  success_bonus: 2.0
  # GRPO reward: lambda (weight of SPL)
  spl_weight: 1.0
  # GRPO reward: C_dist per metre of remaining geodesic distance
  distance_cost: 0.16666666666666666
  # GRPO clipped surrogate epsilon
  clip_epsilon: 0.2
  # GRPO: weight of KL(pi || pi_ref)
  kl_beta: 0.04
  # GRPO: weight of an entropy bonus, the loss minus entropy_coef * the policy's entropy per step (paper: none, 0; the public code: 0.02)
  entropy_coef: 0.0
  # GRPO: temperature of both policies in the ratio rho = pi(a) / pi_behaviour(a); 0: the temperature the group was sampled at (learner.temperature), at which the actors record the behaviour log-probabilities, so rho = 1 before the first step; another value converts the recorded ones exactly (the paper does not say; the public code uses none, i.e. 1, with placeholder behaviour values)
  ratio_temperature: 0.0
  # GRPO: temperature of both policies in KL(pi || pi_ref) (1: the policies themselves, as the paper writes it; the public code has no KL term)
  kl_temperature: 1.0
  # Rectification loss scale alpha (paper: 1.0; the public code has none)
  rect_alpha: 1.0
  # Rectification: weight of the first oracle step after the rollback point, w_t = max(rect_floor, rect_start * rect_decay^t) (paper: 1.0; the public code's scripts: 1.0)
  rect_start: 1.0
  # Rectification weight decay per step from the rollback point (the paper decays exponentially but gives no rate: 0.95 is ours; the public code decays from its start weight to 1.0 at the last step, so with its start of 1.0 every weight is 1)
  rect_decay: 0.95
  # Rectification: the least weight of a continuation step (paper: none, 0; the public code's weights end at 1.0)
  rect_floor: 0.0
  # Rectification: weight of the oracle's STOP step; negative: its decayed weight like any other step (the paper's rule, kept: with decay 0.95 a STOP 40 steps after the rollback weighs 0.13; the public code gives it the last weight, 1.0)
  rect_stop_weight: -1.0
  # Rectification: sum the weighted terms (paper Eq. 7) or take their mean over the continuation's steps (the public code averages)
  rect_combine: sum
  # IL/DAgger: weight of steps where the expert action changes
  inflection_weight: 3.2
  # DAgger: beta = p^(i+1) at iteration i = 0, 1, ... (the oracle acts with probability beta; p = 0.75 as VLN-CE, which uses p^i: its iteration 0 collects pure expert data, which the IL checkpoint fine-tuning starts from was already trained on, so here iteration 0 mixes in the policy)
  dagger_p: 0.75
  # DAgger: who labels every visited state and acts with probability beta: goal, the shortest path to the goal from where the agent is (VLN-CE's DAgger), or waypoints, the oracle that follows the reference path's remaining waypoints first (with beta = 1 it reproduces the demonstrations)
  dagger_expert: goal
  # DAgger: iterations (collect, aggregate, retrain); learner.updates is not used
  dagger_iterations: 4
  # DAgger: episodes collected per iteration
  dagger_episodes_per_iteration: 64
  # DAgger: training epochs over the aggregate after each iteration (batches of learner.instructions_per_update trajectories)
  dagger_epochs: 2
  # DAgger: memory budget of the aggregated dataset (MB, encoded rollouts; the oldest are evicted beyond it)
  dagger_memory_mb: 2048
  # Optimizer steps of the fine-tuning run
  updates: 100
  # Updates between weight broadcasts
  publish_every: 1
  # Updates between evaluations (0: evaluate only at the end)
  eval_every: 0
  # Updates between run checkpoints (the run state --resume continues from)
  checkpoint_every: 25
  # A task not answered within this is re-issued
  lease_seconds: 120.0
  # An actor silent this long is gone: its tasks are re-issued at once (keep above actors.heartbeat_seconds)
  actor_timeout_seconds: 10.0
  # A round of `budvln train`/`pretrain`/`eval` with no live actor fails after this (`budvln learner` waits for actors as long as it takes)
  wait_for_actors_seconds: 60.0
pretrain:
  # IL optimizer steps of the pretraining phase
  updates: 150
  # Demonstrations per IL update
  instructions_per_update: 16
  # Learning rate of the pretraining phase
  lr: 0.001
  # Learning rate of the fine-tuning phase
  finetune_lr: 0.0001
  # Freeze the visual encoder when fine-tuning (actors then ship features)
  freeze_visual_in_finetune: true
  # Start from this checkpoint (e.g. another run's pretrained.ckpt) instead of pretraining ('' = pretrain)
  checkpoint: ""
  # Updates between evaluations of data.eval_splits while pretraining, to see where IL stops improving (0: none; the pretrained weights are evaluated anyway)
  eval_every: 0
data:
  # Dataset root (<dir>/<split>/<split>.json.gz)
  dir: data/quickstart
  # Preset `budvln train` generates into data.dir when it is missing ('' = never)
  generate_preset: quickstart
  # Splits evaluated at the end of a run
  eval_splits: [val_unseen]
  # Evaluate at most this many episodes per split (0: all)
  eval_max_episodes: 0
  # Also evaluate the untrained policy before pretraining (a table row)
  eval_untrained: false
  # Evaluate without the instruction (every word unknown) or without vision (grey frames), to measure what the agent relies on (none, instruction, vision)
  eval_blind: none
  # Train (and evaluate) without the instruction or without vision: a unimodal baseline (none, instruction, vision)
  train_blind: none
