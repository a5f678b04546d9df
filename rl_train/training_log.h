// What rl_train writes as it learns, in one place: <out>/episodes.csv (a row per training episode),
// <out>/eval.csv (a row per periodic evaluation: the learning curve, loss means, rate), the same values
// in <out>/tensorboard/ (tags episodes/<column>, eval/<column>) and as registry metrics. A resumed run
// first drops what a killed run wrote after its checkpoint's step, so that every file reads as if the
// run had not stopped.
#pragma once
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>

namespace dcuprl {

class EventWriter;
class Registry;

struct TrainingEpisode {
  int64_t step = 0, episode = 0, steps = 0;
  double episode_return = 0, path_length_m = 0;
  bool crashed = false;
};

// A point of the learning curve: a periodic evaluation and the training episodes since the last one.
struct EvalPoint {
  int64_t step = 0;
  double mean_return = 0, best_return = 0;
  int successes = 0, episodes = 0;
  int moving_successes = 0;  // is_moving_success (episode_runner.h)
  double mean_path_m = 0;
  double train_mean_return = 0;
  int train_episodes = 0;
};

// One eval.csv row: the point, the loss terms' means since the last one, the rate.
struct TrainingEvaluation : EvalPoint {
  double critic_loss = 0, actor_loss = 0, temperature_loss = 0, curl_loss = 0, alpha = 0, q_mean = 0;
  double steps_per_s = 0;
};

class TrainingLog {
 public:
  // Opens the files in `out` (created), keeping what they hold through `resume_step` (0: a new run).
  TrainingLog(const std::string& out, int64_t resume_step, Registry& registry, int64_t run_id);
  ~TrainingLog();

  void episode(const TrainingEpisode& e);
  void evaluation(const TrainingEvaluation& e);  // flushes every file

 private:
  Registry& registry_;
  int64_t run_id_;
  std::ofstream eval_csv_, episode_csv_;
  std::unique_ptr<EventWriter> events_;
};

}  // namespace dcuprl
