#include "model/vmath.h"

// See gemm.cc: GCC 12's false uninitialized warnings inside AVX-512 intrinsics.
#if defined(__GNUC__) && !defined(__clang__)  // clang has no such warning
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wignored-attributes"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace budvln::model {
namespace {

using Packet = Eigen::internal::packet_traits<float>::type;
constexpr int64_t kLanes = Eigen::internal::unpacket_traits<Packet>::size;

// f applied to every packet of x; the last partial packet through a padded copy.
template <typename F>
void ForEachPacket(float* x, int64_t n, F f) {
  int64_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    Eigen::internal::pstoreu(x + i, f(Eigen::internal::ploadu<Packet>(x + i)));
  }
  if (i < n) {
    float tail[kLanes] = {};
    std::copy(x + i, x + n, tail);
    Eigen::internal::pstoreu(tail, f(Eigen::internal::ploadu<Packet>(tail)));
    std::copy(tail, tail + (n - i), x + i);
  }
}

}  // namespace

template <>
void TanhInPlace<float>(float* x, int64_t n) {
  ForEachPacket(x, n, [](const Packet& p) { return Eigen::internal::ptanh(p); });
}

template <>
void SigmoidInPlace<float>(float* x, int64_t n) {
  const Eigen::internal::scalar_logistic_op<float> logistic;
  ForEachPacket(x, n, [&](const Packet& p) { return logistic.packetOp(p); });
}

template <>
void TanhInPlace<double>(double* x, int64_t n) {
  for (int64_t i = 0; i < n; ++i) x[i] = std::tanh(x[i]);
}

template <>
void SigmoidInPlace<double>(double* x, int64_t n) {
  for (int64_t i = 0; i < n; ++i) x[i] = 1.0 / (1.0 + std::exp(-x[i]));
}

}  // namespace budvln::model
