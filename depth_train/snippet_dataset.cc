#include "depth_train/snippet_dataset.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "collect/camera.h"
#include "core/error.h"
#include "depth_train/network_input.h"

namespace dcuprl {

namespace F = torch::nn::functional;

SnippetDataset::SnippetDataset(const std::vector<std::string>& paths, int stride, int width, int height,
                               double val_fraction, uint64_t split_seed, const SnippetSelection& selection)
    : stride_(stride), width_(width), height_(height) {
  if (stride < 1) throw InputError("snippet stride must be >= 1");
  for (const std::string& path : paths) stores_.push_back(open_frame_store(path));
  Rng split(derive_seed(split_seed, "depth.split"));
  for (size_t st = 0; st < stores_.size(); ++st) {
    const FrameStore& store = *stores_[st];
    const auto& seqs = store.sequences();
    for (size_t i = 0; i < seqs.size(); ++i) {
      const StoredSequence& s = seqs[i];
      if (s.width < 1 || s.height < 1) throw InputError(store.path() + ": " + s.name + ": no frame size");
      if (!(s.K[0] > 0 && s.K[4] > 0)) throw InputError(store.path() + ": " + s.name + ": camera intrinsics are missing or zero");
      const bool is_val = s.split.empty() ? split.uniform() < val_fraction : s.split == "val";
      if (is_val) val_sequences_.push_back({static_cast<int>(st), static_cast<int>(i)});
      const bool has_pose = static_cast<int64_t>(s.pose.size()) == s.frames * 7;
      for (int64_t t = stride; t + stride < s.frames; ++t) {  // shorter sequences give no snippet
        if (has_pose) {
          const double* p = s.pose.data();
          const SnippetVerdict v = judge_snippet(selection, relative_motion(p + 7 * t, p + 7 * (t - stride)),
                                                 relative_motion(p + 7 * t, p + 7 * (t + stride)));
          if (v == SnippetVerdict::static_motion) ++dropped_static_;
          if (v == SnippetVerdict::fast_rotation) ++dropped_rotation_;
          if (v != SnippetVerdict::keep) continue;
        } else {
          ++unselected_;
        }
        (is_val ? val_ : train_).push_back({static_cast<int>(st), static_cast<int>(i), t});
      }
    }
  }
  if (train_.empty()) {
    throw InputError("no training snippets: every sequence is shorter than 2 x stride + 1 frames, held out, or dropped by "
                     "the snippet selection (" + std::to_string(dropped_static_) + " static, " +
                     std::to_string(dropped_rotation_) + " turning; depth.select.*)");
  }
}

std::array<double, 6> camera_pose_vector(const double* a, const double* b, bool mirrored) {
  auto world_from_camera = [](const double* p) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(p[3], p[4], p[5], p[6]).normalized().toRotationMatrix() * body_from_camera_rotation();
    T.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
    return T;
  };
  Eigen::Isometry3d T = world_from_camera(b).inverse() * world_from_camera(a);  // camera a -> camera b
  if (mirrored) {  // the flip mirrors camera x: T -> M T M with M = diag(-1, 1, 1)
    const Eigen::Matrix3d M = Eigen::Vector3d(-1, 1, 1).asDiagonal();
    T.linear() = M * T.linear() * M;
    T.translation() = M * T.translation();
  }
  // R = Rx(rx) Ry(ry) Rz(rz): R02 = sin ry, R12 = -sin rx cos ry, R22 = cos rx cos ry, R01 = -cos ry sin rz.
  const Eigen::Matrix3d& R = T.linear();
  const double ry = std::asin(std::clamp(R(0, 2), -1.0, 1.0));
  const double rx = std::atan2(-R(1, 2), R(2, 2)), rz = std::atan2(-R(0, 1), R(0, 0));
  const Eigen::Vector3d t = T.translation();
  return {t.x(), t.y(), t.z(), rx, ry, rz};
}

SnippetBatch SnippetDataset::load(const std::vector<SnippetRef>& refs, bool augment, Rng& rng, bool with_depth,
                                  bool with_pose, double translation_scale) const {
  const int64_t B = static_cast<int64_t>(refs.size()), H = height_, W = width_;
  torch::Tensor images = torch::empty({3, B, 3, H, W}, torch::kFloat);  // frames at the network's size, 0..1
  torch::Tensor depth = with_depth ? torch::empty({B, 1, H, W}, torch::kFloat) : torch::Tensor();
  torch::Tensor K = torch::empty({B, 3, 3}, torch::kFloat);
  std::vector<bool> flipped(static_cast<size_t>(B), false);
  for (int64_t b = 0; b < B; ++b) {
    const SnippetRef& r = refs[static_cast<size_t>(b)];
    const FrameStore& store = *stores_[static_cast<size_t>(r.store)];
    const StoredSequence& seq = store.sequences()[static_cast<size_t>(r.sequence)];
    const int64_t ts[3] = {r.center, r.center - stride_, r.center + stride_};
    torch::Tensor frames = torch::empty({3, seq.height, seq.width, 3}, torch::kByte);
    for (int k = 0; k < 3; ++k) store.read_rgb(static_cast<size_t>(r.sequence), ts[k], frames[k].data_ptr<uint8_t>());
    images.select(1, b).copy_(resize_images(frames.permute({0, 3, 1, 2}), H, W));
    if (with_depth) {
      if (!seq.has_depth) throw InputError(store.path() + ": " + seq.name + ": no ground-truth depth (needed by depth.supervision > 0)");
      torch::Tensor label = torch::empty({1, 1, seq.height, seq.width}, torch::kFloat);
      store.read_depth(static_cast<size_t>(r.sequence), r.center, label.data_ptr<float>());
      // Nearest: a label is a depth some pixel has, never a blend of a near and a far one.
      depth[b].copy_(F::interpolate(label, F::InterpolateFuncOptions().size(std::vector<int64_t>{H, W}).mode(torch::kNearest))[0]);
    }
    const std::array<double, 9> Kd = resized_intrinsics(seq.K, seq.width, seq.height, W, H);
    for (int i = 0; i < 9; ++i) K[b][i / 3][i % 3] = static_cast<float>(Kd[static_cast<size_t>(i)]);
  }
  if (augment) {
    for (int64_t b = 0; b < B; ++b) {
      torch::Tensor snippet = images.select(1, b);  // [3 frames, 3, H, W]
      if (rng.uniform() < 0.5) {  // flip: u -> W - u, so cx -> W - cx
        flipped[static_cast<size_t>(b)] = true;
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
  if (with_pose) {
    batch.ref_from_target = torch::empty({2, B, 6}, torch::kFloat);
    batch.target_from_ref = torch::empty({2, B, 6}, torch::kFloat);
    for (int64_t b = 0; b < B; ++b) {
      const SnippetRef& r = refs[static_cast<size_t>(b)];
      const StoredSequence& seq = stores_[static_cast<size_t>(r.store)]->sequences()[static_cast<size_t>(r.sequence)];
      if (static_cast<int64_t>(seq.pose.size()) != seq.frames * 7) {
        throw InputError(stores_[static_cast<size_t>(r.store)]->path() + ": " + seq.name +
                         ": no poses (needed by depth.<stage>.pose_warmup > 0)");
      }
      const double* tgt = seq.pose.data() + 7 * r.center;
      const double* ref[2] = {tgt - 7 * stride_, tgt + 7 * stride_};
      for (int k = 0; k < 2; ++k) {
        const auto fwd = camera_pose_vector(tgt, ref[k], flipped[static_cast<size_t>(b)]);
        const auto bwd = camera_pose_vector(ref[k], tgt, flipped[static_cast<size_t>(b)]);
        for (int j = 0; j < 6; ++j) {
          const double scale = j < 3 ? translation_scale : 1.0;
          batch.ref_from_target[k][b][j] = static_cast<float>(scale * fwd[static_cast<size_t>(j)]);
          batch.target_from_ref[k][b][j] = static_cast<float>(scale * bwd[static_cast<size_t>(j)]);
        }
      }
    }
  }
  batch.target = images[0].contiguous();
  batch.references = {images[1].contiguous(), images[2].contiguous()};
  batch.K = K;
  batch.target_depth = depth;
  return batch;
}

}  // namespace dcuprl
