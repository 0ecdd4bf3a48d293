// Every wire record decoder (transport/codec.h) on arbitrary bytes: no crash,
// no leak, no undefined behaviour; what decodes re-encodes to the same bytes
// (decoding is exact, so a record that passed validation is canonical).
// The same bytes also reach a typed reader of one run (endpoints.h) over the
// in-memory link: it delivers them only if they decode and carry its run,
// else counts them under exactly one reason, whatever the run id says.
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "sample_records.h"  // kTestRun: the run of the seed corpus (seeds_main.cc)
#include "transport/codec.h"
#include "transport/endpoints.h"
#include "transport/memory_link.h"

namespace {

using budvln::RunId;
namespace transport = budvln::transport;

constexpr RunId kReaderRun = transport::testing::kTestRun;

template <typename R>
void DecodeAndCheck(std::span<const uint8_t> in) {
  R record;
  RunId run;
  const bool valid = !transport::Decode(in, &record, &run);
  if (valid) {
    std::vector<uint8_t> again;
    transport::Encode(record, run, &again);
    if (again.size() != in.size() || !std::equal(again.begin(), again.end(), in.begin())) {
      std::abort();  // accepted bytes that are not the encoding of what they decode to
    }
    if (transport::PeekRun(in) != run) std::abort();  // the header's run, read two ways
  }
  // Through a reader of kReaderRun.
  auto link = transport::MakeMemoryLink(0);
  const transport::Topic topic = transport::TopicOf<R>::kTopic;
  auto writer = link->OpenWriter(topic, "fuzz");
  transport::Reader<R> reader(link->OpenReader(topic, "fuzz"), kReaderRun);
  if (writer->Write(in, transport::After(std::chrono::milliseconds(0))) !=
      transport::WriteResult::kOk) {
    return;  // larger than the topic allows: never sent
  }
  R taken;
  const bool delivered =
      reader.Take(&taken, std::chrono::milliseconds(0)) == transport::ReadResult::kOk;
  const transport::ReaderStats stats = reader.stats();
  if (stats.delivered + stats.total_rejected() != 1) std::abort();  // counted exactly once
  if (delivered && !(valid && run == kReaderRun)) std::abort();     // another run's, delivered
  if (delivered && reader.last_run() != kReaderRun) std::abort();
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
