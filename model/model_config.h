// ModelConfig: the sizes of the policy, its LoRA adapters and frozen groups,
// and the optimizer's settings; bound to the config keys "model.*".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/config.h"

namespace budvln::model {

struct ModelConfig {
  // What the policy sees of each frame: "rgb", "depth" or "rgbd" (RGB and
  // depth stacked as four channels of one CNN).
  std::string inputs = "rgb";
  bool uses_rgb() const { return inputs != "depth"; }
  bool uses_depth() const { return inputs != "rgb"; }
  int input_channels() const { return (uses_rgb() ? 3 : 0) + (uses_depth() ? 1 : 0); }
  // Visual encoder: a CNN over the frames (CHW floats in [0, 1]: RGB / 255,
  // then normalised depth), trained.
  int image_height = 64;
  int image_width = 64;
  std::vector<int> conv_channels = {16, 32, 32, 32};
  int conv_kernel = 3;  // padding kernel / 2
  int conv_stride = 2;
  int feature_dim = 256;  // per-frame feature (what a frozen encoder ships)
  // A frozen pretrained RGB encoder (model/onnx_encoder.h) in place of the
  // CNN above: its features feed the state GRU directly, and feature_dim and
  // encoder_hash are set from the file by ResolveEncoders().
  std::string rgb_encoder_onnx;  // empty: the CNN
  int rgb_encoder_size = 0;      // square input side; 0: the frame's size
  std::vector<double> rgb_encoder_mean = {0.485, 0.456, 0.406};
  std::vector<double> rgb_encoder_std = {0.229, 0.224, 0.225};
  std::string rgb_encoder_output;  // layer whose output are the features; empty: the last
  uint64_t encoder_hash = 0;       // not a key: the encoder file's hash (ResolveEncoders)
  // Instruction encoder.
  int vocab_size = 2504;
  int max_instruction_tokens = 200;
  int embed_dim = 64;
  int instruction_hidden = 64;  // per direction of the BiGRU
  // State and head.
  int action_embed_dim = 32;
  int state_hidden = 256;
  int attention_dim = 128;
  int head_hidden = 256;
  // LoRA adapters on the named linear maps (rank 0: none).
  int lora_rank = 0;
  double lora_alpha = 16.0;
  std::vector<std::string> lora_targets = {"state_gru.ih", "state_gru.hh", "attn.q", "head.fc1",
                                           "head.fc2"};
  // Parameter groups the optimizer leaves alone: visual, instruction, state,
  // head, lora.
  std::vector<std::string> frozen_groups = {};
  uint64_t init_seed = 1;
  // AdamW and the shape of the learning-rate schedule. The peak rate and the
  // schedule's length are the training phase's (pretrain.lr,
  // pretrain.finetune_lr, its number of updates), given to AdamWOptionsFrom.
  double beta1 = 0.9;
  double beta2 = 0.999;
  double adam_eps = 1e-8;
  double weight_decay = 0.01;
  double grad_clip_norm = 1.0;  // 0: no clipping
  std::string lr_schedule = "cosine";
  int warmup_steps = 100;
  double min_lr_ratio = 0.1;  // cosine floor, as a fraction of lr
};

const config::Section<ModelConfig>& ModelConfigSection();

}  // namespace budvln::model
