#include "rl_train/training_log.h"

#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/registry.h"
#include "core/step_csv.h"
#include "core/tensorboard_events.h"

namespace fs = std::filesystem;

namespace dcuprl {

namespace {
constexpr const char* kEvalHeader =
    "step,eval_mean_return,eval_best_return,eval_successes,eval_episodes,train_mean_return,train_episodes,"
    "critic_loss,actor_loss,temperature_loss,curl_loss,alpha,q_mean,eval_moving_successes,eval_mean_path_m,steps_per_s";
constexpr const char* kEpisodeHeader = "step,episode,return,steps,crashed,path_length_m";
}  // namespace

TrainingLog::TrainingLog(const std::string& out, int64_t resume_step, Registry& registry, int64_t run_id)
    : registry_(registry), run_id_(run_id) {
  const fs::path dir = out;
  fs::create_directories(dir);
  keep_csv_rows_through((dir / "eval.csv").string(), kEvalHeader, resume_step);
  keep_csv_rows_through((dir / "episodes.csv").string(), kEpisodeHeader, resume_step);
  eval_csv_.open(dir / "eval.csv", std::ios::app);
  episode_csv_.open(dir / "episodes.csv", std::ios::app);
  if (!eval_csv_ || !episode_csv_) throw RunError(out + ": cannot write eval.csv or episodes.csv (read-only folder?)");
  events_ = std::make_unique<EventWriter>((dir / "tensorboard").string(), resume_step);
}

TrainingLog::~TrainingLog() = default;

void TrainingLog::episode(const TrainingEpisode& e) {
  episode_csv_ << e.step << "," << e.episode << "," << e.episode_return << "," << e.steps << "," << (e.crashed ? 1 : 0) << ","
               << e.path_length_m << "\n";
  const std::pair<const char*, double> columns[] = {{"episode", static_cast<double>(e.episode)}, {"return", e.episode_return},
                                                    {"steps", static_cast<double>(e.steps)}, {"crashed", e.crashed ? 1.0 : 0.0},
                                                    {"path_length_m", e.path_length_m}};
  for (const auto& [column, value] : columns) events_->scalar(e.step, std::string("episodes/") + column, value);
  registry_.add_metric(run_id_, e.step, "train_return", e.episode_return);
}

void TrainingLog::evaluation(const TrainingEvaluation& e) {
  char row[512];
  std::snprintf(row, sizeof(row), "%lld,%.4f,%.4f,%d,%d,%.4f,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%.3f,%.3f",
                static_cast<long long>(e.step), e.mean_return, e.best_return, e.successes, e.episodes, e.train_mean_return,
                e.train_episodes, e.critic_loss, e.actor_loss, e.temperature_loss, e.curl_loss, e.alpha, e.q_mean,
                e.moving_successes, e.mean_path_m, e.steps_per_s);
  eval_csv_ << row << "\n";
  eval_csv_.flush();
  episode_csv_.flush();
  // eval.csv's columns: all to TensorBoard, all but the two episode counts to the registry.
  struct Column {
    const char* name;
    double value;
    bool to_registry;
  };
  const Column columns[] = {
      {"eval_mean_return", e.mean_return, true}, {"eval_best_return", e.best_return, true},
      {"eval_successes", static_cast<double>(e.successes), true}, {"eval_episodes", static_cast<double>(e.episodes), false},
      {"train_mean_return", e.train_mean_return, true}, {"train_episodes", static_cast<double>(e.train_episodes), false},
      {"critic_loss", e.critic_loss, true}, {"actor_loss", e.actor_loss, true},
      {"temperature_loss", e.temperature_loss, true}, {"curl_loss", e.curl_loss, true}, {"alpha", e.alpha, true},
      {"q_mean", e.q_mean, true}, {"eval_moving_successes", static_cast<double>(e.moving_successes), true},
      {"eval_mean_path_m", e.mean_path_m, true}, {"steps_per_s", e.steps_per_s, true}};
  for (const Column& c : columns) {
    events_->scalar(e.step, std::string("eval/") + c.name, c.value);
    if (c.to_registry) registry_.add_metric(run_id_, e.step, c.name, c.value);
  }
  events_->flush();
}

}  // namespace dcuprl
