#include "sample_records.h"

#include <cstring>

namespace budvln::transport::testing {

Task MakeTask(Rng* rng) {
  Task t;
  t.task_id = rng->Next();
  t.split = "train";
  t.episode_id = static_cast<int64_t>(rng->UniformInt(100000));
  t.protocol = static_cast<Protocol>(rng->UniformInt(kNumProtocols));
  t.seed = rng->Next();
  t.attempt = static_cast<uint32_t>(rng->UniformInt(3));
  t.dagger_beta = static_cast<float>(rng->Uniform());
  t.policy_version = rng->UniformInt(50);
  t.actor_id = rng->Next();
  t.temperature = static_cast<float>(rng->Uniform());
  t.group_size = static_cast<int32_t>(1 + rng->UniformInt(8));
  t.route = static_cast<GroRoute>(rng->UniformInt(kNumGroRoutes));
  t.observations = rng->UniformInt(2) ? ObsKind::kFeatures : ObsKind::kPixels;
  t.blind = static_cast<Blind>(rng->UniformInt(kNumBlinds));
  t.expert = static_cast<Expert>(rng->UniformInt(kNumExperts));
  return t;
}

Rollout MakeRollout(Rng* rng, ObsKind kind, int trajectories, int steps, int side, int dim) {
  Rollout r;
  r.task_id = rng->Next();
  r.actor_id = rng->Next();
  r.policy_version = rng->UniformInt(1000);
  r.split = "train";
  r.episode_id = static_cast<int64_t>(rng->UniformInt(100000));
  r.kind = RolloutKind::kGroup;
  r.probe_end = EndReason::kStop;
  r.trajectories.resize(trajectories);
  for (Trajectory& t : r.trajectories) {
    t.steps.resize(steps);
    for (Step& s : t.steps) {
      s.action = static_cast<Action>(rng->UniformInt(kNumActions));
      for (float& lp : s.logprobs) lp = static_cast<float>(-rng->Uniform(0.01, 5.0));
      s.pose.position = {static_cast<float>(rng->Normal()), 0.f, static_cast<float>(rng->Normal())};
      s.pose.yaw = static_cast<float>(rng->Uniform(-3.14, 3.14));
      s.collision = rng->Bernoulli(0.1);
      s.label =
          rng->Bernoulli(0.5) ? static_cast<uint8_t>(rng->UniformInt(kNumActions)) : Step::kNoLabel;
    }
    t.positions.resize(steps + 1);
    for (Vec3f& p : t.positions) p = {static_cast<float>(rng->Normal()), 0.f, 1.f};
    t.metrics = {rng->Uniform(0, 10),
                 1,
                 1,
                 rng->Uniform(0, 3),
                 rng->Uniform(0, 20),
                 rng->Uniform(),
                 rng->Uniform(),
                 rng->Uniform(),
                 steps};
    t.end_reason = EndReason::kStop;
    t.temperature = 0.4f;
    Observations& o = t.observations;
    o.kind = kind;
    if (kind == ObsKind::kPixels) {
      o.height = o.width = side;
      o.pixels.resize(size_t(steps) * side * side * 3);
      // Fast fill: 8 bytes of randomness at a time.
      for (size_t i = 0; i < o.pixels.size(); i += 8) {
        const uint64_t v = rng->Next();
        std::memcpy(o.pixels.data() + i, &v, std::min<size_t>(8, o.pixels.size() - i));
      }
    } else if (kind == ObsKind::kFeatures) {
      o.dim = dim;
      o.features.resize(size_t(steps) * dim);
      for (float& f : o.features) f = static_cast<float>(rng->Normal());
    }
  }
  return r;
}

Rollout MakeDepthRollout(Rng* rng, bool rgb, int trajectories, int steps, int side) {
  Rollout r = MakeRollout(rng, ObsKind::kPixels, trajectories, steps, side);
  for (Trajectory& t : r.trajectories) {
    Observations& o = t.observations;
    if (!rgb) o.pixels.clear();
    o.depth.resize(size_t(steps) * side * side);
    for (uint16_t& d : o.depth) d = static_cast<uint16_t>(rng->UniformInt(65536));
  }
  return r;
}

Weights MakeWeights(Rng* rng, size_t parameters, uint64_t version) {
  Weights w;
  w.version = version;
  w.architecture_hash = 0xC0FFEE;
  w.published_at = 1.7e9 + rng->Uniform(0, 1e6);
  w.parameters.resize(parameters);
  for (size_t i = 0; i < parameters; ++i) w.parameters[i] = static_cast<float>(i % 977) * 1e-3f;
  if (parameters > 0) w.parameters[0] = static_cast<float>(rng->Normal());
  return w;
}

Status MakeStatus(Rng* rng) {
  Status s;
  s.actor_id = rng->Next();
  s.host = "host-" + std::to_string(rng->UniformInt(100));
  s.pid = static_cast<int32_t>(rng->UniformInt(60000));
  s.slots = static_cast<int32_t>(rng->UniformInt(16));
  s.weights_version = rng->UniformInt(100);
  s.env_steps = rng->Next() >> 20;
  s.episodes = rng->UniformInt(1000);
  s.rollouts = rng->UniformInt(1000);
  for (uint64_t& n : s.rejected_samples) n = rng->UniformInt(10);
  s.wall_seconds = rng->Uniform(0, 1000);
  s.oracle_steps = rng->Next() >> 24;
  s.groups = rng->UniformInt(500);
  s.rectifications = rng->UniformInt(500);
  for (uint64_t& v : s.probe_ends) v = rng->UniformInt(300);
  s.seconds_render = rng->Uniform(0, 100);
  s.seconds_env = rng->Uniform(0, 100);
  s.seconds_inference = rng->Uniform(0, 100);
  s.seconds_transport = rng->Uniform(0, 100);
  s.weights_latency_seconds = rng->Uniform(0, 1);
  s.weights_skipped = rng->UniformInt(3);
  return s;
}

Control MakeControl(Rng* rng) {
  Control c;
  c.sequence = rng->UniformInt(1000);
  c.command = static_cast<ControlCommand>(rng->UniformInt(kNumControlCommands));
  c.weights_version = rng->UniformInt(100);
  c.argument = "val_unseen";
  c.run_name = "run-" + std::to_string(rng->UniformInt(100));
  c.learner = "host pid " + std::to_string(rng->UniformInt(100000)) + " (runs/x)";
  return c;
}

}  // namespace budvln::transport::testing

// Fast DDS 2.9.1 deletes an object through a base pointer of another size
// (RTPSReader::~RTPSReader, StatisticsReaderImpl), which ASan reports as
// new-delete-type-mismatch inside libfastrtps on every reader deletion.
// Every binary with DDS endpoints links this file; only that check is off.
extern "C" const char* __asan_default_options() { return "new_delete_type_mismatch=0"; }
