// Versioned binary checkpoints of a ParamStore<float>.
//
// Layout (little-endian):
//   "BUDVLNCK" | u32 format version | u64 architecture hash
//   [version 2: u64 encoder hash, ParamStore::input_hash()] | u32 tensor count
//   per tensor: u32 name length, name, u8 group, u32 rank, i64 dims[rank]
//   per tensor (registration order): float32 values
//   u64 FNV-1a 64 checksum of every preceding byte
// Loading verifies, before touching the model: the size, the magic, the
// version, the checksum, the architecture hash, and every tensor's name,
// group and shape. Any mismatch or corruption is a budvln::Error naming the
// file and what is wrong; the model is left unchanged. Values round-trip
// exactly. Trainable flags are not stored (they are configuration).
// Version 1 is written for models without a pretrained encoder (input hash
// 0), version 2 for those with one; both are read. A checkpoint of a model
// fed by another encoder (or by none) is an error saying which.
// One exception to "the same architecture": a checkpoint of a model without
// LoRA adapters loads into the same model with adapters (its ArchHash() is
// the model's BaseArchHash()); the base tensors are copied and the adapters
// keep their initialisation, so a pretrained policy can be fine-tuned with
// LoRA. The reverse (adapters that would be dropped) is an error.
//
// Thread safety: pure functions; Load needs exclusive access to `params`.
#pragma once

#include <string>
#include <string_view>

#include "model/params.h"

namespace budvln::model {

inline constexpr uint32_t kCheckpointVersion = 2;  // the newest this build reads

std::string SerializeCheckpoint(const ParamStore<float>& params);
// `source` names the bytes in error messages (a path).
void ParseCheckpoint(std::string_view bytes, const std::string& source, ParamStore<float>* params);

// Writes atomically (temporary file, then rename). Throws Error on I/O failure.
void SaveCheckpoint(const std::string& path, const ParamStore<float>& params);
void LoadCheckpoint(const std::string& path, ParamStore<float>* params);

}  // namespace budvln::model
