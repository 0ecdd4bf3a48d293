// The records' field lists (core/records.h): each visits every member of its
// struct, so the codec, the JSON and the equality derived from them miss
// nothing; names are unique; several records are visited side by side.
#include "core/records.h"

#include <gtest/gtest.h>

#include <array>
#include <set>
#include <string>
#include <type_traits>
#include <utility>

#include "members.h"

namespace budvln {
namespace {

template <typename T>
void ExpectEveryMemberListed(const char* name) {
  EXPECT_EQ(static_cast<size_t>(ListedFields<T>()), testing::MemberCount<T>())
      << name << ": a member is missing from its ForEachField list in core/records.h";
  std::set<std::string> names;
  T record{};
  ForEachField([&](const Field& f, const auto&) { names.insert(f.name); }, record);
  EXPECT_EQ(names.size(), static_cast<size_t>(ListedFields<T>())) << name << ": a name repeats";
}

TEST(Records, EveryMemberIsInItsFieldList) {
  ExpectEveryMemberListed<Pose>("Pose");
  ExpectEveryMemberListed<Task>("Task");
  ExpectEveryMemberListed<EpisodeMetrics>("EpisodeMetrics");
  ExpectEveryMemberListed<Step>("Step");
  ExpectEveryMemberListed<Observations>("Observations");
  ExpectEveryMemberListed<Trajectory>("Trajectory");
  ExpectEveryMemberListed<Rollout>("Rollout");
  ExpectEveryMemberListed<Weights>("Weights");
  ExpectEveryMemberListed<Control>("Control");
  ExpectEveryMemberListed<Status>("Status");
}

// The counter itself: a struct with one member more than its list names is
// caught (what the test above relies on).
struct Listed {
  int a = 0;
  std::string b;
};
struct OneMore {
  int a = 0;
  std::string b;
  std::array<double, 3> c{};
};
TEST(Records, TheMemberCountSeesEveryMember) {
  EXPECT_EQ(testing::MemberCount<Listed>(), 2u);
  EXPECT_EQ(testing::MemberCount<OneMore>(), 3u);
  EXPECT_EQ(testing::MemberCount<Status>(), 20u);
}

TEST(Records, ListsVisitSeveralRecordsSideBySide) {
  Status a, b;
  a.env_steps = 5;
  b.env_steps = 7;
  a.probe_ends[2] = 1;
  int counters = 0;
  uint64_t steps = 0;
  ForEachField(
      [&](const Field& f, auto& x, const auto& y) {
        if (f.counter) ++counters;
        if constexpr (std::is_same_v<std::remove_cvref_t<decltype(y)>, uint64_t>) {
          if (std::string(f.name) == "env_steps") {
            steps = y;
            x = y;
          }
        }
      },
      a, std::as_const(b));
  EXPECT_EQ(steps, 7u);
  EXPECT_EQ(a.env_steps, 7u);
  EXPECT_EQ(counters, 14);  // all but actor_id, host, pid, slots, weights_version and the latency
  EXPECT_EQ(a.probe_ends[2], 1u);
}

TEST(Records, EnumIndexedArraysNameTheirElements) {
  Status s;
  std::string ends, rejects;
  ForEachField(
      [&](const Field& f, const auto&) {
        if (std::string(f.name) == "probe_ends") ends = f.element(2);
        if (std::string(f.name) == "rejected_samples") rejects = f.element(kNumRejectReasons - 1);
      },
      s);
  EXPECT_EQ(ends, EndReasonName(EndReason::kOffTrack));
  EXPECT_EQ(rejects, "foreign_run");
}

}  // namespace
}  // namespace budvln
