// DaggerAggregate: DAgger's aggregated dataset (Ross et al. 2011, as VLN-CE
// runs it): the labelled trajectories of every iteration so far, retrained on
// for a number of epochs after each iteration.
//
//   iteration i:  actors roll out with beta = p^(i+1) (oracle acts with
//                 probability beta, else the policy), every visited state
//                 labelled with the oracle's action  -> Add()
//                 epochs x Epoch(seed, K): a seeded permutation of the whole
//                 aggregate in batches of K trajectories, one update each
//
// The aggregate is held within a memory budget counted in encoded bytes (the
// wire encoding of each rollout, transport/codec.h: the observations shipped
// plus actions and labels); when a new iteration would exceed it, the oldest
// trajectories are evicted first (VLN-CE keeps everything on disk in LMDB;
// here the learner's memory is the bound, and evictions are counted).
//
// Thread safety: not thread-safe; the learner's thread.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <string_view>
#include <vector>

#include "core/records.h"
#include "core/run_id.h"

namespace budvln::learner {

class DaggerAggregate {
 public:
  // `run`: the run whose rollouts it holds (their encoding names it).
  DaggerAggregate(size_t budget_bytes, const RunId& run);

  // Adds DAgger rollouts (kind kDagger; others are ignored) in order, then
  // evicts the oldest while over budget. A single rollout larger than the
  // budget is kept alone (the aggregate is never empty after an Add of one).
  void Add(const std::vector<Rollout>& rollouts);

  // One epoch: every rollout once, in an order drawn from `seed`, cut into
  // batches of at most `per_batch`.
  std::vector<std::vector<Rollout>> Epoch(uint64_t seed, int per_batch) const;

  size_t size() const { return items_.size(); }
  size_t bytes() const { return bytes_; }
  uint64_t evicted() const { return evicted_; }

  // The aggregate in one blob (for the run state) and back; Restore throws
  // Error naming `source` when the blob is truncated or a rollout is invalid.
  std::string Serialize() const;
  void Restore(std::string_view blob, const std::string& source);

 private:
  struct Item {
    Rollout rollout;
    size_t bytes;
  };
  void Evict();

  size_t budget_;
  RunId run_;
  std::deque<Item> items_;
  size_t bytes_ = 0;
  uint64_t evicted_ = 0;
};

}  // namespace budvln::learner
