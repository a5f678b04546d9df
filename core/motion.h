// Camera motion between two frames of a sequence, from the stored poses (x y z qw qx qy qz, world from
// body), and what it means for self-supervised depth: the image motion a rotation causes (fx * angle) against
// the parallax a translation causes at the scene's median depth (fx * |t| / Z). Where their ratio is large
// the photometric loss barely depends on depth, and a pose network started near zero gets no signal (KITTI,
// where SC-SfMLearner works, has a ratio of about 0.3-1.4). Used by dataset_inspect --motion and by
// depth_train's snippet selection.
#pragma once
#include <cstdint>
#include <vector>

namespace dcuprl {

struct FrameMotion {
  double translation_m = 0;  // |t| of the relative pose
  double rotation_rad = 0;   // angle of the relative rotation
};

// Relative motion from frame a to frame b; each pose is 7 doubles.
FrameMotion relative_motion(const double* pose_a, const double* pose_b);

// rotation flow / parallax = rotation * median_depth / translation; +inf for a pure rotation, 0 at rest.
double rotation_to_parallax(const FrameMotion& m, double median_depth_m);

struct Percentiles {
  double p10 = 0, median = 0, p90 = 0;
  int64_t count = 0;
};
Percentiles percentiles(std::vector<double> values);  // nearest rank; an empty input gives zeros

// Which snippets (t - s, t, t + s) training keeps: both pairs (target, reference) must translate at least
// min_translation_m (SC-SfMLearner's static-frame filter) and rotate at most max_rotation_rad. A bound of
// 0 is off.
struct SnippetSelection {
  double min_translation_m = 0;
  double max_rotation_rad = 0;
};
enum class SnippetVerdict { keep, static_motion, fast_rotation };
SnippetVerdict judge_snippet(const SnippetSelection& selection, const FrameMotion& to_previous, const FrameMotion& to_next);

}  // namespace dcuprl
