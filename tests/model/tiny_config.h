// The smallest policy with every layer of the default one: small enough for
// finite differences in double, and for the checkpoint fuzz target's inputs
// (fuzz/checkpoint_fuzz.cc). Header-only, no test framework.
#pragma once

#include "model/model_config.h"

namespace budvln::model::testing {

inline ModelConfig TinyConfig() {
  ModelConfig c;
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

}  // namespace budvln::model::testing
