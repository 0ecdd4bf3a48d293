// Categorical distributions over a row of logits: sampling with a
// temperature, entropy and exact KL, with their gradients w.r.t. the logits
// (the learner builds its losses from these).
//
// Thread safety: pure functions; the Rng is the caller's (one per env).
#pragma once

#include "core/rng.h"

namespace budvln::model {

// An action drawn from softmax(logits / temperature) by inverting the CDF at
// one rng->Uniform() draw (exactly one draw per call, so streams stay aligned).
// temperature == 0 means greedy: the first index of the maximum, no draw.
int SampleCategorical(int n, const float* logits, float temperature, Rng* rng);

// Index of the first maximum.
int Argmax(int n, const float* logits);

// The behaviour log-probabilities a rollout stores (core/records.h Step) for
// an action chosen at `temperature`: log_softmax(logits / temperature), and
// for greedy steps (temperature 0) the temperature-1 distribution.
void BehaviourLogProbs(int n, const float* logits, float temperature, float* logprobs);

// H(softmax(x)) = -sum p log p.
template <typename T>
T Entropy(int n, const T* logits);
// dx += dH * dH/dx = dH * (-p (log p + H)).
template <typename T>
void EntropyBackward(int n, const T* logits, T dH, T* dx);

// KL(p || q) = sum p (log p - log q), p = softmax(logits_p), q = softmax(logits_q).
template <typename T>
T KlDivergence(int n, const T* logits_p, const T* logits_q);
// dx_p += dKL * dKL/dlogits_p = dKL * p ((log p - log q) - KL); the reference
// q is treated as a constant.
template <typename T>
void KlDivergenceBackward(int n, const T* logits_p, const T* logits_q, T dKL, T* dx_p);

}  // namespace budvln::model
