#include "evaluate/eval_policy.h"

#include <cmath>

#include "collect/vector_env.h"
#include "core/config.h"
#include "core/error.h"
#include "core/rng.h"
#include "evaluate/episodes_file.h"
#include "rl_train/agent.h"
#include "rl_train/rl_trainer.h"

namespace dcuprl {

namespace {

constexpr char kSampledActionsSuffix[] = ", sampled actions";

class ConstantPolicy : public EvalPolicy {
 public:
  ConstantPolicy(std::string name, float a0, float a1) : name_(std::move(name)), a0_(a0), a1_(a1) {}
  std::string name() const override { return name_; }
  std::string input() const override { return "none"; }
  bool observes() const override { return false; }
  void act(const VectorEnv&, const uint8_t*, const std::vector<int>& envs, float* actions) override {
    for (size_t k = 0; k < envs.size(); ++k) actions[2 * k] = a0_, actions[2 * k + 1] = a1_;
  }

 private:
  std::string name_;
  float a0_, a1_;
};

class RandomPolicy : public EvalPolicy {
 public:
  std::string name() const override { return "random"; }
  std::string input() const override { return "none"; }
  bool observes() const override { return false; }
  void act(const VectorEnv& env, const uint8_t*, const std::vector<int>& envs, float* actions) override {
    for (size_t k = 0; k < envs.size(); ++k) {
      const EnvState& st = env.state(envs[k]);
      Rng rng(derive_seed(st.episode_seed, "evaluate.random_action", static_cast<uint64_t>(st.step)));
      actions[2 * k] = static_cast<float>(rng.uniform(-1, 1));
      actions[2 * k + 1] = static_cast<float>(rng.uniform(-1, 1));
    }
  }
};

class AgentPolicy : public EvalPolicy {
 public:
  AgentPolicy(const AgentCheckpoint& c, const std::string& depth_source, int batch, const std::string& device,
              Precision precision, bool sampled_actions)
      : batch_(batch), sampled_(sampled_actions) {
    RlSettings s = read_rl_settings(Config::from_text(c.config_json, c.agent_dir + "/checkpoint/state.json"), c.method);
    method_ = s.method;
    kind_ = agent_frame_kind(s.method, depth_source);
    trained_kind_ = agent_frame_kind(s.method, c.depth_source);
    AgentOptions opt = s.agent;
    opt.obs_size = c.obs_size;
    opt.crop = c.crop;
    opt.device = device;
    opt.precision = precision;
    stack_ = s.stack;
    action_repeat_ = s.action_repeat;
    agent_ = std::make_unique<Agent>(opt, 0);
    agent_->load(c.weights_dir);
    obs_bytes_ = static_cast<size_t>(opt.in_channels) * static_cast<size_t>(opt.obs_size) * static_cast<size_t>(opt.obs_size);
    padded_.assign(static_cast<size_t>(batch_) * obs_bytes_, 0);
    padded_actions_.resize(static_cast<size_t>(batch_) * 2);
    padded_log_std_.resize(static_cast<size_t>(batch_) * 2);
    obs_size_ = opt.obs_size;
  }
  std::string name() const override { return method_.name; }
  std::string input() const override {
    const std::string trained = trained_kind_ == kind_ ? "" : kTrainedOnInfix + frames_input(trained_kind_);
    return frames_input(kind_) + trained + (sampled_ ? kSampledActionsSuffix : "");
  }
  bool observes() const override { return true; }
  FrameKind frame_kind() const override { return kind_; }
  int obs_size() const override { return obs_size_; }
  int stack() const override { return stack_; }
  int action_repeat() const override { return action_repeat_; }
  void act(const VectorEnv& env, const uint8_t* obs, const std::vector<int>& envs, float* actions) override {
    if (static_cast<int>(envs.size()) > batch_) throw std::logic_error("AgentPolicy: more envs than the batch");
    std::copy(obs, obs + envs.size() * obs_bytes_, padded_.begin());
    std::fill(padded_.begin() + static_cast<std::ptrdiff_t>(envs.size() * obs_bytes_), padded_.end(), 0);
    if (!sampled_) {
      agent_->act(padded_.data(), batch_, true, padded_actions_.data());
      std::copy(padded_actions_.begin(), padded_actions_.begin() + static_cast<std::ptrdiff_t>(2 * envs.size()), actions);
      return;
    }
    agent_->act_gaussian(padded_.data(), batch_, padded_actions_.data(), padded_log_std_.data());
    for (size_t k = 0; k < envs.size(); ++k) {
      const EnvState& st = env.state(envs[k]);
      Rng rng(derive_seed(st.episode_seed, "evaluate.action_noise", static_cast<uint64_t>(st.step)));
      for (size_t j = 2 * k; j < 2 * k + 2; ++j) {
        actions[j] = std::tanh(padded_actions_[j] + static_cast<float>(rng.normal()) * std::exp(padded_log_std_[j]));
      }
    }
  }

 private:
  static std::string frames_input(FrameKind kind) {
    switch (kind) {
      case FrameKind::predicted_depth: return "predicted depth";
      case FrameKind::groundtruth_depth: return kGroundTruthDepthInput;
      case FrameKind::rgb: return "RGB";
    }
    return "?";
  }

  int batch_, stack_ = 3, obs_size_ = 0, action_repeat_ = 1;
  bool sampled_ = false;
  MethodSpec method_;
  FrameKind kind_ = FrameKind::predicted_depth, trained_kind_ = FrameKind::predicted_depth;  // flown, trained on
  std::unique_ptr<Agent> agent_;
  size_t obs_bytes_ = 0;
  std::vector<uint8_t> padded_;
  std::vector<float> padded_actions_, padded_log_std_;  // with sampled_: the Gaussian's mean and log_std
};

}  // namespace

std::unique_ptr<EvalPolicy> make_baseline_policy(const std::string& name) {
  if (name == "random") return std::make_unique<RandomPolicy>();
  if (name == "circle") return std::make_unique<ConstantPolicy>("circle", 1.f, 1.f);
  if (name == "stationary") return std::make_unique<ConstantPolicy>("stationary", -1.f, 0.f);
  throw InputError("--policy " + name + ": expected random, circle or stationary");
}

std::unique_ptr<EvalPolicy> make_agent_policy(const AgentCheckpoint& c, const std::string& depth_source, int batch,
                                              const std::string& device, Precision precision, bool sampled_actions) {
  return std::make_unique<AgentPolicy>(c, depth_source, batch, device, precision, sampled_actions);
}

}  // namespace dcuprl
