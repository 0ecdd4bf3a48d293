#include "model/distributions.h"

#include <cmath>
#include <vector>

#include "core/error.h"
#include "model/layers.h"

namespace budvln::model {

int Argmax(int n, const float* logits) {
  int best = 0;
  for (int j = 1; j < n; ++j) {
    if (logits[j] > logits[best]) best = j;
  }
  return best;
}

void BehaviourLogProbs(int n, const float* logits, float temperature, float* logprobs) {
  BUDVLN_CHECK_GE(temperature, 0.f);
  LogSoftmax<float>(n, logits, temperature == 0.f ? 1.f : temperature, logprobs);
}

int SampleCategorical(int n, const float* logits, float temperature, Rng* rng) {
  BUDVLN_CHECK_GE(temperature, 0.f);
  if (temperature == 0.f) return Argmax(n, logits);
  std::vector<double> x(logits, logits + n), p(n);
  Softmax<double>(n, x.data(), temperature, p.data());
  const double u = rng->Uniform();
  double cdf = 0;
  for (int j = 0; j < n; ++j) {
    cdf += p[j];
    if (u < cdf) return j;
  }
  // u is within rounding of 1: the last index with non-zero mass.
  for (int j = n - 1; j > 0; --j) {
    if (p[j] > 0) return j;
  }
  return 0;
}

template <typename T>
T Entropy(int n, const T* logits) {
  std::vector<T> lp(n);
  LogSoftmax<T>(n, logits, T(1), lp.data());
  T h = 0;
  for (int j = 0; j < n; ++j) h -= std::exp(lp[j]) * lp[j];
  return h;
}

template <typename T>
void EntropyBackward(int n, const T* logits, T dH, T* dx) {
  std::vector<T> lp(n);
  LogSoftmax<T>(n, logits, T(1), lp.data());
  T h = 0;
  for (int j = 0; j < n; ++j) h -= std::exp(lp[j]) * lp[j];
  for (int j = 0; j < n; ++j) dx[j] += dH * (-std::exp(lp[j]) * (lp[j] + h));
}

template <typename T>
T KlDivergence(int n, const T* logits_p, const T* logits_q) {
  std::vector<T> lp(n), lq(n);
  LogSoftmax<T>(n, logits_p, T(1), lp.data());
  LogSoftmax<T>(n, logits_q, T(1), lq.data());
  T kl = 0;
  for (int j = 0; j < n; ++j) kl += std::exp(lp[j]) * (lp[j] - lq[j]);
  return kl;
}

template <typename T>
void KlDivergenceBackward(int n, const T* logits_p, const T* logits_q, T dKL, T* dx_p) {
  std::vector<T> lp(n), lq(n);
  LogSoftmax<T>(n, logits_p, T(1), lp.data());
  LogSoftmax<T>(n, logits_q, T(1), lq.data());
  T kl = 0;
  for (int j = 0; j < n; ++j) kl += std::exp(lp[j]) * (lp[j] - lq[j]);
  for (int j = 0; j < n; ++j) dx_p[j] += dKL * std::exp(lp[j]) * ((lp[j] - lq[j]) - kl);
}

template float Entropy<float>(int, const float*);
template double Entropy<double>(int, const double*);
template void EntropyBackward<float>(int, const float*, float, float*);
template void EntropyBackward<double>(int, const double*, double, double*);
template float KlDivergence<float>(int, const float*, const float*);
template double KlDivergence<double>(int, const double*, const double*);
template void KlDivergenceBackward<float>(int, const float*, const float*, float, float*);
template void KlDivergenceBackward<double>(int, const double*, const double*, double, double*);

}  // namespace budvln::model
