#include "model/weights_io.h"

#include <algorithm>

#include "core/error.h"

namespace budvln::model {

void PackCanonical(const ParamStore<float>& params, std::vector<float>* out) {
  out->resize(static_cast<size_t>(params.size()));
  float* dst = out->data();
  for (size_t i = 0; i < params.tensors().size(); ++i) {
    const int64_t n = params.tensors()[i].size;
    std::copy_n(params.data(static_cast<int>(i)), n, dst);
    dst += n;
  }
}

void UnpackCanonical(std::span<const float> values, ParamStore<float>* params) {
  if (values.size() != static_cast<size_t>(params->size())) {
    Fail("weights have {} values, the model has {}", values.size(), params->size());
  }
  const float* src = values.data();
  for (size_t i = 0; i < params->tensors().size(); ++i) {
    const int64_t n = params->tensors()[i].size;
    std::copy_n(src, n, params->data(static_cast<int>(i)));
    src += n;
  }
}

}  // namespace budvln::model
