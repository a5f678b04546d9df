// Training snippets (t - s, t, t + s) from one or more frame stores, a seeded train/val split by sequence,
// and batches with SC-SfMLearner's augmentation (horizontal flip, random scale-crop, intrinsics adjusted).
// Frames are resized to the network's input size, the intrinsics with them (network_input.h).
// Where a source stores poses, snippets are selected by their motion (core/motion.h: static and fast-turning
// snippets dropped, counted per reason); sources without poses keep every snippet.
#pragma once
#include <torch/torch.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/motion.h"
#include "core/rng.h"
#include "depth_train/frame_store.h"

namespace dcuprl {

struct SnippetRef {
  int store = 0;
  int sequence = 0;
  int64_t center = 0;
};

struct SnippetBatch {
  torch::Tensor target;                   // [B,3,H,W] float 0..1
  std::vector<torch::Tensor> references;  // two of [B,3,H,W]: t - s, t + s
  torch::Tensor K;                        // [B,3,3]
  torch::Tensor target_depth;             // [B,1,H,W] metres, when asked for (same flip and crop)
  // When asked for: the true relative poses in PoseNet's parametrisation (tx ty tz rx ry rz, camera frame,
  // R = Rx Ry Rz; translation in metres x translation_scale), [2,B,6] per reference: T_ref<-tgt and
  // T_tgt<-ref (mirrored with a flipped snippet).
  torch::Tensor ref_from_target, target_from_ref;
};

// Pose vector (tx ty tz rx ry rz) of T_b<-a between two stored body poses (x y z qw qx qy qz, world from
// body), in the camera frame, as PoseResNet parametrises it; mirrored: the same with the image flipped.
std::array<double, 6> camera_pose_vector(const double* pose_a, const double* pose_b, bool mirrored);

class SnippetDataset {
 public:
  SnippetDataset(const std::vector<std::string>& paths, int stride, int width, int height, double val_fraction,
                 uint64_t split_seed, const SnippetSelection& selection = {});

  const std::vector<SnippetRef>& train() const { return train_; }
  const std::vector<SnippetRef>& val() const { return val_; }
  const std::vector<std::unique_ptr<FrameStore>>& stores() const { return stores_; }
  // Validation sequences as (store, sequence) pairs, for evaluation on held-out data.
  std::vector<std::pair<int, int>> val_sequences() const { return val_sequences_; }
  // Snippets the selection dropped (train and val together), and those of sources without poses.
  int64_t dropped_static() const { return dropped_static_; }
  int64_t dropped_rotation() const { return dropped_rotation_; }
  int64_t unselected() const { return unselected_; }

  // with_depth: also the target's ground truth; with_pose: the true relative poses; an InputError when a
  // sequence has none (KITTI folders).
  SnippetBatch load(const std::vector<SnippetRef>& refs, bool augment, Rng& rng, bool with_depth = false,
                    bool with_pose = false, double translation_scale = 1.0) const;

 private:
  std::vector<std::unique_ptr<FrameStore>> stores_;
  std::vector<SnippetRef> train_, val_;
  std::vector<std::pair<int, int>> val_sequences_;
  int stride_, width_, height_;
  int64_t dropped_static_ = 0, dropped_rotation_ = 0, unselected_ = 0;
};

}  // namespace dcuprl
