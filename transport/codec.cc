#include "transport/codec.h"

#include <cmath>

#include "core/error.h"
#include "transport/internal/byte_io.h"

namespace budvln::transport {
namespace {

using internal::ByteSink;
using internal::ByteSource;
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

template <typename E>
E GetEnum(ByteSource* s, int count, const char* field) {
  const uint8_t v = s->Get<uint8_t>(field);
  if (v >= count) Reject(RejectReason::kBadEnum, field);
  return static_cast<E>(v);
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

void PutTrajectory(const Trajectory& t, ByteSink* s) {
  const size_t n = t.steps.size();
  s->Put<uint32_t>(static_cast<uint32_t>(n));
  std::vector<uint8_t> col(n);
  for (size_t i = 0; i < n; ++i) col[i] = static_cast<uint8_t>(t.steps[i].action);
  s->PutRaw(col.data(), n);
  for (size_t i = 0; i < n; ++i) col[i] = t.steps[i].label;
  s->PutRaw(col.data(), n);
  for (size_t i = 0; i < n; ++i) col[i] = t.steps[i].collision ? 1 : 0;
  s->PutRaw(col.data(), n);
  for (const Step& st : t.steps) s->PutRaw(st.logprobs.data(), sizeof(st.logprobs));
  for (const Step& st : t.steps) {
    s->PutRaw(st.pose.position.data(), sizeof(st.pose.position));
    s->Put<float>(st.pose.yaw);
  }
  const EpisodeMetrics& m = t.metrics;
  for (double v : {m.distance_to_goal, m.success, m.oracle_success, m.oracle_navigation_error,
                   m.path_length, m.spl, m.ndtw, m.sdtw}) {
    s->Put<double>(v);
  }
  s->Put<int32_t>(m.steps_taken);
  s->Put<uint8_t>(static_cast<uint8_t>(t.end_reason));
  s->Put<float>(t.temperature);
  s->PutArray(t.positions.data(), t.positions.size());
  const Observations& o = t.observations;
  s->Put<uint8_t>(static_cast<uint8_t>(o.kind));
  s->Put<int32_t>(o.height);
  s->Put<int32_t>(o.width);
  s->Put<int32_t>(o.dim);
  s->PutArray(o.pixels.data(), o.pixels.size());
  s->PutArray(o.features.data(), o.features.size());
}

void GetTrajectory(ByteSource* s, Trajectory* t) {
  const uint32_t n = s->Get<uint32_t>("steps");
  if (n > WireLimits::kMaxSteps) Reject(RejectReason::kOversized, "steps");
  // Columns: 3 bytes + 4 logprobs + 4 pose floats per step.
  if (n > s->remaining() / (3 + 8 * sizeof(float))) Reject(RejectReason::kTruncated, "steps");
  t->steps.assign(n, Step{});
  for (Step& st : t->steps) st.action = GetEnum<Action>(s, kNumActions, "action");
  for (Step& st : t->steps) {
    st.label = s->Get<uint8_t>("label");
    if (st.label >= kNumActions && st.label != Step::kNoLabel) {
      Reject(RejectReason::kBadEnum, "label");
    }
  }
  for (Step& st : t->steps) {
    const uint8_t c = s->Get<uint8_t>("collision");
    if (c > 1) Reject(RejectReason::kBadEnum, "collision");
    st.collision = c == 1;
  }
  for (Step& st : t->steps) {
    for (float& lp : st.logprobs) {
      lp = s->Get<float>("logprobs");
      // -infinity is a legal log-probability (an impossible action).
      if (std::isnan(lp) || lp > kLogprobSlack) Reject(RejectReason::kNonFinite, "logprobs");
    }
  }
  for (Step& st : t->steps) {
    for (float& p : st.pose.position) p = s->Get<float>("pose");
    st.pose.yaw = s->Get<float>("pose");
    for (float p : st.pose.position) CheckFinite(p, "pose");
    CheckFinite(st.pose.yaw, "pose");
  }
  EpisodeMetrics& m = t->metrics;
  m.distance_to_goal = s->Get<double>("metrics");
  m.success = s->Get<double>("metrics");
  m.oracle_success = s->Get<double>("metrics");
  m.oracle_navigation_error = s->Get<double>("metrics");
  m.path_length = s->Get<double>("metrics");
  m.spl = s->Get<double>("metrics");
  m.ndtw = s->Get<double>("metrics");
  m.sdtw = s->Get<double>("metrics");
  m.steps_taken = s->Get<int32_t>("metrics");
  CheckDistance(m.distance_to_goal, "metrics.distance_to_goal");
  CheckDistance(m.oracle_navigation_error, "metrics.oracle_navigation_error");
  for (double v : {m.success, m.oracle_success, m.path_length, m.spl, m.ndtw, m.sdtw}) {
    CheckFinite(v, "metrics");
  }
  if (m.steps_taken < 0) Reject(RejectReason::kShapeMismatch, "metrics.steps_taken");
  t->end_reason = GetEnum<EndReason>(s, kNumEndReasons, "end_reason");
  t->temperature = s->Get<float>("temperature");
  if (!std::isfinite(t->temperature) || t->temperature < 0) {
    Reject(RejectReason::kNonFinite, "temperature");
  }
  s->GetArray(&t->positions, WireLimits::kMaxSteps + 1, "positions");
  if (!t->positions.empty() && t->positions.size() != n + 1) {
    Reject(RejectReason::kShapeMismatch, "positions");
  }
  for (const Vec3f& p : t->positions) {
    for (float c : p) CheckFinite(c, "positions");
  }
  Observations& o = t->observations;
  o.kind = GetEnum<ObsKind>(s, kNumObsKinds, "observations.kind");
  o.height = s->Get<int32_t>("observations.height");
  o.width = s->Get<int32_t>("observations.width");
  o.dim = s->Get<int32_t>("observations.dim");
  s->GetArray(&o.pixels, SIZE_MAX, "observations.pixels");
  s->GetArray(&o.features, SIZE_MAX, "observations.features");
  const auto side_ok = [](int32_t v) { return v >= 1 && v <= WireLimits::kMaxImageSide; };
  switch (o.kind) {
    case ObsKind::kNone:
      if (o.height || o.width || o.dim || !o.pixels.empty() || !o.features.empty()) {
        Reject(RejectReason::kShapeMismatch, "observations");
      }
      break;
    case ObsKind::kPixels:
      if (!side_ok(o.height) || !side_ok(o.width) || o.dim != 0 || !o.features.empty() ||
          o.pixels.size() != size_t{n} * o.height * o.width * 3) {
        Reject(RejectReason::kShapeMismatch, "observations.pixels");
      }
      break;
    case ObsKind::kFeatures:
      if (o.dim < 1 || o.dim > WireLimits::kMaxFeatureDim || o.height || o.width ||
          !o.pixels.empty() || o.features.size() != size_t{n} * o.dim) {
        Reject(RejectReason::kShapeMismatch, "observations.features");
      }
      CheckAllFinite(o.features, "observations.features");
      break;
  }
}

template <typename R, typename Body>
std::optional<RejectReason> DecodeWith(std::span<const uint8_t> in, R* out, RunId* run, Body body) {
  if (in.size() > Spec(TopicOf<R>::kTopic).max_message_bytes) return RejectReason::kOversized;
  try {
    ByteSource s(in);
    const RunId header_run = GetHeader(TopicOf<R>::kTopic, &s);
    if (run != nullptr) *run = header_run;
    body(&s, out);
    if (s.remaining() != 0) Reject(RejectReason::kOversized, "trailing bytes");
  } catch (const WireError& e) {
    return e.reason;
  }
  return std::nullopt;
}

}  // namespace

void Encode(const Task& r, const RunId& run, std::vector<uint8_t>* out) {
  out->clear();
  ByteSink s(out);
  PutHeader(Topic::kTasks, run, &s);
  s.Put<uint64_t>(r.task_id);
  s.PutString(r.split);
  s.Put<int64_t>(r.episode_id);
  s.Put<uint8_t>(static_cast<uint8_t>(r.protocol));
  s.Put<uint64_t>(r.seed);
  s.Put<uint32_t>(r.attempt);
  s.Put<float>(r.dagger_beta);
  s.Put<uint8_t>(static_cast<uint8_t>(r.expert));
  s.Put<uint64_t>(r.policy_version);
  s.Put<uint64_t>(r.actor_id);
  s.Put<float>(r.temperature);
  s.Put<int32_t>(r.group_size);
  s.Put<uint8_t>(static_cast<uint8_t>(r.route));
  s.Put<uint8_t>(static_cast<uint8_t>(r.observations));
  s.Put<uint8_t>(static_cast<uint8_t>(r.blind));
}

std::optional<RejectReason> Decode(std::span<const uint8_t> in, Task* out, RunId* run) {
  return DecodeWith(in, out, run, [](ByteSource* s, Task* r) {
    r->task_id = s->Get<uint64_t>("task_id");
    s->GetString(&r->split, WireLimits::kMaxString, "split");
    r->episode_id = s->Get<int64_t>("episode_id");
    r->protocol = GetEnum<Protocol>(s, kNumProtocols, "protocol");
    r->seed = s->Get<uint64_t>("seed");
    r->attempt = s->Get<uint32_t>("attempt");
    r->dagger_beta = s->Get<float>("dagger_beta");
    if (!(r->dagger_beta >= 0 && r->dagger_beta <= 1)) {
      Reject(RejectReason::kNonFinite, "dagger_beta");
    }
    r->expert = GetEnum<Expert>(s, kNumExperts, "expert");
    r->policy_version = s->Get<uint64_t>("policy_version");
    r->actor_id = s->Get<uint64_t>("actor_id");
    r->temperature = s->Get<float>("temperature");
    if (!std::isfinite(r->temperature) || r->temperature < 0) {
      Reject(RejectReason::kNonFinite, "temperature");
    }
    r->group_size = s->Get<int32_t>("group_size");
    if (r->group_size < 1 || static_cast<size_t>(r->group_size) > WireLimits::kMaxTrajectories) {
      Reject(RejectReason::kShapeMismatch, "group_size");
    }
    r->route = GetEnum<GroRoute>(s, kNumGroRoutes, "route");
    r->observations = GetEnum<ObsKind>(s, kNumObsKinds, "observations");
    if (r->observations == ObsKind::kNone) Reject(RejectReason::kBadEnum, "observations");
    r->blind = GetEnum<Blind>(s, kNumBlinds, "blind");
  });
}

void Encode(const Rollout& r, const RunId& run, std::vector<uint8_t>* out) {
  out->clear();
  size_t bytes = 256;
  for (const Trajectory& t : r.trajectories) {
    bytes += 160 + t.steps.size() * 35 + t.positions.size() * 12 + t.observations.pixels.size() +
             t.observations.features.size() * 4;
  }
  out->reserve(bytes);
  ByteSink s(out);
  PutHeader(Topic::kRollouts, run, &s);
  s.Put<uint64_t>(r.task_id);
  s.Put<uint64_t>(r.actor_id);
  s.Put<uint64_t>(r.policy_version);
  s.PutString(r.split);
  s.Put<int64_t>(r.episode_id);
  s.Put<uint8_t>(static_cast<uint8_t>(r.kind));
  s.Put<int32_t>(r.prefix_length);
  s.Put<uint8_t>(static_cast<uint8_t>(r.probe_end));
  s.Put<uint32_t>(static_cast<uint32_t>(r.trajectories.size()));
  for (const Trajectory& t : r.trajectories) PutTrajectory(t, &s);
}

std::optional<RejectReason> Decode(std::span<const uint8_t> in, Rollout* out, RunId* run) {
  return DecodeWith(in, out, run, [](ByteSource* s, Rollout* r) {
    r->task_id = s->Get<uint64_t>("task_id");
    r->actor_id = s->Get<uint64_t>("actor_id");
    r->policy_version = s->Get<uint64_t>("policy_version");
    s->GetString(&r->split, WireLimits::kMaxString, "split");
    r->episode_id = s->Get<int64_t>("episode_id");
    r->kind = GetEnum<RolloutKind>(s, kNumRolloutKinds, "kind");
    r->prefix_length = s->Get<int32_t>("prefix_length");
    r->probe_end = GetEnum<EndReason>(s, kNumEndReasons, "probe_end");
    const uint32_t n = s->Get<uint32_t>("trajectories");
    if (n > WireLimits::kMaxTrajectories) Reject(RejectReason::kOversized, "trajectories");
    r->trajectories.resize(n);
    for (Trajectory& t : r->trajectories) GetTrajectory(s, &t);
    const size_t first_steps = n > 0 ? r->trajectories[0].steps.size() : 0;
    if (r->prefix_length < 0 || static_cast<size_t>(r->prefix_length) > first_steps ||
        (r->kind != RolloutKind::kRectification && r->prefix_length != 0)) {
      Reject(RejectReason::kShapeMismatch, "prefix_length");
    }
  });
}

void Encode(const Weights& r, const RunId& run, std::vector<uint8_t>* out) {
  out->clear();
  out->reserve(kWireHeaderBytes + 40 + r.parameters.size() * sizeof(float));
  ByteSink s(out);
  PutHeader(Topic::kWeights, run, &s);
  s.Put<uint64_t>(r.version);
  s.Put<uint64_t>(r.architecture_hash);
  s.Put<double>(r.published_at);
  s.PutArray(r.parameters.data(), r.parameters.size());
}

std::optional<RejectReason> Decode(std::span<const uint8_t> in, Weights* out, RunId* run) {
  return DecodeWith(in, out, run, [](ByteSource* s, Weights* r) {
    r->version = s->Get<uint64_t>("version");
    r->architecture_hash = s->Get<uint64_t>("architecture_hash");
    r->published_at = s->Get<double>("published_at");
    if (!std::isfinite(r->published_at)) Reject(RejectReason::kNonFinite, "published_at");
    s->GetArray(&r->parameters, SIZE_MAX, "parameters");
    CheckAllFinite(r->parameters, "parameters");
  });
}

void Encode(const Status& r, const RunId& run, std::vector<uint8_t>* out) {
  out->clear();
  ByteSink s(out);
  PutHeader(Topic::kStatus, run, &s);
  s.Put<uint64_t>(r.actor_id);
  s.PutString(r.host);
  s.Put<int32_t>(r.pid);
  s.Put<int32_t>(r.slots);
  for (uint64_t v : {r.weights_version, r.env_steps, r.episodes, r.rollouts}) s.Put<uint64_t>(v);
  for (uint64_t v : r.rejected_samples) s.Put<uint64_t>(v);
  s.Put<double>(r.wall_seconds);
  for (uint64_t v : {r.oracle_steps, r.groups, r.rectifications}) s.Put<uint64_t>(v);
  for (uint64_t v : r.probe_ends) s.Put<uint64_t>(v);
  for (double v : {r.seconds_render, r.seconds_env, r.seconds_inference, r.seconds_transport,
                   r.weights_latency_seconds}) {
    s.Put<double>(v);
  }
  s.Put<uint64_t>(r.weights_skipped);
}

std::optional<RejectReason> Decode(std::span<const uint8_t> in, Status* out, RunId* run) {
  return DecodeWith(in, out, run, [](ByteSource* s, Status* r) {
    r->actor_id = s->Get<uint64_t>("actor_id");
    s->GetString(&r->host, WireLimits::kMaxString, "host");
    r->pid = s->Get<int32_t>("pid");
    r->slots = s->Get<int32_t>("slots");
    if (r->slots < 0) Reject(RejectReason::kShapeMismatch, "slots");
    r->weights_version = s->Get<uint64_t>("weights_version");
    r->env_steps = s->Get<uint64_t>("env_steps");
    r->episodes = s->Get<uint64_t>("episodes");
    r->rollouts = s->Get<uint64_t>("rollouts");
    for (uint64_t& v : r->rejected_samples) v = s->Get<uint64_t>("rejected_samples");
    r->wall_seconds = s->Get<double>("wall_seconds");
    if (!std::isfinite(r->wall_seconds) || r->wall_seconds < 0) {
      Reject(RejectReason::kNonFinite, "wall_seconds");
    }
    r->oracle_steps = s->Get<uint64_t>("oracle_steps");
    r->groups = s->Get<uint64_t>("groups");
    r->rectifications = s->Get<uint64_t>("rectifications");
    for (uint64_t& v : r->probe_ends) v = s->Get<uint64_t>("probe_ends");
    const std::pair<double*, const char*> times[] = {
        {&r->seconds_render, "seconds_render"},
        {&r->seconds_env, "seconds_env"},
        {&r->seconds_inference, "seconds_inference"},
        {&r->seconds_transport, "seconds_transport"},
        {&r->weights_latency_seconds, "weights_latency_seconds"}};
    for (const auto& [v, name] : times) {
      *v = s->Get<double>(name);
      if (!std::isfinite(*v) || *v < 0) Reject(RejectReason::kNonFinite, name);
    }
    r->weights_skipped = s->Get<uint64_t>("weights_skipped");
  });
}

void Encode(const Control& r, const RunId& run, std::vector<uint8_t>* out) {
  out->clear();
  ByteSink s(out);
  PutHeader(Topic::kControl, run, &s);
  s.Put<uint64_t>(r.sequence);
  s.Put<uint8_t>(static_cast<uint8_t>(r.command));
  s.Put<uint64_t>(r.weights_version);
  s.PutString(r.argument);
  s.PutString(r.run_name);
  s.PutString(r.learner);
}

std::optional<RejectReason> Decode(std::span<const uint8_t> in, Control* out, RunId* run) {
  return DecodeWith(in, out, run, [](ByteSource* s, Control* r) {
    r->sequence = s->Get<uint64_t>("sequence");
    r->command = GetEnum<ControlCommand>(s, kNumControlCommands, "command");
    r->weights_version = s->Get<uint64_t>("weights_version");
    s->GetString(&r->argument, WireLimits::kMaxString, "argument");
    s->GetString(&r->run_name, WireLimits::kMaxString, "run_name");
    s->GetString(&r->learner, WireLimits::kMaxString, "learner");
  });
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
  static constexpr std::string_view kNames[kNumRejectReasons] = {
      "bad_header", "wrong_version", "truncated",          "oversized",  "shape_mismatch",
      "non_finite", "bad_enum",      "bad_policy_version", "incomplete", "foreign_run"};
  const int i = static_cast<int>(reason);
  return i >= 0 && i < kNumRejectReasons ? kNames[i] : "unknown";
}

}  // namespace budvln::transport
