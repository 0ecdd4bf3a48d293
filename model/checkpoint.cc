#include "model/checkpoint.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/rng.h"  // HashName: FNV-1a 64, the checksum

namespace budvln::model {
namespace {

constexpr char kMagic[8] = {'B', 'U', 'D', 'V', 'L', 'N', 'C', 'K'};

template <typename V>
void Put(std::string* out, V v) {
  char buf[sizeof(V)];
  std::memcpy(buf, &v, sizeof(V));
  out->append(buf, sizeof(V));
}

// Bounds-checked reader: never reads past the end.
class Reader {
 public:
  Reader(std::string_view bytes, const std::string& source) : bytes_(bytes), source_(source) {}
  template <typename V>
  V Get(const char* what) {
    Need(sizeof(V), what);
    V v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(V));
    pos_ += sizeof(V);
    return v;
  }
  std::string_view Bytes(size_t n, const char* what) {
    Need(n, what);
    std::string_view v = bytes_.substr(pos_, n);
    pos_ += n;
    return v;
  }
  size_t pos() const { return pos_; }

 private:
  void Need(size_t n, const char* what) {
    if (bytes_.size() - pos_ < n) Fail("{}: truncated checkpoint (reading {})", source_, what);
  }
  std::string_view bytes_;
  const std::string& source_;
  size_t pos_ = 0;
};

}  // namespace

std::string SerializeCheckpoint(const ParamStore<float>& params) {
  std::string out(kMagic, sizeof(kMagic));
  // Version 1 where it suffices, so files without an encoder stay as they were.
  const bool with_input = params.input_hash() != 0;
  Put<uint32_t>(&out, with_input ? kCheckpointVersion : 1);
  Put<uint64_t>(&out, params.ArchHash());
  if (with_input) Put<uint64_t>(&out, params.input_hash());
  Put<uint32_t>(&out, static_cast<uint32_t>(params.tensors().size()));
  for (const TensorSpec& t : params.tensors()) {
    Put<uint32_t>(&out, static_cast<uint32_t>(t.name.size()));
    out += t.name;
    Put<uint8_t>(&out, static_cast<uint8_t>(t.group));
    Put<uint32_t>(&out, static_cast<uint32_t>(t.shape.size()));
    for (int64_t d : t.shape) Put<int64_t>(&out, d);
  }
  for (size_t i = 0; i < params.tensors().size(); ++i) {
    const float* v = params.data(static_cast<int>(i));
    out.append(reinterpret_cast<const char*>(v), params.tensors()[i].size * sizeof(float));
  }
  Put<uint64_t>(&out, HashName(out));
  return out;
}

void ParseCheckpoint(std::string_view bytes, const std::string& source, ParamStore<float>* params) {
  constexpr size_t kMinSize = sizeof(kMagic) + 4 + 8 + 4 + 8;
  if (bytes.size() < kMinSize)
    Fail("{}: not a budvln checkpoint (only {} bytes)", source, bytes.size());
  if (std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    Fail("{}: not a budvln checkpoint (bad magic)", source);
  }
  Reader r(bytes, source);
  r.Bytes(sizeof(kMagic), "magic");
  const uint32_t version = r.Get<uint32_t>("version");
  if (version < 1 || version > kCheckpointVersion) {
    Fail("{}: checkpoint format version {} (this build reads 1 to {})", source, version,
         kCheckpointVersion);
  }
  const std::string_view body = bytes.substr(0, bytes.size() - 8);
  uint64_t checksum;
  std::memcpy(&checksum, bytes.data() + bytes.size() - 8, 8);
  if (checksum != HashName(body)) Fail("{}: checkpoint checksum mismatch (corrupt file)", source);
  const uint64_t arch = r.Get<uint64_t>("architecture hash");
  const uint64_t input = version >= 2 ? r.Get<uint64_t>("encoder hash") : 0;
  if (input != params->input_hash()) {
    if (input == 0) {
      Fail(
          "{}: checkpoint of a policy with its own CNN; this model sees through "
          "model.rgb_encoder.onnx (encoder {:016x})",
          source, params->input_hash());
    }
    if (params->input_hash() == 0) {
      Fail(
          "{}: checkpoint of a policy fed by a pretrained encoder (file hash {:016x}); set "
          "model.rgb_encoder.onnx to that file",
          source, input);
    }
    Fail(
        "{}: checkpoint trained on the features of another encoder file (hash {:016x}; "
        "model.rgb_encoder.onnx has {:016x})",
        source, input, params->input_hash());
  }
  const uint64_t model_arch = params->ArchHash();
  // A checkpoint without adapters (pretraining) loads into a model with them
  // (LoRA fine-tuning): its base tensors are copied, the adapters keep their
  // initialisation (B = 0: the model computes what the checkpoint's did).
  // A model without adapters has BaseArchHash() == ArchHash(), so this is
  // never true for it.
  const bool base_only = arch != model_arch && arch == params->BaseArchHash();
  if (arch != model_arch && !base_only) {
    Fail(
        "{}: checkpoint architecture {:016x} does not match the model's {:016x} (different "
        "model.* sizes or LoRA settings; a checkpoint without LoRA adapters loads into a model "
        "with them, not the other way)",
        source, arch, model_arch);
  }
  const auto& tensors = params->tensors();
  std::vector<int> stored;  // the model's tensors the checkpoint holds, in order
  size_t data_bytes = 0;
  for (size_t i = 0; i < tensors.size(); ++i) {
    if (base_only && tensors[i].group == Group::kLora) continue;
    stored.push_back(static_cast<int>(i));
    data_bytes += static_cast<size_t>(tensors[i].size) * sizeof(float);
  }
  const uint32_t count = r.Get<uint32_t>("tensor count");
  if (count != stored.size()) {
    Fail("{}: checkpoint has {} tensors, the model {}", source, count, stored.size());
  }
  for (int id : stored) {
    const TensorSpec& t = tensors[id];
    const uint32_t len = r.Get<uint32_t>("tensor name length");
    const std::string_view name = r.Bytes(len, "tensor name");
    if (name != t.name)
      Fail("{}: checkpoint tensor '{}' where the model has '{}'", source, name, t.name);
    const uint8_t group = r.Get<uint8_t>("tensor group");
    if (group != static_cast<uint8_t>(t.group))
      Fail("{}: tensor '{}' in another group", source, t.name);
    const uint32_t rank = r.Get<uint32_t>("tensor rank");
    bool same = rank == t.shape.size();
    for (uint32_t d = 0; d < rank; ++d) {
      const int64_t dim = r.Get<int64_t>("tensor shape");
      same = same && dim == t.shape[d];
    }
    if (!same) Fail("{}: tensor '{}' has another shape in the checkpoint", source, t.name);
  }
  if (body.size() - r.pos() != data_bytes) {
    Fail("{}: checkpoint holds {} bytes of values, the model needs {}", source,
         body.size() - r.pos(), data_bytes);
  }
  // Everything verified: copy.
  for (int id : stored) {
    const std::string_view v = r.Bytes(tensors[id].size * sizeof(float), "tensor values");
    std::memcpy(params->data(id), v.data(), v.size());
  }
}

void SaveCheckpoint(const std::string& path, const ParamStore<float>& params) {
  const std::string bytes = SerializeCheckpoint(params);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) Fail("{}: cannot open for writing", tmp);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!f) Fail("{}: write failed", tmp);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) Fail("{}: cannot rename to {}: {}", tmp, path, ec.message());
}

void LoadCheckpoint(const std::string& path, ParamStore<float>* params) {
  std::ifstream f(path, std::ios::binary);
  if (!f) Fail("{}: cannot open checkpoint", path);
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) Fail("{}: read failed", path);
  ParseCheckpoint(ss.str(), path, params);
}

}  // namespace budvln::model
