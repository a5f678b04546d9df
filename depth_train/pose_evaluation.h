// PoseNet against the stored poses, as SC-SfMLearner's test_pose.py measures it on KITTI odometry: over
// snippets of 5 frames, each frame's pose in the first frame's camera chained from PoseNet's consecutive
// pairs, the translations aligned to the truth by one least-squares scale; ATE = |truth - s x prediction|
// over the snippet's translations / 5, RE = the mean angle of truth_R x prediction_R^-1. Frames are `stride`
// apart (depth.stride: the pairs PoseNet trained on), every frame starts a snippet.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "depth_train/depth_networks.h"
#include "depth_train/frame_store.h"

namespace dcuprl {

struct SnippetPoseError {
  double ate = 0;     // the truth's length unit (metres)
  double re_rad = 0;  // radians
};
// Poses of frames 0..n-1 in frame 0's camera (T_0<-i), truth and prediction.
SnippetPoseError snippet_pose_error(const std::vector<Eigen::Isometry3d>& truth, const std::vector<Eigen::Isometry3d>& predicted);

struct PoseAccuracy {
  int64_t snippets = 0;
  int stride = 1, length = 5;
  double ate_mean = 0, ate_std = 0, re_deg_mean = 0, re_deg_std = 0;
};
// pose on the network input width x height; sequences without poses are skipped (KITTI folders).
PoseAccuracy measure_pose_accuracy(PoseResNet& pose, const FrameStore& store, int64_t width, int64_t height, int stride,
                                   const torch::Device& device);

}  // namespace dcuprl
