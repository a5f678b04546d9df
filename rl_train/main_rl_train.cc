// rl_train: train Depth-CUPRL (CURL-SAC + prioritized replay on predicted depth) or a comparison method.
#include <ATen/Parallel.h>

#include <cstdio>

#include <opencv2/core.hpp>

#include "core/cli.h"
#include "core/error.h"
#include "core/threads.h"
#include "depth_train/precision.h"
#include "rl_train/rl_trainer.h"

int main(int argc, char** argv) {
  using namespace dcuprl;
  CLI::App app("Train the agent: Depth-CUPRL (CURL-SAC with prioritized replay on 3 stacked depth maps) or one of\n"
               "the paper's comparison methods, with periodic deterministic evaluations.", "rl_train");
  CommonOptions common;
  add_common_options(app, common);
  RlRequest req;
  std::string method = "depth_cuprl";
  int64_t steps = 0;
  app.add_option("--method", method, "depth_cuprl | curl_depth | curl_rgb | sac_cnn_prio")->capture_default_str();
  app.add_option("--world", req.world, "shipped world name or procedural:SEED")->capture_default_str();
  app.add_option("--out", req.out, "run folder, e.g. runs/quick/rl/depth_cuprl")->required();
  app.add_option("--depth-model", req.depth_model, "depth model file (depth_train finetune's output)");
  app.add_option("--depth-source", req.depth_source, "model | groundtruth (rendered depth, an upper bound)")->capture_default_str();
  app.add_option("--steps", steps, "override rl.steps (env steps in all)")->check(CLI::PositiveNumber);
  app.add_option("--seed", req.seed, "seed of initialisation, episodes, sampling and noise")->capture_default_str();
  app.add_flag("--resume", req.resume, "continue the run in --out from its checkpoint");
  app.add_option("--device", req.device, "cpu | cuda")->capture_default_str();
  std::string precision;
  app.add_option("--precision", precision, "fp32 | bf16 (conv trunks and the depth network): override rl.precision");
  app.add_flag("--quiet", req.quiet, "no learning-curve table at the end");

  return run_cli(app, argc, argv, [&] {
    Config config = load_config(common);
    allow_other_sections(config, "rl");
    if (req.device != "cpu" && req.device != "cuda") throw InputError("--device " + req.device + ": expected cpu or cuda");
    configured_precision(config, "rl.precision", precision, req.device);
    RlSettings settings = read_rl_settings(config, method);
    if (steps > 0) settings.steps = steps;
    config.check_all_keys_known();
    if (common.print_config) {
      std::fputs(config.resolved_yaml().c_str(), stdout);
      return;
    }
    req.registry_path = common.registry_path;
    cv::setNumThreads(1);
    at::set_num_threads(thread_budget());
    const RlSummary s = run_rl_training(settings, req, stage_config_json(config));
    if (!req.quiet) {
      std::printf("%s: %s on %s, %lld steps, %lld updates, %lld episodes, %.1f steps/s\n", req.out.c_str(),
                  settings.method.name.c_str(), req.world.c_str(), static_cast<long long>(s.steps),
                  static_cast<long long>(s.updates), static_cast<long long>(s.episodes), s.steps_per_s);
      std::fputs(format_learning_curve(s).c_str(), stdout);
    }
  });
}
