// Training snippets (t - s, t, t + s) from one or more frame stores, a seeded train/val split by sequence,
// and batches with SC-SfMLearner's augmentation (horizontal flip, random scale-crop, intrinsics adjusted).
// Every frame must have the network's input size: a mismatch is an InputError naming file and sequence.
#pragma once
#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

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
};

class SnippetDataset {
 public:
  SnippetDataset(const std::vector<std::string>& paths, int stride, int width, int height, double val_fraction,
                 uint64_t split_seed);

  const std::vector<SnippetRef>& train() const { return train_; }
  const std::vector<SnippetRef>& val() const { return val_; }
  const std::vector<std::unique_ptr<FrameStore>>& stores() const { return stores_; }
  // Validation sequences as (store, sequence) pairs, for evaluation on held-out data.
  std::vector<std::pair<int, int>> val_sequences() const { return val_sequences_; }

  // with_depth: also the target's ground truth; an InputError when a sequence has none (KITTI folders).
  SnippetBatch load(const std::vector<SnippetRef>& refs, bool augment, Rng& rng, bool with_depth = false) const;

 private:
  std::vector<std::unique_ptr<FrameStore>> stores_;
  std::vector<SnippetRef> train_, val_;
  std::vector<std::pair<int, int>> val_sequences_;
  int stride_, width_, height_;
};

}  // namespace dcuprl
