// TrainingSession's life: the run's datasets and policies, resuming from
// and committing the run state (learner/run_state.h), and the order of the
// stages: Pretrain (IL, or a given checkpoint), FineTune (a phase of
// session_phase.cc, or DAgger's iterations in session_dagger.cc). The
// evaluations are session_eval.cc's.
#include "learner/session.h"

#include <optional>

#include "core/error.h"
#include "core/log.h"
#include "learner/session_internal.h"
#include "model/checkpoint.h"
#include "model/onnx_encoder.h"

namespace budvln::learner {

using session_internal::NowSeconds;
using session_internal::ProcessCpuSeconds;

TrainingSession::TrainingSession(const config::Config& config, RunDir* run, LearnerLoop* loop,
                                 const model::Threads* threads)
    : config_(config),
      learner_(LearnerConfigSection().Read(config)),
      pretrain_(PretrainConfigSection().Read(config)),
      data_(DataConfigSection().Read(config)),
      model_(model::ReadModelConfig(config)),
      seed_(RunConfigSection().Read(config).seed),
      run_(run),
      loop_(loop),
      threads_(threads),
      started_(NowSeconds()),
      store_(run->File("state")) {
  MethodFromName(learner_.method);  // validates early
  current_ = MakePolicy(false);
}

const env::Dataset& TrainingSession::dataset(const std::string& split) {
  auto it = datasets_.find(split);
  if (it == datasets_.end()) {
    it = datasets_.emplace(split, env::ReadDataset(data_.dir, split)).first;
    if (it->second.vocab.size() > static_cast<size_t>(model_.vocab_size)) {
      Fail("{}: vocabulary of {} words exceeds model.vocab_size {}", data_.dir,
           it->second.vocab.size(), model_.vocab_size);
    }
    // The learner reads instructions only to train on them (Tokens()); the
    // actors hide their own copies by the tasks' `blind`.
    if (TrainBlind() == Blind::kInstruction) {
      for (Episode& e : it->second.episodes) {
        e.instruction_tokens = env::HideWords(e.instruction_tokens);
      }
    }
  }
  return it->second;
}

std::unique_ptr<model::Policy> TrainingSession::MakePolicy(bool freeze_visual) const {
  auto p = std::make_unique<model::Policy>(model_);
  if (current_) p->params().CopyValuesFrom(current_->params());
  if (freeze_visual) p->params().SetTrainable(model::Group::kVisual, false);
  return p;
}

TokenLookup TrainingSession::Tokens() {
  return [this](const std::string& split, int64_t id) -> const std::vector<int32_t>& {
    const Episode* e = dataset(split).Find(id);
    BUDVLN_CHECK(e != nullptr) << "accepted rollout of unknown episode " << id;
    return e->instruction_tokens;
  };
}

void TrainingSession::LoadWeights(const std::string& checkpoint) {
  model::LoadCheckpoint(checkpoint, &current_->params());
}

bool TrainingSession::Resume() {
  std::optional<RunState> s = store_.Load();
  if (!s) return false;
  model::LoadCheckpoint(store_.BaseFile(*s).string(), &current_->params());
  run_->RewindMetrics(s->metrics_lines);
  state_ = *s;
  version_ = s->version;
  env_steps_ = s->env_steps;
  next_task_id_ = s->next_task_id;
  started_ = NowSeconds() - s->wall_seconds;
  learner_seconds_ = s->learner_seconds;
  cpu_base_ = s->cpu_seconds - ProcessCpuSeconds();
  loop_->set_totals(s->actor_totals);
  loop_->set_last_status(s->actor_last);
  spdlog::info(
      "resuming after {}{} (weights version {})",
      s->finished.empty() ? "the start" : s->finished.back(),
      s->phase ? fmt::format(", {} update {}", s->phase->phase, s->phase->updates_done) : "",
      version_);
  return true;
}

void TrainingSession::Commit(const Trainer* trainer, const std::string& phase, int updates_done,
                             const TaskScheduler::Position& position,
                             const DaggerAggregate* aggregate, int iterations_done) {
  state_.version = version_;
  state_.env_steps = env_steps_;
  state_.next_task_id = next_task_id_;
  state_.wall_seconds = NowSeconds() - started_;
  state_.metrics_lines = run_->metrics_lines();
  state_.learner_seconds = learner_seconds_;
  state_.cpu_seconds = CpuSeconds();
  state_.actor_totals = loop_->totals();
  state_.actor_last = loop_->last_status();
  std::string trained, optimizer, aggregated;
  if (trainer) {
    state_.phase =
        PhaseProgress{phase, updates_done, position, iterations_done, aggregate != nullptr};
    trained = model::SerializeCheckpoint(trainer->policy().params());
    optimizer = trainer->optimizer().SerializeState();
    if (aggregate) aggregated = aggregate->Serialize();
  } else {
    state_.phase.reset();
  }
  store_.Save(&state_, model::SerializeCheckpoint(current_->params()), trained, optimizer,
              aggregated);
}

void TrainingSession::Finish(const std::string& stage) {
  state_.finished.push_back(stage);
  Commit(nullptr, "", 0, {});
}

void TrainingSession::Pretrain() {
  if (state_.Finished("pretrain")) return;
  if (!pretrain_.checkpoint.empty()) {
    // A shared start (experiments compare methods from one pretrained policy).
    LoadWeights(pretrain_.checkpoint);
  } else {
    RunPhase(Method::kIl, pretrain_.updates, pretrain_.instructions_per_update, "pretrain");
  }
  model::SaveCheckpoint(run_->File("pretrained.ckpt").string(), current_->params());
  Finish("pretrain");
}

void TrainingSession::FineTune() {
  if (state_.Finished("finetune")) return;
  const Method m = MethodFromName(learner_.method);
  if (m == Method::kDagger) {
    RunDagger("finetune");
  } else {
    RunPhase(m, learner_.updates, learner_.instructions_per_update, "finetune");
  }
  model::SaveCheckpoint(run_->File("finetuned.ckpt").string(), current_->params());
  Finish("finetune");
}

double TrainingSession::CpuSeconds() const { return cpu_base_ + ProcessCpuSeconds(); }

}  // namespace budvln::learner
