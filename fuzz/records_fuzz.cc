// Every wire record decoder (transport/codec.h) on arbitrary bytes: no crash,
// no leak, no undefined behaviour; what decodes re-encodes to the same bytes
// (decoding is exact, so a record that passed validation is canonical).
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "transport/codec.h"

namespace {

template <typename R>
void DecodeAndCheck(std::span<const uint8_t> in) {
  R record;
  if (budvln::transport::Decode(in, &record)) return;  // rejected: fine
  std::vector<uint8_t> again;
  budvln::transport::Encode(record, &again);
  if (again.size() != in.size() || !std::equal(again.begin(), again.end(), in.begin())) {
    std::abort();  // accepted bytes that are not the encoding of what they decode to
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> in(data, size);
  DecodeAndCheck<budvln::Task>(in);
  DecodeAndCheck<budvln::Rollout>(in);
  DecodeAndCheck<budvln::Weights>(in);
  DecodeAndCheck<budvln::Status>(in);
  DecodeAndCheck<budvln::Control>(in);
  return 0;
}
