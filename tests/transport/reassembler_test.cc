// The chunk reassembler of DDS readers: whole messages out of interleaved
// streams, lost and bogus chunks counted once, memory bounded whatever the
// peers send.
#include "transport/internal/reassembler.h"

#include <gtest/gtest.h>

#include <numeric>

namespace budvln::transport::internal {
namespace {

constexpr size_t kChunk = 4;

// The chunks of one message of `size` bytes (values stream + i) on `stream`.
std::vector<std::pair<ChunkHeader, std::vector<uint8_t>>> Chunks(uint64_t stream, uint64_t message,
                                                                 size_t size) {
  std::vector<uint8_t> bytes(size);
  std::iota(bytes.begin(), bytes.end(), static_cast<uint8_t>(stream));
  const uint32_t count = static_cast<uint32_t>(std::max<size_t>(1, (size + kChunk - 1) / kChunk));
  std::vector<std::pair<ChunkHeader, std::vector<uint8_t>>> out;
  for (uint32_t i = 0; i < count; ++i) {
    ChunkHeader h;
    h.stream_id = stream;
    h.message_id = message;
    h.index = i;
    h.count = count;
    h.message_size = size;
    const size_t at = i * kChunk;
    out.emplace_back(
        h, std::vector<uint8_t>(bytes.begin() + at, bytes.begin() + std::min(size, at + kChunk)));
  }
  return out;
}

std::vector<uint8_t> Message(uint64_t stream, size_t size) {
  std::vector<uint8_t> bytes(size);
  std::iota(bytes.begin(), bytes.end(), static_cast<uint8_t>(stream));
  return bytes;
}

TEST(Reassembler, InterleavedStreamsGiveWholeMessages) {
  Reassembler r(1 << 20);
  auto a = Chunks(1, 1, 10), b = Chunks(2, 1, 7);
  std::vector<std::vector<uint8_t>> whole;
  std::vector<uint8_t> out;
  for (size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    for (auto* s : {&a, &b}) {
      if (i >= s->size()) continue;
      if (r.Feed((*s)[i].first, &(*s)[i].second, &out)) whole.push_back(out);
    }
  }
  ASSERT_EQ(whole.size(), 2u);
  EXPECT_EQ(whole[0], Message(2, 7));  // the shorter one ends first
  EXPECT_EQ(whole[1], Message(1, 10));
  EXPECT_EQ(r.incomplete(), 0u);
  EXPECT_EQ(r.streams(), 0u) << "a finished message leaves nothing behind";
}

TEST(Reassembler, ALostChunkCountsTheMessageOnceAndTheNextOneArrives) {
  Reassembler r(1 << 20);
  auto lost = Chunks(1, 1, 12);
  lost.erase(lost.begin() + 1);
  std::vector<uint8_t> out;
  for (auto& [h, p] : lost) EXPECT_FALSE(r.Feed(h, &p, &out));
  EXPECT_EQ(r.incomplete(), 1u);
  bool done = false;
  for (auto& [h, p] : Chunks(1, 2, 12)) done = r.Feed(h, &p, &out);
  EXPECT_TRUE(done);
  EXPECT_EQ(out, Message(1, 12));
  EXPECT_EQ(r.incomplete(), 1u);
}

TEST(Reassembler, BogusHeadersAreCountedNotTrusted) {
  Reassembler r(64);
  std::vector<uint8_t> out, payload(4, 0);
  ChunkHeader h;
  h.stream_id = 9;
  h.count = 2;
  h.message_id = 1;
  h.message_size = 1000;  // above the limit
  EXPECT_FALSE(r.Feed(h, &payload, &out));
  h.message_id = 2;
  h.message_size = 8;
  h.index = 5;  // beyond the count
  EXPECT_FALSE(r.Feed(h, &payload, &out));
  h.message_id = 3;
  h.index = 0;
  h.count = 1;  // one chunk that is shorter than the message it claims
  EXPECT_FALSE(r.Feed(h, &payload, &out));
  EXPECT_EQ(r.incomplete(), 3u);
}

TEST(Reassembler, ARecycledBufferCarriesTheNextMessage) {
  Reassembler r(1 << 20);
  std::vector<uint8_t> given;
  given.reserve(4096);
  const uint8_t* buffer = given.data();
  r.Recycle(std::move(given));
  std::vector<uint8_t> out;
  bool done = false;
  for (auto& [h, p] : Chunks(3, 1, 10)) done = r.Feed(h, &p, &out);
  ASSERT_TRUE(done);
  EXPECT_EQ(out, Message(3, 10));
  EXPECT_EQ(out.data(), buffer) << "assembled in a fresh buffer instead of the recycled one";
  // The next message, on another stream, gets a buffer of its own.
  for (auto& [h, p] : Chunks(4, 1, 9)) done = r.Feed(h, &p, &out);
  ASSERT_TRUE(done);
  EXPECT_EQ(out, Message(4, 9));
}

TEST(Reassembler, ManyStreamsThatNeverFinishAreBounded) {
  Reassembler r(1 << 20, 8);
  std::vector<uint8_t> out;
  // A peer opening a thousand streams and finishing none of them.
  for (uint64_t s = 1; s <= 1000; ++s) {
    auto c = Chunks(s, 1, 12);
    EXPECT_FALSE(r.Feed(c[0].first, &c[0].second, &out));
    EXPECT_LE(r.streams(), 8u);
  }
  EXPECT_EQ(r.incomplete(), 1000u - 8u) << "every evicted partial message counted once";
  // The streams fed most recently survive the eviction and still complete.
  auto last = Chunks(1000, 1, 12);
  bool done = false;
  for (size_t i = 1; i < last.size(); ++i) done = r.Feed(last[i].first, &last[i].second, &out);
  EXPECT_TRUE(done);
  EXPECT_EQ(out, Message(1000, 12));
}

}  // namespace
}  // namespace budvln::transport::internal
