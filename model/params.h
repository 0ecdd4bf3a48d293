// ParamStore: every parameter of a model in one contiguous slab, with named
// views (llm.c style).
//
// Tensors are registered once (name, group, shape), then the slab is laid
// out with the tensors of trainable groups first, in registration order,
// followed by the frozen ones. So:
//   * values() is the whole model: broadcasting all weights is one memcpy;
//   * trainable_values() is a prefix span: broadcasting what the learner
//     trains is one memcpy too, and the optimizer and gradients work on it;
//   * SetTrainable() re-lays out the slab (values are kept) and bumps
//     layout_version(), which invalidates optimizer state and gradient slabs.
// ArchHash() identifies the architecture (tensor names, groups and shapes in
// registration order) and does not depend on the trainable flags;
// LayoutHash() also covers the flags, so a receiver of trainable_values()
// can check it holds the same layout. BaseArchHash() leaves the LoRA adapters
// out: a model with adapters has the BaseArchHash() of the same model
// without them (its ArchHash()), which is how a pretrained checkpoint is
// recognised as the base of a LoRA fine-tuning run (checkpoint.h).
// input_hash() names what the model is fed beyond its own tensors (the file
// hash of a frozen pretrained encoder; 0: nothing): both architecture hashes
// cover it, so weights and checkpoints of a model that saw another encoder's
// features are refused.
//
// Thread safety: const methods may run concurrently; SetTrainable() and
// writes through data() need exclusive access.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace budvln::model {

// Parameter groups, each frozen or trainable as a whole.
enum class Group : uint8_t {
  kVisual = 0,       // CNN and its projection to frame features
  kInstruction = 1,  // token embedding and the BiGRU
  kState = 2,        // action embedding and the step GRU
  kHead = 3,         // attention projections and the action head
  kLora = 4,         // LoRA adapters (when configured)
};
inline constexpr int kNumGroups = 5;
std::string_view GroupName(Group group);
std::optional<Group> GroupFromName(std::string_view name);

struct TensorSpec {
  std::string name;  // e.g. "state_gru.ih.w"
  Group group = Group::kState;
  std::vector<int64_t> shape;  // row-major
  bool decay = false;          // AdamW weight decay applies (matrices, not biases/norms)
  int64_t size = 0;            // product of shape
  int64_t offset = 0;          // position in the slab (depends on the layout)
};

template <typename T>
class ParamStore {
 public:
  ParamStore();

  // Registers a zero-filled tensor and returns its id (registration index).
  // Names must be unique. Invalidates data pointers.
  int Add(std::string name, Group group, std::vector<int64_t> shape, bool decay);

  void SetTrainable(Group group, bool trainable);
  bool trainable(Group group) const { return trainable_[static_cast<int>(group)]; }
  bool trainable_tensor(int id) const { return trainable(tensors_[id].group); }

  T* data(int id) { return slab_.data() + tensors_[id].offset; }
  const T* data(int id) const { return slab_.data() + tensors_[id].offset; }
  // The gradient view of tensor `id` inside a slab-shaped gradient buffer, or
  // null when the tensor is frozen.
  T* grad(std::span<T> grads, int id) const {
    return trainable_tensor(id) ? grads.data() + tensors_[id].offset : nullptr;
  }

  std::span<T> values() { return slab_; }
  std::span<const T> values() const { return slab_; }
  std::span<T> trainable_values() { return std::span<T>(slab_).first(num_trainable_); }
  std::span<const T> trainable_values() const {
    return std::span<const T>(slab_).first(num_trainable_);
  }
  int64_t num_trainable() const { return num_trainable_; }
  int64_t size() const { return static_cast<int64_t>(slab_.size()); }

  const std::vector<TensorSpec>& tensors() const { return tensors_; }
  // Registration index of `name`, or -1.
  int Find(std::string_view name) const;

  void SetInputHash(uint64_t h) { input_hash_ = h; }
  uint64_t input_hash() const { return input_hash_; }
  uint64_t ArchHash() const;
  uint64_t BaseArchHash() const;  // ArchHash() without Group::kLora's tensors
  uint64_t LayoutHash() const;
  uint64_t layout_version() const { return layout_version_; }

  // Copies every tensor from a store of the same architecture (by id,
  // converting the scalar type). CHECKs the architectures match.
  template <typename U>
  void CopyValuesFrom(const ParamStore<U>& other) {
    CheckSameArch(other.ArchHash());
    for (size_t i = 0; i < tensors_.size(); ++i) {
      const U* src = other.data(static_cast<int>(i));
      T* dst = data(static_cast<int>(i));
      for (int64_t j = 0; j < tensors_[i].size; ++j) dst[j] = static_cast<T>(src[j]);
    }
  }

 private:
  // Assigns offsets; the first num_old tensors keep their values.
  void Layout(size_t num_old);
  void CheckSameArch(uint64_t other) const;

  std::vector<TensorSpec> tensors_;
  std::vector<T> slab_;
  uint64_t input_hash_ = 0;
  bool trainable_[kNumGroups];
  int64_t num_trainable_ = 0;
  uint64_t layout_version_ = 0;
};

}  // namespace budvln::model
