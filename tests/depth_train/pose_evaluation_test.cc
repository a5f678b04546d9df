// PoseNet's accuracy as test_pose.py measures it: the snippet error on hand-worked cases, and the whole
// measurement on collected sequences against the stored poses, with a PoseNet that predicts no motion.
#include <gtest/gtest.h>

#include <cmath>

#include <torch/torch.h>

#include "collected_stage1.h"
#include "depth_train/pose_evaluation.h"

using namespace dcuprl;
using namespace dcuprl::testing;

namespace {

Eigen::Isometry3d pose_at(const Eigen::Vector3d& t, double yaw = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = t;
  return T;
}

}  // namespace

TEST(PoseEvaluation, AScaledPredictionHasNoErrorAndAnOrthogonalOneItsWholePath) {
  std::vector<Eigen::Isometry3d> truth, half, sideways;
  for (int i = 0; i < 5; ++i) {
    truth.push_back(pose_at({1.0 * i, 0, 0}, 0.1 * i));
    half.push_back(pose_at({0.5 * i, 0, 0}, 0.1 * i));
    sideways.push_back(pose_at({0, 1.0 * i, 0}, 0.1 * i + (i > 0 ? 0.05 : 0.0)));
  }
  const SnippetPoseError exact = snippet_pose_error(truth, half);  // the scale alignment takes the factor 2
  EXPECT_NEAR(exact.ate, 0.0, 1e-12);
  EXPECT_NEAR(exact.re_rad, 0.0, 1e-12);
  // Orthogonal translations align with scale 0: ATE = |truth translations| / 5 = sqrt(0+1+4+9+16) / 5;
  // four of five rotations are 0.05 rad off.
  const SnippetPoseError off = snippet_pose_error(truth, sideways);
  EXPECT_NEAR(off.ate, std::sqrt(30.0) / 5.0, 1e-12);
  EXPECT_NEAR(off.re_rad, 4 * 0.05 / 5.0, 1e-12);
}

// A PoseNet whose last layer is zero predicts no motion: every snippet's error is then the stored path's
// own length and turn, computed here from the body poses directly (norms and angles do not depend on the
// camera's mounting or the pose vector's convention).
TEST(PoseEvaluation, AStillPoseNetScoresThePathsOwnLengthAndTurn) {
  const std::string data = collected_stage1();  // 3 sequences of 14 frames
  auto store = open_frame_store(data);
  PoseResNet pose;
  {
    torch::NoGradGuard no_grad;
    auto last = pose->decoder[3]->as<torch::nn::Conv2d>();
    last->weight.zero_();
    last->bias.zero_();
  }
  const int stride = 2;
  const PoseAccuracy acc = measure_pose_accuracy(pose, *store, 96, 64, stride, torch::kCPU);
  double ate = 0, re = 0;
  int64_t snippets = 0;
  for (const StoredSequence& s : store->sequences()) {
    ASSERT_EQ(s.pose.size(), static_cast<size_t>(s.frames) * 7);
    for (int64_t t = 0; t + 4 * stride < s.frames; ++t) {
      const double* p0 = &s.pose[static_cast<size_t>(t) * 7];
      const Eigen::Quaterniond q0(p0[3], p0[4], p0[5], p0[6]);
      double squared = 0, angles = 0;
      for (int i = 1; i < 5; ++i) {
        const double* p = &s.pose[static_cast<size_t>(t + i * stride) * 7];
        squared += (Eigen::Vector3d(p[0], p[1], p[2]) - Eigen::Vector3d(p0[0], p0[1], p0[2])).squaredNorm();
        angles += q0.normalized().angularDistance(Eigen::Quaterniond(p[3], p[4], p[5], p[6]).normalized());
      }
      ate += std::sqrt(squared) / 5.0;
      re += angles / 5.0;
      ++snippets;
    }
  }
  ASSERT_EQ(snippets, 3 * (14 - 4 * stride));
  EXPECT_EQ(acc.snippets, snippets);
  EXPECT_GT(ate, 0.0);
  EXPECT_NEAR(acc.ate_mean, ate / static_cast<double>(snippets), 1e-9);
  EXPECT_NEAR(acc.re_deg_mean, re / static_cast<double>(snippets) * 180.0 / M_PI, 1e-6);
}
