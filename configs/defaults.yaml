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
model:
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
    # AdamW peak learning rate
    lr: 0.0003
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
    # Linear warmup steps
    warmup_steps: 100
    # Steps of the cosine schedule
    total_steps: 10000
    # Cosine floor as a fraction of lr
    min_lr_ratio: 0.1
