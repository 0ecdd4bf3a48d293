// Element-wise activations over arrays, vectorised: the GRU's gates.
//
// Every element goes through the same SIMD code (Eigen's packet
// approximations for float, the tail copied into a padded packet), so an
// element's result depends on its value only: not on n, on its position or on
// the pointer's alignment. That is what keeps inference and training, and any
// thread count, bitwise equal. float: Eigen's rational approximations (about
// 2.5e-7 absolute error against tanh / the logistic function); double (the
// gradient checks): std::tanh and 1 / (1 + exp(-x)).
//
// Thread safety: pure functions; concurrent calls must not share `x`.
#pragma once

#include <cstdint>

namespace budvln::model {

template <typename T>
void TanhInPlace(T* x, int64_t n);
template <typename T>
void SigmoidInPlace(T* x, int64_t n);

}  // namespace budvln::model
