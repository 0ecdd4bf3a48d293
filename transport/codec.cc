#include "transport/codec.h"

#include <array>
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>

#include "core/error.h"
#include "transport/internal/byte_io.h"

namespace budvln::transport {
namespace {

using internal::ByteSink;
using internal::ByteSource;
using internal::Cursor;
using internal::Reject;
using internal::WireError;

constexpr float kLogprobSlack = 1e-4f;  // log-probabilities are <= 0 up to rounding

void PutHeader(Topic topic, const RunId& run, ByteSink* s) {
  BUDVLN_CHECK(run.valid());
  s->Put<uint32_t>(kWireMagic);
  s->Put<uint16_t>(kWireVersion);
  s->Put<uint8_t>(static_cast<uint8_t>(topic));
  s->Put<uint8_t>(0);
  s->Put<uint64_t>(run.hi);
  s->Put<uint64_t>(run.lo);
}

RunId GetHeader(Topic topic, ByteSource* s) {
  if (s->remaining() < kWireHeaderBytes) Reject(RejectReason::kTruncated, "header");
  if (s->Get<uint32_t>("magic") != kWireMagic) Reject(RejectReason::kBadHeader, "magic");
  if (s->Get<uint16_t>("version") != kWireVersion) Reject(RejectReason::kWrongVersion, "version");
  if (s->Get<uint8_t>("topic") != static_cast<uint8_t>(topic)) {
    Reject(RejectReason::kBadHeader, "topic");
  }
  if (s->Get<uint8_t>("reserved") != 0) Reject(RejectReason::kBadHeader, "reserved");
  RunId run;
  run.hi = s->Get<uint64_t>("run id");
  run.lo = s->Get<uint64_t>("run id");
  if (!run.valid()) Reject(RejectReason::kBadHeader, "run id");
  return run;
}

void CheckFinite(double v, const char* field) {
  if (!std::isfinite(v)) Reject(RejectReason::kNonFinite, field);
}
// NaN is never allowed; +infinity only where a distance may be unreachable.
void CheckDistance(double v, const char* field) {
  if (std::isnan(v) || v < 0 || v == -INFINITY) Reject(RejectReason::kNonFinite, field);
}
template <typename T>
void CheckAllFinite(const std::vector<T>& v, const char* field) {
  for (const T x : v) {
    if (!std::isfinite(x)) Reject(RejectReason::kNonFinite, field);
  }
}

// ---- Members, generically (the order comes from core/records.h) -------------

template <typename T>
struct IsStdArray : std::false_type {};
template <typename T, size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};
template <typename T>
struct IsVector : std::false_type {};
template <typename T>
struct IsVector<std::vector<T>> : std::true_type {};

template <typename T>
concept Record = requires(T& r) {
  ForEachField([](const Field&, auto&) {}, r);
};

// Steps travel by column; every other vector of records record by record.
template <typename T>
constexpr bool kByColumn = std::is_same_v<T, Step>;

// The most records of a kind a vector may hold.
constexpr size_t MaxCount(const Step*) { return WireLimits::kMaxSteps; }
constexpr size_t MaxCount(const Trajectory*) { return WireLimits::kMaxTrajectories; }

constexpr int Count(Action) { return kNumActions; }
constexpr int Count(Protocol) { return kNumProtocols; }
constexpr int Count(GroRoute) { return kNumGroRoutes; }
constexpr int Count(Expert) { return kNumExperts; }
constexpr int Count(ObsKind) { return kNumObsKinds; }
constexpr int Count(Blind) { return kNumBlinds; }
constexpr int Count(EndReason) { return kNumEndReasons; }
constexpr int Count(RolloutKind) { return kNumRolloutKinds; }
constexpr int Count(ControlCommand) { return kNumControlCommands; }

// Writes `v` to `s`: a ByteSink, or a Cursor over bytes reserved for
// fixed-size values (a column).
template <typename T, typename Sink>
void Put(const T& v, Sink* s);

// Bytes Put writes for a value of fixed size (numbers, enums, fixed arrays
// and records of them): what one record of a column layout takes.
template <typename T>
size_t WireSize(const T& v) {
  if constexpr (std::is_enum_v<T>) {
    return 1;
  } else if constexpr (std::is_arithmetic_v<T>) {
    return sizeof(T);
  } else if constexpr (IsStdArray<T>::value) {
    return v.size() * WireSize(v[0]);
  } else {
    static_assert(Record<T>, "a member of variable size");
    size_t n = 0;
    ForEachField([&n](const Field&, const auto& m) { n += WireSize(m); }, v);
    return n;
  }
}

// Column k of `v`: member k of every record, into bytes reserved at once
// for the whole column.
template <typename E>
void PutColumns(const std::vector<E>& v, ByteSink* s) {
  const E blank{};
  int k = 0;
  ForEachField(
      [&](const Field&, const auto& column) {
        Cursor out(s->Grow(WireSize(column) * v.size()));
        for (const E& e : v) {
          int i = 0;
          ForEachField(
              [&](const Field&, const auto& m) {
                if (i++ == k) Put(m, &out);
              },
              e);
        }
        ++k;
      },
      blank);
}

template <typename T, typename Sink>
void Put(const T& v, Sink* s) {
  if constexpr (std::is_enum_v<T>) {
    s->template Put<uint8_t>(static_cast<uint8_t>(v));
  } else if constexpr (std::is_arithmetic_v<T>) {
    s->template Put<T>(v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    s->PutString(v);
  } else if constexpr (IsStdArray<T>::value) {
    for (const auto& x : v) Put(x, s);
  } else if constexpr (IsVector<T>::value) {
    using E = typename T::value_type;
    if constexpr (Record<E>) {
      s->template Put<uint32_t>(static_cast<uint32_t>(v.size()));
      if constexpr (kByColumn<E>) {
        PutColumns(v, s);
      } else {
        for (const E& e : v) Put(e, s);
      }
    } else {
      s->PutArray(v.data(), v.size());
    }
  } else {
    static_assert(Record<T>, "a member the wire cannot write");
    ForEachField([s](const Field&, const auto& m) { Put(m, s); }, v);
  }
}

template <typename T>
void Get(ByteSource* s, const char* name, T* v);

template <typename E>
void GetColumns(ByteSource* s, std::vector<E>* v) {
  for (int k = 0; k < ListedFields<E>(); ++k) {
    for (E& e : *v) {
      int i = 0;
      ForEachField(
          [&](const Field& f, auto& m) {
            if (i++ == k) Get(s, f.name, &m);
          },
          e);
    }
  }
}

// Reads what Put wrote, checking only what the type says (enum ranges, a
// bool's 0 or 1, sizes against the limits and the bytes left); the
// records' own rules are Check's below.
template <typename T>
void Get(ByteSource* s, const char* name, T* v) {
  if constexpr (std::is_same_v<T, bool>) {
    const uint8_t b = s->Get<uint8_t>(name);
    if (b > 1) Reject(RejectReason::kBadEnum, name);
    *v = b == 1;
  } else if constexpr (std::is_enum_v<T>) {
    const uint8_t e = s->Get<uint8_t>(name);
    if (e >= Count(T{})) Reject(RejectReason::kBadEnum, name);
    *v = static_cast<T>(e);
  } else if constexpr (std::is_arithmetic_v<T>) {
    *v = s->Get<T>(name);
  } else if constexpr (std::is_same_v<T, std::string>) {
    s->GetString(v, WireLimits::kMaxString, name);
  } else if constexpr (IsStdArray<T>::value) {
    for (auto& x : *v) Get(s, name, &x);
  } else if constexpr (IsVector<T>::value) {
    using E = typename T::value_type;
    if constexpr (Record<E>) {
      const uint32_t n = s->Get<uint32_t>(name);
      if (n > MaxCount(static_cast<const E*>(nullptr))) Reject(RejectReason::kOversized, name);
      if constexpr (kByColumn<E>) {
        static const size_t bytes = WireSize(E{});
        if (n > s->remaining() / bytes) Reject(RejectReason::kTruncated, name);
        v->assign(n, E{});
        GetColumns(s, v);
      } else {
        // resize, not assign: a reused record keeps its buffers (a decoded
        // trajectory's pixels), and Get overwrites every member anyway.
        v->resize(n);
        for (E& e : *v) Get(s, name, &e);
      }
    } else {
      // Bounded by the bytes left, hence by the topic's message size.
      s->GetArray(v, SIZE_MAX, name);
    }
  } else {
    static_assert(Record<T>, "a member the wire cannot read");
    ForEachField([s](const Field& f, auto& m) { Get(s, f.name, &m); }, *v);
  }
}

// ---- What each record must satisfy beyond its types --------------------------

void Check(const Task& r) {
  if (!(r.dagger_beta >= 0 && r.dagger_beta <= 1)) Reject(RejectReason::kNonFinite, "dagger_beta");
  if (!std::isfinite(r.temperature) || r.temperature < 0) {
    Reject(RejectReason::kNonFinite, "temperature");
  }
  if (r.group_size < 1 || static_cast<size_t>(r.group_size) > WireLimits::kMaxTrajectories) {
    Reject(RejectReason::kShapeMismatch, "group_size");
  }
  if (r.observations == ObsKind::kNone) Reject(RejectReason::kBadEnum, "observations");
}

void Check(const EpisodeMetrics& m) {
  CheckDistance(m.distance_to_goal, "metrics.distance_to_goal");
  CheckDistance(m.oracle_navigation_error, "metrics.oracle_navigation_error");
  for (double v : {m.success, m.oracle_success, m.path_length, m.spl, m.ndtw, m.sdtw}) {
    CheckFinite(v, "metrics");
  }
  if (m.steps_taken < 0) Reject(RejectReason::kShapeMismatch, "metrics.steps_taken");
}

void Check(const Observations& o, size_t steps) {
  const auto side_ok = [](int32_t v) { return v >= 1 && v <= WireLimits::kMaxImageSide; };
  switch (o.kind) {
    case ObsKind::kNone:
      if (o.height || o.width || o.dim || !o.pixels.empty() || !o.depth.empty() ||
          !o.features.empty()) {
        Reject(RejectReason::kShapeMismatch, "observations");
      }
      break;
    case ObsKind::kPixels: {
      if (!side_ok(o.height) || !side_ok(o.width) || o.dim != 0 || !o.features.empty()) {
        Reject(RejectReason::kShapeMismatch, "observations.pixels");
      }
      // RGB, depth or both, each for every step; a step has at least one.
      const size_t plane = steps * o.height * o.width;
      if (!o.pixels.empty() && o.pixels.size() != plane * 3) {
        Reject(RejectReason::kShapeMismatch, "observations.pixels");
      }
      if (!o.depth.empty() && o.depth.size() != plane) {
        Reject(RejectReason::kShapeMismatch, "observations.depth");
      }
      if (steps > 0 && o.pixels.empty() && o.depth.empty()) {
        Reject(RejectReason::kShapeMismatch, "observations.pixels");
      }
      break;
    }
    case ObsKind::kFeatures:
      if (o.dim < 1 || o.dim > WireLimits::kMaxFeatureDim || o.height || o.width ||
          !o.pixels.empty() || !o.depth.empty() || o.features.size() != steps * o.dim) {
        Reject(RejectReason::kShapeMismatch, "observations.features");
      }
      CheckAllFinite(o.features, "observations.features");
      break;
  }
}

void Check(const Trajectory& t) {
  for (const Step& st : t.steps) {
    if (st.label >= kNumActions && st.label != Step::kNoLabel) {
      Reject(RejectReason::kBadEnum, "label");
    }
    // -infinity is a legal log-probability (an impossible action).
    for (float lp : st.logprobs) {
      if (std::isnan(lp) || lp > kLogprobSlack) Reject(RejectReason::kNonFinite, "logprobs");
    }
    for (float p : st.pose.position) CheckFinite(p, "pose");
    CheckFinite(st.pose.yaw, "pose");
  }
  Check(t.metrics);
  if (!std::isfinite(t.temperature) || t.temperature < 0) {
    Reject(RejectReason::kNonFinite, "temperature");
  }
  if (t.positions.size() > WireLimits::kMaxSteps + 1) Reject(RejectReason::kOversized, "positions");
  if (!t.positions.empty() && t.positions.size() != t.steps.size() + 1) {
    Reject(RejectReason::kShapeMismatch, "positions");
  }
  for (const Vec3f& p : t.positions) {
    for (float c : p) CheckFinite(c, "positions");
  }
  Check(t.observations, t.steps.size());
}

void Check(const Rollout& r) {
  for (const Trajectory& t : r.trajectories) Check(t);
  const size_t first_steps = r.trajectories.empty() ? 0 : r.trajectories[0].steps.size();
  if (r.prefix_length < 0 || static_cast<size_t>(r.prefix_length) > first_steps ||
      (r.kind != RolloutKind::kRectification && r.prefix_length != 0)) {
    Reject(RejectReason::kShapeMismatch, "prefix_length");
  }
}

void Check(const Weights& r) {
  if (!std::isfinite(r.published_at)) Reject(RejectReason::kNonFinite, "published_at");
  CheckAllFinite(r.parameters, "parameters");
}

void Check(const Status& r) {
  if (r.slots < 0) Reject(RejectReason::kShapeMismatch, "slots");
  const std::pair<double, const char*> times[] = {
      {r.wall_seconds, "wall_seconds"},
      {r.seconds_render, "seconds_render"},
      {r.seconds_env, "seconds_env"},
      {r.seconds_inference, "seconds_inference"},
      {r.seconds_transport, "seconds_transport"},
      {r.weights_latency_seconds, "weights_latency_seconds"}};
  for (const auto& [v, name] : times) {
    if (!std::isfinite(v) || v < 0) Reject(RejectReason::kNonFinite, name);
  }
}

void Check(const Control&) {}

template <typename R>
void EncodeRecord(const R& r, const RunId& run, std::vector<uint8_t>* out) {
  out->clear();
  ByteSink s(out);
  PutHeader(TopicOf<R>::kTopic, run, &s);
  Put(r, &s);
}

template <typename R>
std::optional<RejectReason> DecodeRecord(std::span<const uint8_t> in, R* out, RunId* run) {
  if (in.size() > Spec(TopicOf<R>::kTopic).max_message_bytes) return RejectReason::kOversized;
  try {
    ByteSource s(in);
    const RunId header_run = GetHeader(TopicOf<R>::kTopic, &s);
    if (run != nullptr) *run = header_run;
    Get(&s, "record", out);
    if (s.remaining() != 0) Reject(RejectReason::kOversized, "trailing bytes");
    Check(*out);
  } catch (const WireError& e) {
    return e.reason;
  }
  return std::nullopt;
}

}  // namespace

void Encode(const Task& r, const RunId& run, std::vector<uint8_t>* out) {
  EncodeRecord(r, run, out);
}

void Encode(const Rollout& r, const RunId& run, std::vector<uint8_t>* out) {
  size_t bytes = kWireHeaderBytes + 256;
  for (const Trajectory& t : r.trajectories) {
    bytes += 160 + t.steps.size() * 35 + t.positions.size() * 12 + t.observations.pixels.size() +
             t.observations.depth.size() * 2 + t.observations.features.size() * 4;
  }
  out->reserve(bytes);
  EncodeRecord(r, run, out);
}

void Encode(const Weights& r, const RunId& run, std::vector<uint8_t>* out) {
  out->reserve(kWireHeaderBytes + 40 + r.parameters.size() * sizeof(float));
  EncodeRecord(r, run, out);
}

void Encode(const Status& r, const RunId& run, std::vector<uint8_t>* out) {
  EncodeRecord(r, run, out);
}

void Encode(const Control& r, const RunId& run, std::vector<uint8_t>* out) {
  EncodeRecord(r, run, out);
}

std::optional<RejectReason> Decode(std::span<const uint8_t> in, Task* out, RunId* run) {
  return DecodeRecord(in, out, run);
}
std::optional<RejectReason> Decode(std::span<const uint8_t> in, Rollout* out, RunId* run) {
  return DecodeRecord(in, out, run);
}
std::optional<RejectReason> Decode(std::span<const uint8_t> in, Weights* out, RunId* run) {
  return DecodeRecord(in, out, run);
}
std::optional<RejectReason> Decode(std::span<const uint8_t> in, Status* out, RunId* run) {
  return DecodeRecord(in, out, run);
}
std::optional<RejectReason> Decode(std::span<const uint8_t> in, Control* out, RunId* run) {
  return DecodeRecord(in, out, run);
}

std::optional<Topic> PeekTopic(std::span<const uint8_t> in) {
  if (in.size() < kWireHeaderBytes) return std::nullopt;
  try {
    ByteSource s(in);
    if (s.Get<uint32_t>("magic") != kWireMagic) return std::nullopt;
    s.Get<uint16_t>("version");
    const uint8_t t = s.Get<uint8_t>("topic");
    if (t >= kNumTopics) return std::nullopt;
    return static_cast<Topic>(t);
  } catch (const WireError&) {
    return std::nullopt;
  }
}

std::optional<RunId> PeekRun(std::span<const uint8_t> in) {
  if (in.size() < kWireHeaderBytes) return std::nullopt;
  try {
    ByteSource s(in);
    if (s.Get<uint32_t>("magic") != kWireMagic) return std::nullopt;
    if (s.Get<uint16_t>("version") != kWireVersion) return std::nullopt;
    s.Get<uint16_t>("topic and reserved");
    RunId run;
    run.hi = s.Get<uint64_t>("run id");
    run.lo = s.Get<uint64_t>("run id");
    return run;
  } catch (const WireError&) {
    return std::nullopt;
  }
}

std::string_view RejectReasonName(RejectReason reason) {
  const int i = static_cast<int>(reason);
  return i >= 0 && i < kNumRejectReasons ? kRejectReasonNames[i] : "unknown";
}

}  // namespace budvln::transport
