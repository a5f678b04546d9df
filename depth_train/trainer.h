// depth_train pretrain / finetune as a library call: SC-SfMLearner training on snippets, checkpoints
// every N iterations (networks, Adam state, iteration) with --resume, metrics to the registry and a CSV,
// a stop on NaN/Inf that keeps the last good checkpoint, and at the end the metric scale calibration
// and the model file.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/motion.h"
#include "depth_train/precision.h"

namespace dcuprl {

class Config;

struct TrainSettings {
  std::string stage = "pretrain";  // pretrain | finetune
  int64_t iterations = 1000;
  int batch_size = 4;
  double learning_rate = 1e-4;
  // depth.pose_learning_rate_factor: PoseNet's learning rate is learning_rate x this (SC-SfMLearner: 1, one
  // rate for both). Its outputs are scaled by 0.01, so at 1 a pose moves about 1e-4 an iteration.
  double pose_learning_rate_factor = 1.0;
  // depth.pose_head_learning_rate_factor: PoseNet's last layer (pose_2) at PoseNet's rate x this. Adam's step
  // is about the rate whatever the gradient's size, so the poses then move as if the reference's 0.01 output
  // scale were 0.01 x this, while the network and its files stay the reference's (1: one rate).
  double pose_head_learning_rate_factor = 1.0;
  int stride = 4;        // snippet (t - s, t, t + s)
  int scales = 1;        // loss scales (the released scripts use 1)
  int layers = 18;
  int width = 160, height = 128;
  double val_fraction = 0.1;
  int64_t checkpoint_every = 250;
  int64_t log_every = 10;
  bool augment = true;
  double photometric_weight = 1.0, smoothness_weight = 0.1, geometry_weight = 0.5;
  bool best_reference = false;  // depth.best_reference: LossWeights::best_reference (SC-Depth's per-pixel choice)
  double supervision_weight = 0.0;  // depth.<stage>.supervision: ground-truth log-depth L1 (not in the paper)
  // depth.<stage>.pose_warmup: the first N iterations also regress PoseNet on the true relative poses
  // (not in the paper; no depth labels): a declared warm start that puts the pose in the loss's basin.
  int64_t pose_warmup = 0;
  // depth.<stage>.pose_regression: PoseNet is regressed on the true poses for the first N iterations (at least
  // pose_warmup, its default), the warp using PoseNet's own poses from pose_warmup on (not in the paper).
  int64_t pose_regression = 0;
  // depth.pose_regression_alone: while regressed beyond the warm start, PoseNet learns from the regression
  // alone; its poses drive the warp without a gradient back to it.
  bool pose_regression_alone = false;
  // depth.pose_adam_reset: PoseNet's Adam moments are cleared at each iteration where what it learns from
  // changes (the regression, the warp's terms, or both). Moments built on one source's gradients make the
  // first steps on another's several times the rate; the depth network's Adam is untouched.
  bool pose_adam_reset = false;
  // depth.pose_warmup_translation_scale: the warm start's translations in units of 1/scale metres, so the
  // depth it implies stays near the network's initial scale (disparity ~5: about 0.2; the scene is metres
  // away) and PoseNet's x 0.01 outputs can reach them. The metric scale is calibrated afterwards anyway,
  // but the unit bounds the nearest depth the network can give: 1 / 10.01 units (SC-SfMLearner's largest
  // disparity), about 1 m at 0.1 (0.91 m after the calibration measured in quick: README, rl_train).
  double pose_warmup_translation_scale = 0.1;
  // depth.warmup_trains_pose_net: false skips PoseNet during the warm start; only for a warm start that
  // covers every iteration (the stage would hand the warp to an untrained PoseNet otherwise).
  bool warmup_trains_pose_net = true;
  std::string scale = "gt_median";  // gt_median | none | fixed (finetune's metric scale)
  double fixed_scale = 1.0;
  int calibration_frames = 200;
  // depth.snapshot_every: every N iterations a model file <out>.snapshots/it_<N>.pt (calibrated like the
  // final one), kept after the run: the depth's quality against iterations. 0: none.
  int64_t snapshot_every = 0;
  SnippetSelection selection;  // depth.select.*: drop static and fast-turning snippets (0 = off)
  // depth.precision: the networks' forward passes in fp32 or bf16 (autocast; the warp, losses, gradients
  // and Adam stay fp32). Resolved against the hardware when the run starts (precision.h).
  Precision precision = Precision::fp32;
  // depth.joint_passes: one DispResNet pass over the snippet's three images and one PoseResNet pass over
  // its four pairs, BatchNorm per image set (snippet_objective.h: the same objective, faster).
  bool joint_passes = false;
};

// Keys depth.* (and depth.<stage>.* overriding them).
TrainSettings read_train_settings(const Config& config, const std::string& stage);

struct TrainRequest {
  std::vector<std::string> data;
  std::string out, init, registry_path = "runs/registry.sqlite", device = "cpu";
  uint64_t seed = 0;
  bool resume = false;
};

struct TrainSummary {
  int64_t iterations = 0;
  double first_loss = 0, last_loss = 0, iterations_per_s = 0, scale = 1.0;
  std::string out;
  bool already_complete = false;  // --resume found the model finished: nothing trained
};

TrainSummary run_training(const TrainSettings& settings, const TrainRequest& request, const std::string& config_json);

}  // namespace dcuprl
