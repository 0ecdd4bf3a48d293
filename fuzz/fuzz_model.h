// The policy whose checkpoints the checkpoint fuzz target reads and whose
// checkpoint budvln_fuzz_seeds writes as its seed: the tests' smallest policy
// with every layer (tests/model/tiny_config.h), so a checkpoint is a few kB.
#pragma once

#include "tiny_config.h"

namespace budvln::fuzz {

inline model::ModelConfig FuzzModel() { return model::testing::TinyConfig(); }

}  // namespace budvln::fuzz
