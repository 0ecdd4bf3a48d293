#include "model/params.h"

#include <algorithm>

#include "core/error.h"
#include "core/rng.h"

namespace budvln::model {

namespace {
constexpr std::string_view kGroupNames[kNumGroups] = {"visual", "instruction", "state", "head",
                                                      "lora"};
}  // namespace

std::string_view GroupName(Group group) { return kGroupNames[static_cast<int>(group)]; }

std::optional<Group> GroupFromName(std::string_view name) {
  for (int g = 0; g < kNumGroups; ++g) {
    if (kGroupNames[g] == name) return static_cast<Group>(g);
  }
  return std::nullopt;
}

template <typename T>
ParamStore<T>::ParamStore() {
  std::fill_n(trainable_, kNumGroups, true);
}

template <typename T>
int ParamStore<T>::Add(std::string name, Group group, std::vector<int64_t> shape, bool decay) {
  BUDVLN_CHECK(Find(name) < 0) << "duplicate parameter " << name;
  TensorSpec spec;
  spec.name = std::move(name);
  spec.group = group;
  spec.shape = std::move(shape);
  spec.decay = decay;
  spec.size = 1;
  for (int64_t d : spec.shape) {
    BUDVLN_CHECK_GT(d, 0);
    spec.size *= d;
  }
  tensors_.push_back(std::move(spec));
  Layout(tensors_.size() - 1);
  return static_cast<int>(tensors_.size()) - 1;
}

template <typename T>
void ParamStore<T>::SetTrainable(Group group, bool trainable) {
  if (trainable_[static_cast<int>(group)] == trainable) return;
  trainable_[static_cast<int>(group)] = trainable;
  Layout(tensors_.size());
}

template <typename T>
void ParamStore<T>::Layout(size_t num_old) {
  std::vector<T> old = std::move(slab_);
  std::vector<int64_t> old_offsets;
  for (size_t i = 0; i < num_old; ++i) old_offsets.push_back(tensors_[i].offset);
  int64_t off = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (auto& t : tensors_) {
      if (trainable(t.group) != (pass == 0)) continue;
      t.offset = off;
      off += t.size;
    }
    if (pass == 0) num_trainable_ = off;
  }
  slab_.assign(off, T(0));
  // Tensors that existed before keep their values.
  for (size_t i = 0; i < num_old; ++i) {
    std::copy_n(old.data() + old_offsets[i], tensors_[i].size, slab_.data() + tensors_[i].offset);
  }
  ++layout_version_;
}

template <typename T>
int ParamStore<T>::Find(std::string_view name) const {
  for (size_t i = 0; i < tensors_.size(); ++i) {
    if (tensors_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

uint64_t HashTensors(const std::vector<TensorSpec>& tensors, bool with_lora) {
  std::string desc;
  for (const auto& t : tensors) {
    if (!with_lora && t.group == Group::kLora) continue;
    desc += t.name;
    desc += ':';
    desc += GroupName(t.group);
    for (int64_t d : t.shape) {
      desc += ',';
      desc += std::to_string(d);
    }
    desc += ';';
  }
  return HashName(desc);
}

}  // namespace

template <typename T>
uint64_t ParamStore<T>::ArchHash() const {
  const uint64_t h = HashTensors(tensors_, true);
  return input_hash_ == 0 ? h : MixSeed(h, input_hash_);
}

template <typename T>
uint64_t ParamStore<T>::BaseArchHash() const {
  const uint64_t h = HashTensors(tensors_, false);
  return input_hash_ == 0 ? h : MixSeed(h, input_hash_);
}

template <typename T>
uint64_t ParamStore<T>::LayoutHash() const {
  uint64_t h = ArchHash();
  for (int g = 0; g < kNumGroups; ++g) h = MixSeed(h, trainable_[g] ? 1 : 0);
  return h;
}

template <typename T>
void ParamStore<T>::CheckSameArch(uint64_t other) const {
  BUDVLN_CHECK_EQ(ArchHash(), other) << "parameter stores of different architectures";
}

template class ParamStore<float>;
template class ParamStore<double>;

}  // namespace budvln::model
