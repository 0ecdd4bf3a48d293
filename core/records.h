// The records actors, learner and transport share (docs/design.md "Records"):
// plain structs with no behaviour. Env produces Episodes and metrics, actors
// produce Rollouts, the learner consumes them and produces Tasks and Weights,
// transport moves all of them between processes.
//
// Conventions (docs/reference.md "The task"): Y is up; yaw 0 faces -Z; a positive yaw
// turns left (counter-clockwise seen from above); distances in metres, angles
// in radians. Dataset coordinates are double (they round-trip R2R-CE files
// exactly); per-step poses in rollouts are float (compact on the wire).
//
// Every record travels inside one run (core/run_id.h): the run's id is in the
// header of each message (transport/codec.h), not in these structs, and the
// transport delivers a record only to endpoints of the same run.
//
// Observations of a trajectory are kept as one contiguous block (not one
// buffer per step) so a trajectory crosses the transport in one copy and the
// learner can view all its frames as one tensor.
#pragma once

#include <array>
#include <concepts>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace budvln {

using Vec3d = std::array<double, 3>;
using Vec3f = std::array<float, 3>;

enum class Action : uint8_t { kStop = 0, kForward = 1, kTurnLeft = 2, kTurnRight = 3 };
inline constexpr int kNumActions = 4;

struct Pose {
  Vec3f position{};
  float yaw = 0.f;
};

// One instruction-following episode, as in an R2R_VLNCE_v1-3 file (field names
// in the file in comments). Several episodes may share a trajectory_id (path).
struct Episode {
  int64_t episode_id = 0;                            // episode_id
  int64_t trajectory_id = 0;                         // trajectory_id
  std::string scene_id;                              // scene_id, e.g. "gen/house_003/house_003.glb"
  Vec3d start_position{};                            // start_position
  std::array<double, 4> start_rotation{0, 0, 0, 1};  // start_rotation [x, y, z, w]
  Vec3d goal_position{};                             // goals[0].position
  double goal_radius = 3.0;                          // goals[0].radius
  double geodesic_distance = 0.0;                    // info.geodesic_distance
  std::vector<Vec3d> reference_path;                 // reference_path, start through goal
  std::string instruction_text;                      // instruction.instruction_text
  std::vector<int32_t> instruction_tokens;           // instruction.instruction_tokens (zero padded)
  // Ground truth from {split}_gt.json.gz; empty when the split has none.
  std::vector<uint8_t> gt_actions;  // actions, ending in STOP (0)
  std::vector<Vec3d> gt_locations;  // locations, forward_steps + 1 of them
  int32_t gt_forward_steps = 0;     // forward_steps
};

// What the learner asks an actor to do with an episode.
enum class Protocol : uint8_t {
  kDemo = 0,    // oracle follows the reference path (IL data)
  kGro = 1,     // BudVLN: greedy probe, then group or rectification
  kDagger = 2,  // mixed oracle/policy execution, every state labelled
  kEval = 3,    // evaluation, full metrics
};
inline constexpr int kNumProtocols = 4;

// How a GRO task routes after the greedy probe (ablations are configuration):
enum class GroRoute : uint8_t {
  kAdaptive = 0,     // BudVLN: group if the probe succeeded, else rectify
  kAlwaysGroup = 1,  // GRPO only
  kNeverGroup = 2,   // rectification only (a succeeding probe yields nothing to train)
};
inline constexpr int kNumGroRoutes = 3;

// Who labels DAgger's visited states (learner.dagger_expert): the shortest
// path to the goal from wherever the agent is (VLN-CE's DAgger), or the
// waypoint oracle, which follows the reference path's remaining waypoints
// first (so beta = 1 reproduces the demonstration).
enum class Expert : uint8_t { kGoal = 0, kWaypoints = 1 };
inline constexpr int kNumExperts = 2;

// What a trajectory's observations are (Observations below).
enum class ObsKind : uint8_t { kNone = 0, kPixels = 1, kFeatures = 2 };
inline constexpr int kNumObsKinds = 3;

// What an evaluation hides from the policy, to measure how much it relies
// on it: kInstruction replaces every word by the unknown token (the length
// stays), kVision every frame by a uniform grey one (data.eval_blind).
enum class Blind : uint8_t { kNone = 0, kInstruction = 1, kVision = 2 };
inline constexpr int kNumBlinds = 3;
// "none", "instruction", "vision".
constexpr const char* BlindName(Blind b) {
  switch (b) {
    case Blind::kNone:
      return "none";
    case Blind::kInstruction:
      return "instruction";
    case Blind::kVision:
      return "vision";
  }
  return "?";
}

struct Task {
  uint64_t task_id = 0;  // unique within a learner run
  std::string split;     // dataset split the episode belongs to
  int64_t episode_id = 0;
  Protocol protocol = Protocol::kEval;
  uint64_t seed = 0;              // every random choice of the rollout derives from it
  uint32_t attempt = 0;           // re-issues of the same task after a lease expired
  float dagger_beta = 0.f;        // DAgger: probability of executing the oracle action
  Expert expert = Expert::kGoal;  // DAgger: who labels the visited states
  // The weights version the task must run with: an actor holding older
  // weights waits for this version before starting the task, so a rollout
  // depends only on (policy_version, seed). 0: whatever the actor has.
  uint64_t policy_version = 0;
  // The actor the task is addressed to (its Status.actor_id): every actor of
  // the run reads the tasks topic and takes only its own. 0: any actor of
  // the run may take it.
  uint64_t actor_id = 0;
  // How to run it, so an actor needs no learner settings: the sampling
  // temperature of group members (kGro), DAgger and stochastic evaluation
  // (0: greedy); the group size G and the route (kGro).
  float temperature = 0.4f;
  int32_t group_size = 4;
  GroRoute route = GroRoute::kAdaptive;
  // What training rollouts carry per step: kPixels (RGB frames) or kFeatures
  // (the visual encoder's features, when the learner keeps it frozen).
  ObsKind observations = ObsKind::kPixels;
  Blind blind = Blind::kNone;  // an ablation: what the policy is not shown
};

// How a trajectory ended.
enum class EndReason : uint8_t {
  kStop = 0,           // the policy (or the oracle) called STOP
  kStepLimit = 1,      // ran out of steps
  kOffTrack = 2,       // probe trigger: too far from the reference path / heading
  kStall = 3,          // probe trigger: no new reference waypoint for too long
  kPrematureStop = 4,  // probe trigger: STOP far from the goal
  kForcedStop = 5,     // probe trigger: in the goal zone but no STOP in time
};
inline constexpr int kNumEndReasons = 6;

// "stop", "step_limit", "off_track", "stall", "premature_stop", "forced_stop".
constexpr const char* EndReasonName(EndReason r) {
  switch (r) {
    case EndReason::kStop:
      return "stop";
    case EndReason::kStepLimit:
      return "step_limit";
    case EndReason::kOffTrack:
      return "off_track";
    case EndReason::kStall:
      return "stall";
    case EndReason::kPrematureStop:
      return "premature_stop";
    case EndReason::kForcedStop:
      return "forced_stop";
  }
  return "?";
}

// The metrics of one episode, as habitat-lab / VLN-CE define them.
struct EpisodeMetrics {
  double distance_to_goal = 0;         // NE: geodesic distance at the end
  double success = 0;                  // STOP called and NE < 3.0
  double oracle_success = 0;           // distance_to_goal < 3.0 at some step (start included)
  double oracle_navigation_error = 0;  // min distance_to_goal along the path
  double path_length = 0;              // sum of Euclidean step lengths (TL)
  double spl = 0;                      // success * L* / max(L*, path_length)
  double ndtw = 0;                     // exp(-DTW / (|R| * 3.0))
  double sdtw = 0;                     // success * ndtw
  int32_t steps_taken = 0;             // every action, STOP included
};

// One step of a trajectory: the action taken from observation t.
struct Step {
  Action action = Action::kStop;
  // log pi(a | history) of all four actions under the behaviour policy at the
  // trajectory's `temperature` (for a GRPO group, the sampling temperature,
  // also for the greedy probe, whose argmax is that distribution's mode).
  std::array<float, kNumActions> logprobs{};
  Pose pose;               // pose at which observation t was taken
  bool collision = false;  // the action was a forward move that was clamped
  // Expert label (DAgger: oracle action at this state; rectification: the
  // oracle action of the continuation). kNoLabel where there is none.
  uint8_t label = kNoLabel;
  static constexpr uint8_t kNoLabel = 255;
};

// All observations of a trajectory, one per step, contiguous.
struct Observations {
  ObsKind kind = ObsKind::kNone;
  // kPixels: the frames the policy sees (model.inputs): RGB as height x
  // width x 3 uint8 (HWC) per step, depth as height x width uint16 per step,
  // or both; what the policy does not see is left empty. kFeatures: dim
  // floats per step.
  int32_t height = 0, width = 0, dim = 0;
  std::vector<uint8_t> pixels;  // steps * height * width * 3, or empty
  // Depth clipped to [0, render.max_depth_m] and divided by it (VLN-CE's
  // normalisation), as round(x * 65535): model::DepthToWire.
  std::vector<uint16_t> depth;  // steps * height * width, or empty
  std::vector<float> features;  // steps * dim
};

struct Trajectory {
  std::vector<Step> steps;
  Observations observations;  // one per step (same count as steps)
  EpisodeMetrics metrics;
  EndReason end_reason = EndReason::kStop;
  std::vector<Vec3f> positions;  // agent positions, start included, one per step + 1
  // Temperature of the distribution in Step::logprobs (> 0). Whether actions
  // were sampled from it or taken greedily is the protocol's business.
  float temperature = 1.f;
};

// What a rollout carries (docs/design.md "Who does what in BudVLN").
enum class RolloutKind : uint8_t {
  kGroup = 0,          // GRPO: G trajectories from one start, the greedy probe first
  kRectification = 1,  // the probe's prefix up to the anchor + the oracle continuation
  kDagger = 2,         // DAgger: every step labelled with the oracle action
  kDemo = 3,           // oracle demonstration
  kEval = 4,           // evaluation: metrics and path (observations optional)
};
inline constexpr int kNumRolloutKinds = 5;

struct Rollout {
  uint64_t task_id = 0;
  uint64_t actor_id = 0;        // random per actor start (Status::actor_id)
  uint64_t policy_version = 0;  // weights version that produced it
  std::string split;
  int64_t episode_id = 0;
  RolloutKind kind = RolloutKind::kEval;
  // Rectification: steps [0, prefix_length) are the agent's own (not trained
  // on); steps from prefix_length on are the oracle continuation from the
  // anchor. Zero for other kinds.
  int32_t prefix_length = 0;
  EndReason probe_end = EndReason::kStop;  // how the greedy probe ended (kGro)
  std::vector<Trajectory> trajectories;
};

// The trainable parameters, broadcast by the learner.
struct Weights {
  uint64_t version = 0;
  uint64_t architecture_hash = 0;  // actors refuse weights of another architecture
  // When the learner wrote them, seconds since the Unix epoch on its clock:
  // actors report how long the broadcast took (Status::weights_latency_seconds).
  double published_at = 0;
  std::vector<float> parameters;  // one flat buffer
};

// What the learner tells every actor (docs/design.md "control" topic). Each command
// supersedes the previous one; `sequence` increases with every command so an
// actor can tell a new command from a repeat.
enum class ControlCommand : uint8_t {
  kRun = 0,       // collect rollouts for the tasks it receives
  kPause = 1,     // finish the current step, then wait
  kStop = 2,      // finish the current task and exit
  kEvaluate = 3,  // evaluate `weights_version` (then keep running)
};
inline constexpr int kNumControlCommands = 4;

struct Control {
  uint64_t sequence = 0;
  ControlCommand command = ControlCommand::kRun;
  uint64_t weights_version = 0;  // kEvaluate: the version to evaluate
  std::string argument;          // free-form detail, e.g. the split to evaluate
  // The run's name (run.name of the learner), so an actor started with
  // `actors.join: NAME` can find the run's id among the runs on a domain.
  std::string run_name;
  // Who the learner process is ("host pid P (run directory)"): a different
  // value with the same run id is that run's learner restarted (--resume).
  std::string learner;
};

// How many reasons a reader has to drop a received sample, and their names
// in order (the reasons are transport::RejectReason, transport/reject.h;
// their names are here because Status counts samples by reason).
inline constexpr int kNumRejectReasons = 10;
inline constexpr const char* kRejectReasonNames[kNumRejectReasons] = {
    "bad_header", "wrong_version", "truncated",          "oversized",  "shape_mismatch",
    "non_finite", "bad_enum",      "bad_policy_version", "incomplete", "foreign_run"};

// Heartbeat of an actor.
struct Status {
  uint64_t actor_id = 0;  // random per actor start: which actor of the run this is
  std::string host;
  int32_t pid = 0;
  int32_t slots = 0;             // tasks the actor can hold at once (its env copies)
  uint64_t weights_version = 0;  // version the actor currently runs
  uint64_t env_steps = 0;        // counters since the actor started
  uint64_t episodes = 0;
  uint64_t rollouts = 0;
  // Received samples that failed validation, by transport::RejectReason.
  std::array<uint64_t, kNumRejectReasons> rejected_samples{};
  double wall_seconds = 0;
  uint64_t oracle_steps = 0;  // actions chosen by the oracle
  uint64_t groups = 0, rectifications = 0;
  std::array<uint64_t, kNumEndReasons> probe_ends{};  // how GRO probes ended, by EndReason
  // Where the actor's time went: rendering, env stepping (protocols
  // included), policy inference, and the transport (taking tasks and
  // weights, writing rollouts).
  double seconds_render = 0, seconds_env = 0, seconds_inference = 0, seconds_transport = 0;
  // From the learner's write of `weights_version` (Weights::published_at) to
  // this actor's taking it, on the two hosts' clocks (so only as exact as
  // their agreement; one host: exact). 0 before the first weights.
  double weights_latency_seconds = 0;
  // Published weight versions this actor never ran: a newer one had arrived
  // before it could install them (normal while it is busy with a rollout
  // when the learner publishes twice), or it missed them.
  uint64_t weights_skipped = 0;
};

// ---- Field lists --------------------------------------------------------------
//
// ForEachField(f, r...) calls f(field, r.member...) once per member of a
// record, for one record or several of the same type side by side (const or
// not), in wire order (transport/codec.cc writes the members in this order).
// Everything generic over a record's members derives from these lists: the
// wire codec, the run state's and metrics lines' JSON (learner/run_state.cc),
// the learner's sums of actor counters (learner/learner_loop.cc), the metric
// means (env/metrics.cc), the per-episode evaluation files and the tests'
// equality. tests/core/records_test.cc counts each struct's members and fails
// when a list misses one, so a new member is added to its list or a test says
// which.
//
// Episode has no list: its files are VLN-CE's nested JSON, which
// env/dataset.cc maps by hand.

// A member as its list names it. `name` is the member's key in JSON (a '.'
// nests it: "seconds.render" is {"seconds": {"render": ...}}). `counter`
// (Status): a count since the actor started, which only grows; the learner
// sums counters over actors, and only they are written to JSON. An array
// indexed by an enum names its elements (`element`), and JSON writes it as
// {name: value}.
struct Field {
  const char* name;
  bool counter = false;
  const char* (*element)(int) = nullptr;
};

// R is T or const T.
template <typename R, typename T>
concept RecordOf = std::same_as<std::remove_const_t<R>, T>;

template <typename F, typename... R>
requires(sizeof...(R) > 0 && (RecordOf<R, Pose> && ...)) constexpr void ForEachField(F&& f,
                                                                                     R&... r) {
  f(Field{"position"}, r.position...);
  f(Field{"yaw"}, r.yaw...);
}

template <typename F, typename... R>
requires(sizeof...(R) > 0 && (RecordOf<R, Task> && ...)) constexpr void ForEachField(F&& f,
                                                                                     R&... r) {
  f(Field{"task_id"}, r.task_id...);
  f(Field{"split"}, r.split...);
  f(Field{"episode_id"}, r.episode_id...);
  f(Field{"protocol"}, r.protocol...);
  f(Field{"seed"}, r.seed...);
  f(Field{"attempt"}, r.attempt...);
  f(Field{"dagger_beta"}, r.dagger_beta...);
  f(Field{"expert"}, r.expert...);
  f(Field{"policy_version"}, r.policy_version...);
  f(Field{"actor_id"}, r.actor_id...);
  f(Field{"temperature"}, r.temperature...);
  f(Field{"group_size"}, r.group_size...);
  f(Field{"route"}, r.route...);
  f(Field{"observations"}, r.observations...);
  f(Field{"blind"}, r.blind...);
}

// The names are the keys of the per-episode evaluation files
// (eval_<tag>_<split>.jsonl).
template <typename F, typename... R>
requires(sizeof...(R) > 0 &&
         (RecordOf<R, EpisodeMetrics> && ...)) constexpr void ForEachField(F&& f, R&... r) {
  f(Field{"ne"}, r.distance_to_goal...);
  f(Field{"success"}, r.success...);
  f(Field{"oracle_success"}, r.oracle_success...);
  f(Field{"oracle_ne"}, r.oracle_navigation_error...);
  f(Field{"path_length"}, r.path_length...);
  f(Field{"spl"}, r.spl...);
  f(Field{"ndtw"}, r.ndtw...);
  f(Field{"sdtw"}, r.sdtw...);
  f(Field{"steps"}, r.steps_taken...);
}

// The wire stores a trajectory's steps by column, in this order.
template <typename F, typename... R>
requires(sizeof...(R) > 0 && (RecordOf<R, Step> && ...)) constexpr void ForEachField(F&& f,
                                                                                     R&... r) {
  f(Field{"action"}, r.action...);
  f(Field{"label"}, r.label...);
  f(Field{"collision"}, r.collision...);
  f(Field{"logprobs"}, r.logprobs...);
  f(Field{"pose"}, r.pose...);
}

template <typename F, typename... R>
requires(sizeof...(R) > 0 &&
         (RecordOf<R, Observations> && ...)) constexpr void ForEachField(F&& f, R&... r) {
  f(Field{"kind"}, r.kind...);
  f(Field{"height"}, r.height...);
  f(Field{"width"}, r.width...);
  f(Field{"dim"}, r.dim...);
  f(Field{"pixels"}, r.pixels...);
  f(Field{"depth"}, r.depth...);
  f(Field{"features"}, r.features...);
}

template <typename F, typename... R>
requires(sizeof...(R) > 0 &&
         (RecordOf<R, Trajectory> && ...)) constexpr void ForEachField(F&& f, R&... r) {
  f(Field{"steps"}, r.steps...);
  f(Field{"metrics"}, r.metrics...);
  f(Field{"end_reason"}, r.end_reason...);
  f(Field{"temperature"}, r.temperature...);
  f(Field{"positions"}, r.positions...);
  f(Field{"observations"}, r.observations...);
}

template <typename F, typename... R>
requires(sizeof...(R) > 0 && (RecordOf<R, Rollout> && ...)) constexpr void ForEachField(F&& f,
                                                                                        R&... r) {
  f(Field{"task_id"}, r.task_id...);
  f(Field{"actor_id"}, r.actor_id...);
  f(Field{"policy_version"}, r.policy_version...);
  f(Field{"split"}, r.split...);
  f(Field{"episode_id"}, r.episode_id...);
  f(Field{"kind"}, r.kind...);
  f(Field{"prefix_length"}, r.prefix_length...);
  f(Field{"probe_end"}, r.probe_end...);
  f(Field{"trajectories"}, r.trajectories...);
}

template <typename F, typename... R>
requires(sizeof...(R) > 0 && (RecordOf<R, Weights> && ...)) constexpr void ForEachField(F&& f,
                                                                                        R&... r) {
  f(Field{"version"}, r.version...);
  f(Field{"architecture_hash"}, r.architecture_hash...);
  f(Field{"published_at"}, r.published_at...);
  f(Field{"parameters"}, r.parameters...);
}

template <typename F, typename... R>
requires(sizeof...(R) > 0 && (RecordOf<R, Control> && ...)) constexpr void ForEachField(F&& f,
                                                                                        R&... r) {
  f(Field{"sequence"}, r.sequence...);
  f(Field{"command"}, r.command...);
  f(Field{"weights_version"}, r.weights_version...);
  f(Field{"argument"}, r.argument...);
  f(Field{"run_name"}, r.run_name...);
  f(Field{"learner"}, r.learner...);
}

inline constexpr const char* EndReasonAt(int i) { return EndReasonName(static_cast<EndReason>(i)); }
inline constexpr const char* RejectReasonAt(int i) { return kRejectReasonNames[i]; }

template <typename F, typename... R>
requires(sizeof...(R) > 0 && (RecordOf<R, Status> && ...)) constexpr void ForEachField(F&& f,
                                                                                       R&... r) {
  f(Field{"actor_id"}, r.actor_id...);
  f(Field{"host"}, r.host...);
  f(Field{"pid"}, r.pid...);
  f(Field{"slots"}, r.slots...);
  f(Field{"weights_version"}, r.weights_version...);
  f(Field{"env_steps", true}, r.env_steps...);
  f(Field{"episodes", true}, r.episodes...);
  f(Field{"rollouts", true}, r.rollouts...);
  f(Field{"rejected_samples", true, RejectReasonAt}, r.rejected_samples...);
  f(Field{"seconds.wall", true}, r.wall_seconds...);
  f(Field{"oracle_steps", true}, r.oracle_steps...);
  f(Field{"groups", true}, r.groups...);
  f(Field{"rectifications", true}, r.rectifications...);
  f(Field{"probe_ends", true, EndReasonAt}, r.probe_ends...);
  f(Field{"seconds.render", true}, r.seconds_render...);
  f(Field{"seconds.env", true}, r.seconds_env...);
  f(Field{"seconds.inference", true}, r.seconds_inference...);
  f(Field{"seconds.transport", true}, r.seconds_transport...);
  f(Field{"weights_latency_seconds"}, r.weights_latency_seconds...);
  f(Field{"weights_skipped", true}, r.weights_skipped...);
}

// How many members a record's list visits.
template <typename T>
int ListedFields() {
  int n = 0;
  T record{};
  ForEachField([&n](const Field&, const auto&) { ++n; }, record);
  return n;
}

}  // namespace budvln
