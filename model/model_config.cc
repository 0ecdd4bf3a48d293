#include "model/model_config.h"

namespace budvln::model {

const config::Section<ModelConfig>& ModelConfigSection() {
  using C = ModelConfig;
  static const auto* section =
      &(new config::Section<C>("model"))
           ->Key("inputs", &C::inputs,
                 "What the policy sees: rgb, depth (normalised to [0, 1] by render.max_depth_m) "
                 "or rgbd (both, as four channels of one CNN)",
                 {std::nullopt, std::nullopt, {"rgb", "depth", "rgbd"}})
           .Key("image_height", &C::image_height, "Frame height in pixels", {4, 1024})
           .Key("image_width", &C::image_width, "Frame width in pixels", {4, 1024})
           .Key("conv_channels", &C::conv_channels, "Output channels of each conv layer", {1, 1024})
           .Key("conv_kernel", &C::conv_kernel, "Conv kernel size (padding kernel/2)", {1, 11})
           .Key("conv_stride", &C::conv_stride, "Conv stride", {1, 4})
           .Key("feature_dim", &C::feature_dim, "Per-frame feature size", {1, 8192})
           .Key("rgb_encoder.onnx", &C::rgb_encoder_onnx,
                "Frozen pretrained RGB encoder (ONNX file) replacing the CNN; empty: none")
           .Key("rgb_encoder.size", &C::rgb_encoder_size,
                "Side of the encoder's square input (frames are resized); 0: the frame's size",
                {0, 1024})
           .Key("rgb_encoder.mean", &C::rgb_encoder_mean,
                "Per-channel mean subtracted from [0, 1] RGB values", {-10.0, 10.0})
           .Key("rgb_encoder.std", &C::rgb_encoder_std,
                "Per-channel divisor after the mean is subtracted", {1e-6, 100.0})
           .Key("rgb_encoder.output", &C::rgb_encoder_output,
                "The encoder layer whose output are the features; empty: the network's output")
           .Key("vocab_size", &C::vocab_size, "Instruction vocabulary size", {2, 1000000})
           .Key("max_instruction_tokens", &C::max_instruction_tokens,
                "Longest instruction (tokens) accepted", {1, 4096})
           .Key("embed_dim", &C::embed_dim, "Token embedding size", {1, 4096})
           .Key("instruction_hidden", &C::instruction_hidden,
                "Hidden size of each direction of the instruction BiGRU", {1, 4096})
           .Key("action_embed_dim", &C::action_embed_dim, "Previous-action embedding size",
                {1, 1024})
           .Key("state_hidden", &C::state_hidden, "Hidden size of the step GRU", {1, 8192})
           .Key("attention_dim", &C::attention_dim, "Query/key size of the attention", {1, 4096})
           .Key("head_hidden", &C::head_hidden, "Hidden size of the action head", {1, 8192})
           .Key("lora_rank", &C::lora_rank, "LoRA adapter rank (0: no adapters)", {0, 1024})
           .Key("lora_alpha", &C::lora_alpha, "LoRA scale numerator (scale = alpha / rank)",
                {0.0, 1e6})
           .Key("lora_targets", &C::lora_targets,
                "Linear maps that get LoRA adapters (visual.fc, instr_gru.{fwd,bwd}.{ih,hh}, "
                "state_gru.{ih,hh}, attn.q, attn.k, head.fc1, head.fc2)")
           .Key("frozen_groups", &C::frozen_groups,
                "Parameter groups not trained (visual, instruction, state, head, lora)")
           .Key("init_seed", &C::init_seed, "Seed of the parameter initialisation", {0, 1e18})
           .Key("optim.beta1", &C::beta1, "AdamW beta1", {0.0, 0.999999})
           .Key("optim.beta2", &C::beta2, "AdamW beta2", {0.0, 0.999999999})
           .Key("optim.eps", &C::adam_eps, "AdamW epsilon", {1e-20, 1.0})
           .Key("optim.weight_decay", &C::weight_decay, "Decoupled weight decay (matrices only)",
                {0.0, 10.0})
           .Key("optim.grad_clip_norm", &C::grad_clip_norm,
                "Clip the global gradient L2 norm to this (0: off)", {0.0, 1e9})
           .Key("optim.lr_schedule", &C::lr_schedule, "Learning-rate schedule",
                {std::nullopt, std::nullopt, {"constant", "warmup", "cosine"}})
           .Key("optim.warmup_steps", &C::warmup_steps,
                "Linear warmup steps (each phase takes at most a tenth of its updates)", {0, 1e9})
           .Key("optim.min_lr_ratio", &C::min_lr_ratio, "Cosine floor as a fraction of lr",
                {0.0, 1.0});
  return *section;
}

}  // namespace budvln::model
