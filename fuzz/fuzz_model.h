// The policy whose checkpoints the checkpoint fuzz target reads and whose
// checkpoint budvln_fuzz_seeds writes as its seed: the tests' smallest policy
// with every layer (tests/model/tiny_config.h), so a checkpoint is a few kB,
// and its variant seeing through a pretrained encoder.
#pragma once

#include "tiny_config.h"

namespace budvln::fuzz {

inline model::ModelConfig FuzzModel() { return model::testing::TinyConfig(); }

// The same policy fed by a pretrained encoder (no visual tensors; its
// checkpoints are format version 2, with the encoder's hash).
inline model::ModelConfig FuzzEncoderModel() {
  model::ModelConfig c = FuzzModel();
  c.rgb_encoder_onnx = "fuzz.onnx";
  c.encoder_hash = 0x5eed5eed5eed5eedull;
  return c;
}

}  // namespace budvln::fuzz
