// Workspace: the scratch memory of model calls, owned by the caller.
//
// The model is const while it computes (a Policy, its parameters, a layer's
// weights); every buffer a call writes besides its outputs and its Cache is
// in a Workspace the caller passes next to its Threads, the split MuJoCo
// makes between a const mjModel and the mjData that holds all working
// memory. A caller keeps one Workspace per stream of calls (an actor's
// inference loop, a learner's update loop) and reuses it: buffers are made
// on first use, grown when a shape needs more and never shrunk, so calls of
// a steady shape allocate nothing (fresh large buffers cost page faults
// that would otherwise dominate the small layers).
//
// A Workspace has two kinds of buffers: the call's own (caller()), used
// outside parallel loops, and one set per thread that runs a piece of a
// parallel loop (ThisThread()), so pieces that run at once never share one.
// Within a set, each buffer has one role, below, with one user at a time.
//
// Thread safety: a Workspace serves one model call at a time; during the
// call, its pieces may run on any threads of the call's Threads, each taking
// ThisThread(). A piece that holds a per-thread buffer must not start a
// parallel loop of the same Threads (a task taken up while it waits could
// run on the same thread and reuse the buffer); the model's loops never do.
#pragma once

#include <tbb/cache_aligned_allocator.h>
#include <tbb/enumerable_thread_specific.h>

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

namespace budvln::model {

// The buffers' roles, by user. Per-thread roles are taken from ThisThread(),
// the others from caller().
enum class Role : int {
  // conv.cc, per thread.
  kConvSplit,      // an image split into stride phases, zero margins (Zeroed)
  kConvPlanes,     // an image's planes with zero borders (Zeroed)
  kConvCol,        // im2col columns
  kConvSplitGrad,  // the input gradient in the phase-split layout
  kConvDyT,        // dy transposed to [positions, channels]
  kConvGradT,      // a chunk's weight gradient, transposed
  kConvDxT,        // dx transposed to [positions, channels]
  kConvRowTable,   // the split rows an output row reads (Pointers)
  kConvTapOut,     // a tap's output positions (Ints)
  kConvTapIn,      // their input positions (Ints)
  // conv.cc, the call's.
  kConvPartials,  // per chunk of images, weight and bias gradients
  // gru.cc, the call's (backprop through time).
  kGruGateGradIn,      // d(input products) [T*M, 3H]
  kGruGateGradHidden,  // d(hidden products) [T*M, 3H]
  kGruPrevious,        // the state before each step [T*M, H]
  kGruStateGrad,       // dh, and its predecessor
  kGruStateGradPrev,
  // policy.cc, the call's.
  kPolicyActs,  // conv activations of EncodeFrames (Layers)
  kBackwardLogits,
  kBackwardHidden1,
  kBackwardNormOut,
  kBackwardNormIn,
  kBackwardState,
  kBackwardQuery,
  kBackwardGruIn,
  kBackwardFeatures,
  kBackwardActs,  // per conv layer output (Layers)
  kCount,
};

template <typename T>
class Workspace {
 public:
  // A buffer: its values start on a cache line (tbb::cache_aligned_allocator),
  // so a kernel's vector loads split no more lines than on any other run.
  using Vec = std::vector<T, tbb::cache_aligned_allocator<T>>;

  // The grow-only buffers of one thread, or of the call.
  class Buffers {
   public:
    // Buffer `role`, at least n values; its contents are what its last
    // user left there.
    T* Get(Role role, size_t n) {
      Vec& v = values_[Index(role)];
      if (v.size() < n) v.resize(n);
      return v.data();
    }
    // The same buffer itself, for users that size it exactly.
    Vec& Vector(Role role) { return values_[Index(role)]; }
    // n values, all zero when first returned for `key` and then holding what
    // the users of that key wrote: for users that write the same positions
    // for every call of a key and read zeros everywhere else (padding). The
    // buffer is cleared again when the key or n changes.
    using Key = std::array<int, 8>;
    T* Zeroed(Role role, size_t n, const Key& key) {
      Vec& v = values_[Index(role)];
      std::optional<Key>& zeroed_for = zeroed_for_[Index(role)];
      if (v.size() != n || zeroed_for != key) {
        v.assign(n, T(0));
        zeroed_for = key;
      }
      return v.data();
    }
    std::vector<std::vector<T>>& Layers(Role role) { return layers_[Index(role)]; }
    std::vector<const T*>& Pointers(Role role) { return pointers_[Index(role)]; }
    std::vector<int>& Ints(Role role) { return ints_[Index(role)]; }

   private:
    static constexpr size_t kRoles = static_cast<size_t>(Role::kCount);
    static size_t Index(Role role) { return static_cast<size_t>(role); }
    std::array<Vec, kRoles> values_;
    std::array<std::optional<Key>, kRoles> zeroed_for_;
    std::array<std::vector<std::vector<T>>, kRoles> layers_;
    std::array<std::vector<const T*>, kRoles> pointers_;
    std::array<std::vector<int>, kRoles> ints_;
  };

  Workspace() = default;
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;
  Workspace(Workspace&&) noexcept = default;
  Workspace& operator=(Workspace&&) noexcept = default;

  // The call's buffers, for code outside parallel loops.
  Buffers& caller() { return caller_; }
  // The buffers of the thread that calls this (made on its first call).
  Buffers& ThisThread() { return threads_.local(); }

 private:
  Buffers caller_;
  // A native thread-local key per Workspace: local() is a key lookup, not
  // the default's hash of the thread id, which cost up to 12% of the small
  // layers' per-image work (bench/ab/conv_ab.sh).
  tbb::enumerable_thread_specific<Buffers, tbb::cache_aligned_allocator<Buffers>,
                                  tbb::ets_key_per_instance>
      threads_;
};

}  // namespace budvln::model
