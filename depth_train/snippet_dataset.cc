#include "depth_train/snippet_dataset.h"

#include <cmath>

#include "core/error.h"

namespace dcuprl {

namespace F = torch::nn::functional;

SnippetDataset::SnippetDataset(const std::vector<std::string>& paths, int stride, int width, int height,
                               double val_fraction, uint64_t split_seed)
    : stride_(stride), width_(width), height_(height) {
  if (stride < 1) throw InputError("snippet stride must be >= 1");
  for (const std::string& path : paths) stores_.push_back(open_frame_store(path));
  Rng split(derive_seed(split_seed, "depth.split"));
  for (size_t st = 0; st < stores_.size(); ++st) {
    const FrameStore& store = *stores_[st];
    const auto& seqs = store.sequences();
    for (size_t i = 0; i < seqs.size(); ++i) {
      const StoredSequence& s = seqs[i];
      if (s.width != width || s.height != height) {
        throw InputError(store.path() + ": " + s.name + ": frames are " + std::to_string(s.width) + " x " +
                         std::to_string(s.height) + ", the network input is " + std::to_string(width) + " x " +
                         std::to_string(height) + " (depth.width / depth.height)");
      }
      if (!(s.K[0] > 0 && s.K[4] > 0)) throw InputError(store.path() + ": " + s.name + ": camera intrinsics are missing or zero");
      const bool is_val = s.split.empty() ? split.uniform() < val_fraction : s.split == "val";
      if (is_val) val_sequences_.push_back({static_cast<int>(st), static_cast<int>(i)});
      for (int64_t t = stride; t + stride < s.frames; ++t) {  // shorter sequences give no snippet
        (is_val ? val_ : train_).push_back({static_cast<int>(st), static_cast<int>(i), t});
      }
    }
  }
  if (train_.empty()) throw InputError("no training snippets: every sequence is shorter than 2 x stride + 1 frames or held out");
}

SnippetBatch SnippetDataset::load(const std::vector<SnippetRef>& refs, bool augment, Rng& rng, bool with_depth) const {
  const int64_t B = static_cast<int64_t>(refs.size()), H = height_, W = width_;
  torch::Tensor frames = torch::empty({3, B, H, W, 3}, torch::kByte);
  torch::Tensor depth = with_depth ? torch::empty({B, 1, H, W}, torch::kFloat) : torch::Tensor();
  torch::Tensor K = torch::empty({B, 3, 3}, torch::kFloat);
  for (int64_t b = 0; b < B; ++b) {
    const SnippetRef& r = refs[static_cast<size_t>(b)];
    const FrameStore& store = *stores_[static_cast<size_t>(r.store)];
    const int64_t ts[3] = {r.center, r.center - stride_, r.center + stride_};
    for (int k = 0; k < 3; ++k) store.read_rgb(static_cast<size_t>(r.sequence), ts[k], frames[k][b].data_ptr<uint8_t>());
    if (with_depth) {
      const StoredSequence& seq = store.sequences()[static_cast<size_t>(r.sequence)];
      if (!seq.has_depth) throw InputError(store.path() + ": " + seq.name + ": no ground-truth depth (needed by depth.supervision > 0)");
      store.read_depth(static_cast<size_t>(r.sequence), r.center, depth[b].data_ptr<float>());
    }
    const auto& Kd = store.sequences()[static_cast<size_t>(r.sequence)].K;
    for (int i = 0; i < 9; ++i) K[b][i / 3][i % 3] = static_cast<float>(Kd[static_cast<size_t>(i)]);
  }
  torch::Tensor images = frames.permute({0, 1, 4, 2, 3}).to(torch::kFloat) / 255.0;  // [3,B,3,H,W]
  if (augment) {
    for (int64_t b = 0; b < B; ++b) {
      torch::Tensor snippet = images.select(1, b);  // [3 frames, 3, H, W]
      if (rng.uniform() < 0.5) {  // flip: u -> W - u, so cx -> W - cx
        snippet = snippet.flip({3});
        if (with_depth) depth[b].copy_(depth[b].flip({2}));
        K[b][0][2] = static_cast<float>(W) - K[b][0][2].item<float>();
      }
      // Scale by s in [1, 1.15] and crop back to H x W: u -> s u - offset.
      const double s = rng.uniform(1.0, 1.15);
      const int64_t sh = static_cast<int64_t>(std::lround(H * s)), sw = static_cast<int64_t>(std::lround(W * s));
      const int64_t oy = static_cast<int64_t>(rng.uniform_int(static_cast<uint64_t>(sh - H + 1)));
      const int64_t ox = static_cast<int64_t>(rng.uniform_int(static_cast<uint64_t>(sw - W + 1)));
      torch::Tensor scaled = F::interpolate(snippet, F::InterpolateFuncOptions()
                                                         .size(std::vector<int64_t>{sh, sw})
                                                         .mode(torch::kBilinear)
                                                         .align_corners(false));
      images.select(1, b).copy_(scaled.slice(2, oy, oy + H).slice(3, ox, ox + W));
      if (with_depth) {  // zooming changes the focal length, not the depth; nearest keeps edges and far labels
        const torch::Tensor zoomed = F::interpolate(depth[b].unsqueeze(0), F::InterpolateFuncOptions()
                                                                             .size(std::vector<int64_t>{sh, sw})
                                                                             .mode(torch::kNearest));
        depth[b].copy_(zoomed[0].slice(1, oy, oy + H).slice(2, ox, ox + W));
      }
      const double sx = static_cast<double>(sw) / W, sy = static_cast<double>(sh) / H;
      K[b][0][0] = static_cast<float>(K[b][0][0].item<float>() * sx);
      K[b][0][2] = static_cast<float>(K[b][0][2].item<float>() * sx - ox);
      K[b][1][1] = static_cast<float>(K[b][1][1].item<float>() * sy);
      K[b][1][2] = static_cast<float>(K[b][1][2].item<float>() * sy - oy);
    }
  }
  SnippetBatch batch;
  batch.target = images[0].contiguous();
  batch.references = {images[1].contiguous(), images[2].contiguous()};
  batch.K = K;
  batch.target_depth = depth;
  return batch;
}

}  // namespace dcuprl
