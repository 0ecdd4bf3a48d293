// The parameters of a model as one buffer in a layout-independent order: every
// tensor in registration order, whatever the trainable flags (a ParamStore's
// own slab puts trainable groups first, so two stores with different frozen
// groups lay out the same values differently). This is what the learner
// broadcasts as Weights::parameters, with ArchHash() as the architecture hash,
// so actors need not freeze the same groups as the learner.
//
// Thread safety: pure functions; Unpack needs exclusive access to `params`.
#pragma once

#include <span>
#include <vector>

#include "model/params.h"

namespace budvln::model {

// Writes params->size() values into *out (resized).
void PackCanonical(const ParamStore<float>& params, std::vector<float>* out);

// Reads them back. Throws Error when `values` has the wrong size.
void UnpackCanonical(std::span<const float> values, ParamStore<float>* params);

}  // namespace budvln::model
