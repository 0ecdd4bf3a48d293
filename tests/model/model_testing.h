// Helpers of the model tests: finite-difference gradient checks (in double),
// small policy configs and random padded batches.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/rng.h"
#include "model/model_config.h"
#include "model/policy.h"
#include "tiny_config.h"

namespace budvln::model::testing {

inline std::vector<double> RandomVector(Rng* rng, size_t n, double scale = 1.0) {
  std::vector<double> v(n);
  for (double& x : v) x = rng->Uniform(-scale, scale);
  return v;
}

// Compares grad[i] with the central difference (loss(x+h) - loss(x-h)) / 2h
// for up to max_checks coordinates of x (spread over the whole range).
// Tolerance: |analytic - numeric| <= tol * max(1, |analytic|, |numeric|).
inline void ExpectGradient(const char* what, double* x, int64_t n, const double* grad,
                           const std::function<double()>& loss, int max_checks = 40,
                           double tol = 1e-6, double h = 1e-5) {
  ASSERT_GT(n, 0) << what;
  const int64_t stride = std::max<int64_t>(1, n / max_checks);
  int checked = 0;
  for (int64_t i = (n > max_checks ? stride / 2 : 0); i < n; i += stride) {
    const double keep = x[i];
    x[i] = keep + h;
    const double up = loss();
    x[i] = keep - h;
    const double down = loss();
    x[i] = keep;
    const double numeric = (up - down) / (2 * h);
    const double scale = std::max({1.0, std::abs(grad[i]), std::abs(numeric)});
    EXPECT_LE(std::abs(grad[i] - numeric), tol * scale)
        << what << "[" << i << "]: analytic " << grad[i] << " numeric " << numeric;
    ++checked;
  }
  EXPECT_GT(checked, 0) << what;
}

// A random padded batch (time-major), owning its arrays.
template <typename T>
struct OwnedBatch {
  std::vector<int32_t> lengths, actions, tokens;
  std::vector<T> pixels, features;
  TrajectoryBatch<T> view;
};

template <typename T>
OwnedBatch<T> RandomBatch(const ModelConfig& c, int T_len, const std::vector<int32_t>& lengths,
                          uint64_t seed, bool features = false, int token_stride = 10) {
  Rng rng(seed);
  OwnedBatch<T> o;
  const int B = static_cast<int>(lengths.size());
  o.lengths = lengths;
  o.actions.resize(size_t(T_len) * B);
  for (auto& a : o.actions) a = static_cast<int32_t>(rng.UniformInt(kNumActions));
  o.tokens.assign(size_t(B) * token_stride, 0);
  for (int b = 0; b < B; ++b) {
    const int n = 1 + static_cast<int>(rng.UniformInt(token_stride));
    for (int i = 0; i < n; ++i) {
      o.tokens[size_t(b) * token_stride + i] =
          1 + static_cast<int32_t>(rng.UniformInt(c.vocab_size - 1));
    }
  }
  const int64_t rows = int64_t{T_len} * B;
  if (features) {
    o.features.resize(rows * c.feature_dim);
    for (auto& v : o.features) v = static_cast<T>(rng.Uniform());
    o.view.obs.features = o.features.data();
  } else {
    o.pixels.resize(rows * c.input_channels() * c.image_height * c.image_width);
    for (auto& v : o.pixels) v = static_cast<T>(rng.Uniform());
    o.view.obs.pixels = o.pixels.data();
  }
  o.view.T_len = T_len;
  o.view.B = B;
  o.view.lengths = o.lengths.data();
  o.view.actions = o.actions.data();
  o.view.tokens = o.tokens.data();
  o.view.token_stride = token_stride;
  return o;
}

}  // namespace budvln::model::testing
