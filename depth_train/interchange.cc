#include "depth_train/interchange.h"

#include <filesystem>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "core/error.h"
#include "core/sha256.h"
#include "core/registry.h"
#include "depth_train/model_file.h"
#include "depth_train/trainer.h"
#include "depth_train/weight_transfer.h"

namespace dcuprl {
namespace {

void log_transfer(const std::string& path, const std::string& into, const WeightTransfer& t) {
  std::string unused;
  for (const std::string& name : t.unused) unused += (unused.empty() ? "" : ", ") + name;
  spdlog::info("{}: {} tensors into {}; {} unused{}{}", path, t.loaded, into, t.unused.size(), t.unused.empty() ? "" : ": ",
               unused);
}

}  // namespace

void run_import(const TrainSettings& s, const ImportRequest& req) {
  if (req.encoder_weights.empty() && req.pose_encoder_weights.empty() && req.disp.empty() && req.pose.empty()) {
    throw InputError("import: give --encoder-weights, --pose-encoder-weights, --disp or --pose (or several)");
  }
  // PoseResNet is a ResNet18 whatever depth.layers is (as SC-SfMLearner's).
  const std::string pose_encoder =
      !req.pose_encoder_weights.empty() ? req.pose_encoder_weights : s.layers == 18 ? req.encoder_weights : "";
  if (std::filesystem::exists(req.out)) throw InputError(req.out + ": already exists; remove it or choose another --out");
  torch::manual_seed(req.seed);
  DispResNet disp(s.layers, s.scales);
  PoseResNet pose;
  Registry registry(req.registry_path);
  const int64_t run_id = registry.start_run("depth_import", req.out, req.config_json, false, TORCH_VERSION, "");
  registry.record_run(run_id, [&] {
    if (!req.encoder_weights.empty()) {
      log_transfer(req.encoder_weights, "DispResNet's encoder",
                   load_torchvision_encoder(req.encoder_weights, disp->encoder->encoder, 1));
    }
    if (!pose_encoder.empty() && req.pose.empty()) {
      log_transfer(pose_encoder, "PoseResNet's encoder", load_torchvision_encoder(pose_encoder, pose->encoder->encoder, 2));
    } else if (!req.encoder_weights.empty() && req.pose.empty()) {
      spdlog::info("PoseResNet (a ResNet18) starts from --seed: --pose-encoder-weights gives it resnet18 weights");
    }
    if (!req.disp.empty()) log_transfer(req.disp, "DispResNet", load_scsfm_disp(req.disp, disp));
    if (!req.pose.empty()) log_transfer(req.pose, "PoseResNet", load_scsfm_pose(req.pose, pose));
    for (const std::string& input : {req.encoder_weights, req.pose_encoder_weights, req.disp, req.pose}) {
      if (!input.empty()) registry.add_input(run_id, 0, input, sha256_file(input));
    }
    DepthModelMeta meta;
    meta.layers = s.layers;
    meta.width = s.width;
    meta.height = s.height;
    meta.stage = "import";
    meta.config_json = req.config_json;
    save_depth_model(req.out, disp, pose, meta);
    registry.add_file_artifact(run_id, "depth_model", req.out);
  });
}

void run_export(const ExportRequest& req) {
  const DepthModelMeta meta = read_depth_model_meta(req.model);
  DispResNet disp(meta.layers, disparity_scales_of(req.model));
  PoseResNet pose;
  load_depth_model(req.model, disp, &pose);
  const nlohmann::json header = {{"source", req.model},      {"layers", meta.layers}, {"width", meta.width},
                                 {"height", meta.height},    {"scale", meta.scale},   {"scale_kind", meta.scale_kind},
                                 {"iterations", meta.iterations}, {"stage", meta.stage}};
  std::filesystem::create_directories(req.out_dir);
  Registry registry(req.registry_path);
  const int64_t run_id = registry.start_run("depth_export", req.out_dir, "{}", false, TORCH_VERSION, "");
  registry.record_run(run_id, [&] {
    registry.add_input(run_id, registry.run_of_artifact(req.model), req.model, sha256_file(req.model));
    const std::string disp_path = (std::filesystem::path(req.out_dir) / "dispnet_checkpoint.pth.tar").string();
    const std::string pose_path = (std::filesystem::path(req.out_dir) / "exp_pose_checkpoint.pth.tar").string();
    write_state_dict(disp_path, scsfm_disp_tensors(disp), {{"dcuprl_model", header.dump()}});
    write_state_dict(pose_path, scsfm_pose_tensors(pose), {{"dcuprl_model", header.dump()}});
    registry.add_file_artifact(run_id, "scsfm_dispnet", disp_path);
    registry.add_file_artifact(run_id, "scsfm_pose", pose_path);
  });
}

}  // namespace dcuprl
