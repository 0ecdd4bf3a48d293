// Little-endian byte sink and bounds-checked source for the wire codec
// (codec.cc). Internal to transport/.
//
// ByteSource never reads past its end: a read beyond it throws WireError
// kTruncated, and an array whose declared element count cannot fit in the
// remaining bytes is rejected before anything is allocated, so a hostile count
// cannot make the reader allocate gigabytes.
//
// Thread safety: values; one per thread.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "transport/reject.h"

namespace budvln::transport::internal {

static_assert(std::endian::native == std::endian::little,
              "the wire format is little-endian and copied raw");

// A failed validation; carries the reason and the field for the log line.
struct WireError {
  RejectReason reason;
  const char* field;
};

[[noreturn]] inline void Reject(RejectReason reason, const char* field) {
  throw WireError{reason, field};
}

class ByteSink {
 public:
  explicit ByteSink(std::vector<uint8_t>* out) : out_(out) {}

  template <typename T>
  void Put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const size_t at = out_->size();
    out_->resize(at + sizeof(T));
    std::memcpy(out_->data() + at, &v, sizeof(T));
  }
  // A u32 element count followed by the raw elements.
  template <typename T>
  void PutArray(const T* data, size_t count) {
    static_assert(std::is_trivially_copyable_v<T>);
    Put<uint32_t>(static_cast<uint32_t>(count));
    PutRaw(data, count * sizeof(T));
  }
  void PutString(const std::string& s) { PutArray(s.data(), s.size()); }
  void PutRaw(const void* data, size_t bytes) {
    if (bytes == 0) return;
    // One pass (resize-then-memcpy would zero the bytes first).
    const auto* p = static_cast<const uint8_t*>(data);
    out_->insert(out_->end(), p, p + bytes);
  }
  // Appends `bytes` bytes (zeroed) and returns where they start, for a
  // caller that fills them itself (a Cursor over a column).
  uint8_t* Grow(size_t bytes) {
    const size_t at = out_->size();
    out_->resize(at + bytes);
    return out_->data() + at;
  }

 private:
  std::vector<uint8_t>* out_;
};

// Writes fixed-size values into bytes reserved beforehand (ByteSink::Grow):
// the same bytes ByteSink::Put would append, without growing the buffer per
// value.
class Cursor {
 public:
  explicit Cursor(uint8_t* at) : at_(at) {}
  template <typename T>
  void Put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    std::memcpy(at_, &v, sizeof(T));
    at_ += sizeof(T);
  }

 private:
  uint8_t* at_;
};

class ByteSource {
 public:
  explicit ByteSource(std::span<const uint8_t> in) : in_(in) {}

  template <typename T>
  T Get(const char* field) {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    std::memcpy(&v, Take(sizeof(T), field), sizeof(T));
    return v;
  }
  // Reads a u32 count (at most max_count, else kOversized) and the elements.
  template <typename T>
  void GetArray(std::vector<T>* out, size_t max_count, const char* field) {
    const uint32_t n = Get<uint32_t>(field);
    if (n > max_count) Reject(RejectReason::kOversized, field);
    if (n > remaining() / sizeof(T)) Reject(RejectReason::kTruncated, field);
    out->resize(n);
    if (n > 0) std::memcpy(out->data(), Take(n * sizeof(T), field), n * sizeof(T));
  }
  void GetString(std::string* out, size_t max_len, const char* field) {
    const uint32_t n = Get<uint32_t>(field);
    if (n > max_len) Reject(RejectReason::kOversized, field);
    const uint8_t* p = Take(n, field);
    out->assign(reinterpret_cast<const char*>(p), n);
  }
  size_t remaining() const { return in_.size() - pos_; }

 private:
  const uint8_t* Take(size_t bytes, const char* field) {
    if (bytes > remaining()) Reject(RejectReason::kTruncated, field);
    const uint8_t* p = in_.data() + pos_;
    pos_ += bytes;
    return p;
  }

  std::span<const uint8_t> in_;
  size_t pos_ = 0;
};

}  // namespace budvln::transport::internal
