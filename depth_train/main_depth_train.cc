// depth_train: pretrain / finetune the SC-SfMLearner depth network, evaluate it, predict depth.
#include <ATen/Parallel.h>

#include <cstdio>
#include <sstream>

#include <opencv2/core.hpp>

#include "core/cli.h"
#include "core/error.h"
#include "core/threads.h"
#include "depth_train/evaluation.h"
#include "depth_train/interchange.h"
#include "depth_train/precision.h"
#include "depth_train/trainer.h"

namespace {

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace dcuprl;
  CLI::App app("Train, evaluate and run the SC-SfMLearner depth network (DispResNet + PoseResNet).", "depth_train");
  app.require_subcommand(1);
  app.fallthrough();  // --config, --registry, ... may follow the subcommand
  CommonOptions common;
  add_common_options(app, common);

  TrainRequest train;
  std::string data, device = "cpu", precision;
  int64_t iterations = 0;
  int batch_size = 0;
  auto add_train = [&](const std::string& name, const std::string& about) {
    CLI::App* sub = app.add_subcommand(name, about);
    sub->add_option("--data", data, "sequences files and/or KITTI-layout folders, comma-separated")->required();
    sub->add_option("--out", train.out, "model file, e.g. runs/quick/depth/" + name + ".pt")->required();
    sub->add_option("--init", train.init, "start from this model file (finetune: the pretrained model)");
    sub->add_option("--iterations", iterations, "override depth." + name + ".iterations")->check(CLI::PositiveNumber);
    sub->add_option("--batch-size", batch_size, "override depth.batch_size")->check(CLI::PositiveNumber);
    sub->add_option("--seed", train.seed, "seed of initialisation, split, batches and augmentation")->capture_default_str();
    sub->add_flag("--resume", train.resume, "continue from the checkpoint beside --out");
    sub->add_option("--device", device, "cpu | cuda | auto")->capture_default_str();
    sub->add_option("--precision", precision, "fp32 | bf16: override depth.precision (bf16 needs the hardware; else fp32)");
    return sub;
  };
  CLI::App* pretrain = add_train("pretrain", "train from scratch (default data: collect over procedural worlds)");
  CLI::App* finetune = add_train("finetune", "continue training on the navigation world, then calibrate the metric scale");

  EvalRequest eval;
  CLI::App* eval_cmd = app.add_subcommand("eval", "depth metrics against ground truth, with a constant-depth baseline");
  eval_cmd->add_option("--model", eval.model, "model file")->required();
  eval_cmd->add_option("--data", eval.data, "sequences file with ground-truth depth")->required();
  eval_cmd->add_option("--samples", eval.samples_png, "write RGB | ground truth | prediction rows to this PNG");
  eval_cmd->add_option("--every", eval.every, "evaluate every n-th frame")->capture_default_str()->check(CLI::PositiveNumber);
  eval_cmd->add_option("--device", device, "cpu | cuda | auto")->capture_default_str();
  eval_cmd->add_option("--precision", precision, "fp32 | bf16 inference: override depth.precision");

  PredictRequest predict;
  CLI::App* predict_cmd = app.add_subcommand("predict", "metric depth for every frame (depth_predictions HDF5)");
  predict_cmd->add_option("--model", predict.model, "model file")->required();
  predict_cmd->add_option("--data", predict.data, "sequences file or KITTI folder")->required();
  predict_cmd->add_option("--out", predict.out, "output HDF5 file")->required();
  predict_cmd->add_option("--device", device, "cpu | cuda | auto")->capture_default_str();
  predict_cmd->add_option("--precision", precision, "fp32 | bf16 inference: override depth.precision");

  ImportRequest import_req;
  CLI::App* import_cmd = app.add_subcommand(
      "import", "a model file from torchvision or SC-SfMLearner weights (then: pretrain or finetune --init it)");
  import_cmd->add_option("--out", import_req.out, "model file to write, e.g. runs/imagenet_init.pt")->required();
  import_cmd->add_option("--encoder-weights", import_req.encoder_weights,
                         "torchvision ResNet state_dict (resnet18-*.pth): both encoders, as SC-SfMLearner's --with-pretrain "
                         "(with depth.layers 50: DispResNet's)");
  import_cmd->add_option("--pose-encoder-weights", import_req.pose_encoder_weights,
                         "torchvision ResNet18 state_dict for PoseResNet's encoder (always a ResNet18)");
  import_cmd->add_option("--disp", import_req.disp, "SC-SfMLearner DispResNet checkpoint (dispnet_*.pth.tar)");
  import_cmd->add_option("--pose", import_req.pose, "SC-SfMLearner PoseResNet checkpoint (exp_pose_*.pth.tar)");
  import_cmd->add_option("--seed", import_req.seed, "seed of what no file sets (the decoders)")->capture_default_str();

  ExportRequest export_req;
  std::string export_format;
  CLI::App* export_cmd = app.add_subcommand("export", "a model file as SC-SfMLearner checkpoints");
  export_cmd->add_option("--model", export_req.model, "model file")->required();
  export_cmd->add_option("--format", export_format, "scsfm: dispnet_checkpoint.pth.tar and exp_pose_checkpoint.pth.tar")
      ->required()->check(CLI::IsMember({"scsfm"}));
  export_cmd->add_option("--out", export_req.out_dir, "folder for the checkpoints")->required();

  return run_cli(app, argc, argv, [&] {
    Config config = load_config(common);
    allow_other_sections(config, "depth");
    cv::setNumThreads(1);
    at::set_num_threads(thread_budget());
    const Precision resolved = configured_precision(config, "depth.precision", precision, device);
    const DepthGraph graph = read_depth_graph(config);  // eval and predict run it; every command checks it
    if (*pretrain || *finetune) {
      const std::string stage = *pretrain ? "pretrain" : "finetune";
      const std::string other = *pretrain ? "finetune" : "pretrain";
      // Flags go into the configuration, so the run's recorded config is the one that ran (a --set value
      // they replace is still checked: Config keeps it).
      if (iterations > 0) config.set_override("depth." + stage + ".iterations=" + std::to_string(iterations));
      if (batch_size > 0) config.set_override("depth.batch_size=" + std::to_string(batch_size));
      const TrainSettings settings = read_train_settings(config, stage);
      {
        // The other stage's keys and values too, so a misspelt one is an error whichever stage runs. On a
        // copy: the run records its own stage's values only.
        Config both = config;
        read_train_settings(both, other);
        both.check_all_keys_known();
      }
      config.allow_subtree("depth." + other);
      config.check_all_keys_known();
      if (common.print_config) {
        std::fputs(config.resolved_yaml().c_str(), stdout);
        return;
      }
      train.data = split_commas(data);
      train.registry_path = common.registry_path;
      train.device = device;
      const TrainSummary s = run_training(settings, train, stage_config_json(config));
      if (s.already_complete) {
        std::printf("%s: already complete: %lld iterations, metric scale %.4f\n", s.out.c_str(),
                    static_cast<long long>(s.iterations), s.scale);
        return;
      }
      std::printf("%s: %lld iterations, loss %.4f -> %.4f, %.2f it/s, metric scale %.4f\n", s.out.c_str(),
                  static_cast<long long>(s.iterations), s.first_loss, s.last_loss, s.iterations_per_s, s.scale);
      return;
    }
    const TrainSettings import_settings = *import_cmd ? read_train_settings(config, "pretrain") : TrainSettings{};
    const TrainSettings eval_settings = *eval_cmd ? read_train_settings(config, "finetune") : TrainSettings{};  // PoseNet's stride
    config.allow_subtree("depth");
    config.check_all_keys_known();
    if (common.print_config) {
      std::fputs(config.resolved_yaml().c_str(), stdout);
      return;
    }
    if (*import_cmd) {
      import_req.registry_path = common.registry_path;
      import_req.config_json = stage_config_json(config);
      run_import(import_settings, import_req);
      std::printf("%s: written\n", import_req.out.c_str());
      return;
    }
    if (*export_cmd) {
      export_req.registry_path = common.registry_path;
      run_export(export_req);
      std::printf("%s: dispnet_checkpoint.pth.tar and exp_pose_checkpoint.pth.tar written\n", export_req.out_dir.c_str());
      return;
    }
    if (*eval_cmd) {
      eval.registry_path = common.registry_path;
      eval.pose_stride = eval_settings.stride;
      eval.device = device;
      eval.precision = resolved;
      eval.graph = graph;
      const EvalSummary s = run_eval(eval);
      std::fputs(format_eval_table(s).c_str(), stdout);
      return;
    }
    predict.registry_path = common.registry_path;
    predict.device = device;
    predict.precision = resolved;
    predict.graph = graph;
    run_predict(predict);
    std::printf("%s: written\n", predict.out.c_str());
  });
}
