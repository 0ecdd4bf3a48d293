// The policy whose checkpoints the checkpoint fuzz target reads and whose
// checkpoint budvln_fuzz_seeds writes as its seed: every layer of the
// default model, at sizes that keep a checkpoint a few kB (every input fast).
#pragma once

#include "model/model_config.h"

namespace budvln::fuzz {

inline model::ModelConfig FuzzModel() {
  model::ModelConfig c;
  c.image_height = 12;
  c.image_width = 10;
  c.conv_channels = {4, 6};
  c.feature_dim = 8;
  c.vocab_size = 30;
  c.max_instruction_tokens = 12;
  c.embed_dim = 5;
  c.instruction_hidden = 4;
  c.action_embed_dim = 3;
  c.state_hidden = 7;
  c.attention_dim = 6;
  c.head_hidden = 9;
  return c;
}

}  // namespace budvln::fuzz
