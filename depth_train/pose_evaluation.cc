#include "depth_train/pose_evaluation.h"

#include <cmath>

#include "core/progress.h"
#include "depth_train/inverse_warp.h"
#include "depth_train/network_input.h"
#include "depth_train/snippet_dataset.h"

namespace dcuprl {
namespace {

constexpr int kSnippetLength = 5;  // test_pose.py's

// PoseNet's T_{t+stride <- t} for every t of a sequence, a batch of pairs at a time.
std::vector<Eigen::Isometry3d> predicted_steps(PoseResNet& pose, const FrameStore& store, size_t sequence, int64_t width,
                                               int64_t height, int stride, const torch::Device& device, Progress& progress) {
  const StoredSequence& seq = store.sequences()[sequence];
  const int64_t pairs = seq.frames - stride, H = seq.height, W = seq.width;
  std::vector<Eigen::Isometry3d> steps;
  std::vector<uint8_t> rgb(static_cast<size_t>(H * W * 3));
  auto frame = [&](int64_t t) {
    store.read_rgb(sequence, t, rgb.data());
    return torch::from_blob(rgb.data(), {1, H, W, 3}, torch::kByte).permute({0, 3, 1, 2}).clone();
  };
  torch::NoGradGuard no_grad;
  constexpr int64_t kBatch = 32;
  for (int64_t start = 0; start < pairs; start += kBatch) {
    const int64_t n = std::min(kBatch, pairs - start);
    std::vector<torch::Tensor> targets, references;
    for (int64_t t = start; t < start + n; ++t) {
      targets.push_back(frame(t));
      references.push_back(frame(t + stride));
    }
    auto input = [&](const std::vector<torch::Tensor>& frames) {
      return normalize_images(resize_images(torch::cat(frames, 0), height, width)).to(device);
    };
    const torch::Tensor vectors = pose->forward(input(targets), input(references)).to(torch::kCPU, torch::kDouble);
    for (int64_t k = 0; k < n; ++k) {
      std::array<double, 6> v{};
      for (int j = 0; j < 6; ++j) v[static_cast<size_t>(j)] = vectors[k][j].item<double>();
      steps.push_back(transform_from_pose_vec(v));
    }
    progress.advance(static_cast<uint64_t>(n));
  }
  return steps;
}

}  // namespace

SnippetPoseError snippet_pose_error(const std::vector<Eigen::Isometry3d>& truth, const std::vector<Eigen::Isometry3d>& predicted) {
  double dot = 0, norm = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    dot += truth[i].translation().dot(predicted[i].translation());
    norm += predicted[i].translation().squaredNorm();
  }
  const double scale = norm > 0 ? dot / norm : 0.0;
  double squared = 0, angles = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    squared += (truth[i].translation() - scale * predicted[i].translation()).squaredNorm();
    const Eigen::Matrix3d R = truth[i].linear() * predicted[i].linear().inverse();
    const double s = Eigen::Vector3d(R(0, 1) - R(1, 0), R(1, 2) - R(2, 1), R(0, 2) - R(2, 0)).norm();
    angles += std::atan2(s, R.trace() - 1.0);
  }
  const double n = static_cast<double>(truth.size());
  return {std::sqrt(squared) / n, angles / n};
}

PoseAccuracy measure_pose_accuracy(PoseResNet& pose, const FrameStore& store, int64_t width, int64_t height, int stride,
                                   const torch::Device& device) {
  PoseAccuracy acc;
  acc.stride = stride;
  acc.length = kSnippetLength;
  const int64_t span = static_cast<int64_t>(kSnippetLength - 1) * stride;
  uint64_t pairs = 0;
  for (const StoredSequence& s : store.sequences()) {
    if (!s.pose.empty() && s.frames > span) pairs += static_cast<uint64_t>(s.frames - stride);
  }
  Progress progress("depth_train eval: PoseNet", pairs, "pairs");
  pose->eval();
  std::vector<SnippetPoseError> errors;
  for (size_t i = 0; i < store.sequences().size(); ++i) {
    const StoredSequence& seq = store.sequences()[i];
    if (seq.pose.empty() || seq.frames <= span) continue;
    const std::vector<Eigen::Isometry3d> steps = predicted_steps(pose, store, i, width, height, stride, device, progress);
    for (int64_t t = 0; t + span < seq.frames; ++t) {
      std::vector<Eigen::Isometry3d> truth{Eigen::Isometry3d::Identity()}, predicted{Eigen::Isometry3d::Identity()};
      for (int k = 0; k + 1 < kSnippetLength; ++k) {
        const int64_t a = t + k * stride, b = a + stride;
        // T_0<-(k+1) = T_0<-k (T_(k+1)<-k)^-1, for the truth and for PoseNet alike
        const Eigen::Isometry3d true_step =
            transform_from_pose_vec(camera_pose_vector(&seq.pose[static_cast<size_t>(a) * 7], &seq.pose[static_cast<size_t>(b) * 7], false));
        truth.push_back(truth.back() * true_step.inverse());
        predicted.push_back(predicted.back() * steps[static_cast<size_t>(a)].inverse());
      }
      errors.push_back(snippet_pose_error(truth, predicted));
    }
  }
  progress.finish();
  acc.snippets = static_cast<int64_t>(errors.size());
  if (errors.empty()) return acc;
  const double n = static_cast<double>(errors.size()), to_deg = 180.0 / M_PI;
  for (const SnippetPoseError& e : errors) {
    acc.ate_mean += e.ate / n;
    acc.re_deg_mean += e.re_rad * to_deg / n;
  }
  for (const SnippetPoseError& e : errors) {  // population std, as numpy's errors.std(0)
    acc.ate_std += (e.ate - acc.ate_mean) * (e.ate - acc.ate_mean) / n;
    acc.re_deg_std += (e.re_rad * to_deg - acc.re_deg_mean) * (e.re_rad * to_deg - acc.re_deg_mean) / n;
  }
  acc.ate_std = std::sqrt(acc.ate_std);
  acc.re_deg_std = std::sqrt(acc.re_deg_std);
  return acc;
}

}  // namespace dcuprl
