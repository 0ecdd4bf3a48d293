// TrainingSession: the phases of a run, on top of a LearnerLoop.
//
//   Pretrain()   IL on oracle demonstrations (Demo tasks), the whole network
//                trained on pixels -> <run>/pretrained.ckpt (the reference
//                policy of the KL term)
//   FineTune()   learner.method from the pretrained weights: BudVLN (GRO
//                tasks: GRPO groups | rectifications), rect_only, grpo_only,
//                dagger (learner/dagger.h: iterations of collection with
//                beta = p^(i+1), aggregation, retraining epochs) or il; with
//                pretrain.freeze_visual_in_finetune the visual encoder is
//                frozen and the tasks ask for features
//   Evaluate()   every episode of a split exactly once with the current
//                weights -> per-episode JSONL, means, leaderboard file
//
// Every update appends one line to metrics.jsonl (losses by kind, routes,
// triggers, rewards, KL, clip fraction, gradient norm, lr, env steps, wall
// time). Each phase ends with a checkpoint.
//
// learner.eval_every = E > 0: the fine-tuning phase evaluates every split of
// data.eval_splits after every E-th update (tag "finetune-<update>"; DAgger:
// at the end of the first iteration that reaches each multiple of E, since
// its state is committed between iterations). An evaluation publishes the
// weights it evaluates first, so with publish_every > 1 it can change which
// weights later rounds use.
//
// Run state (learner/run_state.h): every learner.checkpoint_every updates and
// at the end of every stage (a phase, an evaluation) the session commits its
// state to <run>/state/. After Resume(), Pretrain(), FineTune() and
// Evaluate() skip the stages already finished (an evaluation returns its
// stored means) and continue the phase in progress from its last checkpoint,
// so a resumed run ends with the same weights, evaluations and metrics as an
// uninterrupted one. A checkpoint is committed only where the published
// weights equal the trained ones (always with publish_every = 1).
//
// Thread safety: one thread.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/run_dir.h"
#include "env/dataset.h"
#include "env/metrics.h"
#include "learner/dagger.h"
#include "learner/learner_config.h"
#include "learner/learner_loop.h"
#include "learner/rollout_inbox.h"
#include "learner/run_state.h"
#include "learner/trainer.h"
#include "model/model_config.h"
#include "model/threads.h"

namespace budvln::learner {

struct PretrainConfig {
  int updates = 150;  // IL optimizer steps
  int instructions_per_update = 16;
  double lr = 1e-3;
  double finetune_lr = 1e-4;  // learning rate of the fine-tuning phase
  bool freeze_visual_in_finetune = true;
  std::string checkpoint;  // start from these weights instead of pretraining
  int eval_every = 0;      // updates between evaluations while pretraining (0: none)
};
const config::Section<PretrainConfig>& PretrainConfigSection();

struct DataConfig {
  std::string dir = "data/quickstart";         // dataset root: <dir>/<split>/<split>.json.gz
  std::string generate_preset = "quickstart";  // `budvln train` generates it when missing
  std::vector<std::string> eval_splits = {"val_unseen"};
  int eval_max_episodes = 0;    // 0: every episode of the split
  bool eval_untrained = false;  // also evaluate the freshly initialised policy
  // What every evaluation hides from the policy (Blind): "none",
  // "instruction" or "vision"; the checks that an agent uses both.
  std::string eval_blind = "none";
  // What the run hides from the policy in training and in its own
  // evaluations (a unimodal baseline, trained without the instruction or
  // without vision): the tasks carry it to the actors, and the learner's
  // copy of the instructions is hidden the same way (env::HideWords).
  std::string train_blind = "none";
};
const config::Section<DataConfig>& DataConfigSection();

// The per-episode file of an evaluation in the run directory:
// eval_<tag>_<split>.jsonl (env/confidence.h reads it).
std::string EvalFileName(const std::string& tag, const std::string& split);

struct EvalSummary {
  std::string split, tag;
  env::MeanMetrics mean;
};

class TrainingSession {
 public:
  // Actors need no reconfiguration between phases: each task says what its
  // rollout records (pixels, or features when the visual encoder is frozen),
  // and weights travel in a layout-independent order.
  TrainingSession(const config::Config& config, RunDir* run, LearnerLoop* loop,
                  const model::Threads* threads);

  // Continues from <run>/state/ when it holds a committed state: restores the
  // weights, versions, counters and wall time, and cuts metrics.jsonl back to
  // the checkpoint. Returns false (and changes nothing) when there is none.
  bool Resume();

  void Pretrain();
  void FineTune();
  // Evaluates the current weights; `tag` names the output files.
  EvalSummary Evaluate(const std::string& split, const std::string& tag);
  // What evaluations hide from the policy: data.eval_blind, or else
  // data.train_blind (a blind-trained agent is evaluated as it was trained).
  Blind EvalBlind() const;
  // What training hides from the policy (data.train_blind).
  Blind TrainBlind() const;
  // What training rollouts carry: features when the visual group is frozen
  // or an ONNX encoder sees for the policy, else pixels.
  ObsKind TrainObservations(bool freeze_visual) const;
  // The inbox's checks: rollouts of policy versions >= current - lag, the
  // episode step limit, and the model's frame size and feature size.
  InboxConfig InboxFor(int max_policy_lag) const;

  // Loads weights from a checkpoint into the current policy.
  void LoadWeights(const std::string& checkpoint);

  const env::Dataset& dataset(const std::string& split);

 private:
  void RunPhase(Method method, int updates, int per_update, const std::string& phase);
  void RunDagger(const std::string& phase);
  // Evaluates `weights` (published as version_) on every eval split inside
  // `phase` after `update`, recording each as a finished stage; the caller
  // commits.
  void EvaluateDuring(const std::string& phase, int update, const model::Policy& weights);
  // The work of an evaluation; records nothing in the run state.
  EvalSummary RunEvaluation(const std::string& split, const std::string& tag,
                            const model::Policy& weights);
  // `rollouts`: those collected for this update (their env steps are added);
  // `extra`: keys merged into the line.
  void LogUpdate(const std::string& phase, int update, const UpdateStats& s,
                 const std::vector<Rollout>& rollouts, const nlohmann::json& inbox,
                 const nlohmann::json& extra = nlohmann::json::object());
  std::unique_ptr<model::Policy> MakePolicy(bool freeze_visual) const;
  TokenLookup Tokens();
  // Commits the run state: between stages (trainer == nullptr) or inside a
  // phase after `updates_done` updates (DAgger: and `iterations_done`
  // iterations, with its aggregate).
  void Commit(const Trainer* trainer, const std::string& phase, int updates_done,
              const TaskScheduler::Position& position, const DaggerAggregate* aggregate = nullptr,
              int iterations_done = 0);
  void Finish(const std::string& stage);

  const config::Config& config_;
  LearnerConfig learner_;
  PretrainConfig pretrain_;
  DataConfig data_;
  model::ModelConfig model_;
  uint64_t seed_;
  RunDir* run_;
  LearnerLoop* loop_;
  const model::Threads* threads_;
  std::map<std::string, env::Dataset> datasets_;
  std::unique_ptr<model::Policy> current_;  // the latest weights (between phases)
  uint64_t version_ = 0;
  uint64_t env_steps_ = 0;
  double learner_seconds_ = 0;  // in optimizer updates (forward, backward, step)
  // cpu_base_ + this process's CPU time = the run's (resumed runs add up).
  double cpu_base_ = 0;
  double CpuSeconds() const;  // the run's CPU time so far
  double started_ = 0;
  uint64_t next_task_id_ = 1;
  RunStateStore store_;
  RunState state_;
};

}  // namespace budvln::learner
