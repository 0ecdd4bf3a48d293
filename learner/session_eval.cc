// TrainingSession's evaluations: every episode of a split exactly once,
// greedily, with given weights; the per-episode file, the predictions
// file, the means with their path-clustered intervals (env/confidence.h)
// and a metrics.jsonl line; as a finished stage of the run state, or inside
// a phase (EvaluateDuring).
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/log.h"
#include "env/confidence.h"
#include "env/record_json.h"
#include "learner/session.h"
#include "learner/session_internal.h"

namespace budvln::learner {

using session_internal::InboxCounts;
using session_internal::InboxDelta;
using session_internal::NowSeconds;
using session_internal::ProgressLine;

EvalSummary TrainingSession::Evaluate(const std::string& split, const std::string& tag) {
  const std::string stage = "eval/" + tag + "/" + split;
  if (state_.Finished(stage)) return {split, tag, state_.evaluations.at(stage)};
  EvalSummary summary = RunEvaluation(split, tag, *current_);
  state_.evaluations[stage] = summary.mean;
  Finish(stage);
  return summary;
}

void TrainingSession::EvaluateDuring(const std::string& phase, int update,
                                     const model::Policy& weights) {
  const std::string tag = fmt::format("{}-{}", phase, update);
  for (const std::string& split : data_.eval_splits) {
    const std::string stage = fmt::format("eval/{}/{}", tag, split);
    if (state_.Finished(stage)) continue;
    const EvalSummary e = RunEvaluation(split, tag, weights);
    spdlog::info("[{}] {} SR {:.1f} SPL {:.1f} NE {:.2f} ({} episodes)", tag, split,
                 100 * e.mean.success, 100 * e.mean.spl, e.mean.distance_to_goal, e.mean.episodes);
    state_.evaluations[stage] = e.mean;
    state_.finished.push_back(stage);
  }
}

std::string EvalFileName(const std::string& tag, const std::string& split) {
  return "eval_" + tag + "_" + split + ".jsonl";
}

EvalSummary TrainingSession::RunEvaluation(const std::string& split, const std::string& tag,
                                           const model::Policy& weights) {
  const env::Dataset& ds = dataset(split);
  std::vector<int64_t> ids;
  for (const auto& e : ds.episodes) {
    if (data_.eval_max_episodes > 0 && static_cast<int>(ids.size()) >= data_.eval_max_episodes) {
      break;
    }
    ids.push_back(e.episode_id);
  }
  TaskScheduler scheduler(split, ids, seed_,
                          std::chrono::duration_cast<TaskScheduler::Clock::duration>(
                              std::chrono::duration<double>(learner_.lease_seconds)));
  scheduler.set_position({0, 0, next_task_id_});
  RolloutInbox inbox(InboxFor(0), &scheduler);
  // `weights` are those of version_ (a resumed run publishes them again
  // under the same version).
  if (version_ == 0) ++version_;
  if (loop_->published_version() != version_) loop_->Publish(weights, version_);
  ProgressLine progress;
  const auto inbox_before = InboxCounts(inbox);
  Task how;
  how.protocol = Protocol::kEval;
  how.temperature = 0.f;  // greedy
  how.blind = EvalBlind();
  auto tasks = scheduler.IssueEach(how, ids, TaskScheduler::Clock::now());
  const auto rollouts =
      loop_->Round(std::move(tasks), &scheduler, &inbox, [&](size_t done, size_t total) {
        progress.Show(fmt::format("[eval {} {}] {}/{} episodes", tag, split, done, total),
                      done == total || done % 25 == 0);
      });
  progress.End();
  next_task_id_ = scheduler.position().next_task_id;

  env::MetricsTable table;
  std::vector<env::EvaluatedEpisode> evaluated;
  env::Predictions predictions;
  std::ofstream per_episode(run_->File(EvalFileName(tag, split)));
  const double turn = config_.GetFloat("env.turn_deg") * M_PI / 180.0;
  for (const Rollout& r : rollouts) {
    if (r.trajectories.empty()) continue;  // the actor could not run it (counted there)
    const Trajectory& t = r.trajectories[0];
    table.Add(r.episode_id, t.metrics);
    const Episode* episode = ds.Find(r.episode_id);
    BUDVLN_CHECK(episode != nullptr);  // the inbox accepts only the split's episodes
    evaluated.push_back({r.episode_id, episode->trajectory_id, t.metrics});
    // The metrics under EpisodeMetrics' list names (core/records.h), which
    // env::ReadEvaluation reads back.
    nlohmann::json line = env::ToJson(t.metrics);
    line["episode_id"] = r.episode_id;
    line["trajectory_id"] = episode->trajectory_id;
    per_episode << line.dump() << "\n";
    auto& pred = predictions[r.episode_id];
    for (size_t i = 0; i < t.positions.size(); ++i) {
      env::PredictionStep p;
      p.position = {t.positions[i][0], t.positions[i][1], t.positions[i][2]};
      if (i < t.steps.size()) {
        p.heading = t.steps[i].pose.yaw;
      } else if (!t.steps.empty()) {
        const Step& last = t.steps.back();
        p.heading = last.pose.yaw + (last.action == Action::kTurnLeft    ? turn
                                     : last.action == Action::kTurnRight ? -turn
                                                                         : 0.0);
        p.stop = last.action == Action::kStop;
      }
      pred.push_back(p);
    }
  }
  env::WritePredictions(predictions,
                        run_->File("predictions_" + tag + "_" + split + ".json").string());
  EvalSummary summary{split, tag, table.Mean()};
  // 95% intervals, bootstrapped over reference paths (env/confidence.h).
  nlohmann::json ci = nlohmann::json::object();
  int64_t paths = 0;
  if (!evaluated.empty()) {
    const env::Summary s = env::Summarize(evaluated, {});
    paths = s.paths;
    for (int i = 0; i < env::kNumReportedMetrics; ++i) {
      const env::Interval& v = s.metrics[i];
      ci[env::kReportedMetrics[i].name] = {v.low, v.high};
    }
  }
  nlohmann::json j = {{"phase", "eval"},
                      {"tag", tag},
                      {"split", split},
                      {"blind", BlindName(how.blind)},
                      {"version", version_},
                      {"env_steps", env_steps_},
                      {"wall_seconds", NowSeconds() - started_},
                      {"cpu_seconds", CpuSeconds()},
                      {"metrics", MeanMetricsJson(summary.mean)},
                      {"ci95", ci},
                      {"paths", paths},
                      {"inbox", InboxDelta(inbox_before, inbox)},
                      {"resent_tasks", loop_->resent_tasks()}};
  run_->AppendMetrics(j.dump());
  return summary;
}

}  // namespace budvln::learner
