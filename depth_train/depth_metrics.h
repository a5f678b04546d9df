// Depth errors in the literature's protocol (REFERENCE.md): per image, over pixels whose ground truth is
// valid (in (1e-3, max_depth) and not sky), prediction clamped to [1e-3, 80], optionally median-scaled;
// AbsRel, SqRel, RMSE, RMSE log and delta < 1.25^k averaged over images.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace dcuprl {

struct DepthErrors {
  double abs_rel = 0, sq_rel = 0, rmse = 0, rmse_log = 0, a1 = 0, a2 = 0, a3 = 0;
  int64_t images = 0;
};

enum class DepthScaling { median, fixed };

class DepthErrorAccumulator {
 public:
  // max_depth_m: upper bound of valid ground truth (exclusive), e.g. far_m or 5 m (the agent's range).
  DepthErrorAccumulator(DepthScaling scaling, double fixed_scale, double max_depth_m)
      : scaling_(scaling), scale_(fixed_scale), max_depth_(max_depth_m) {}
  // One image; images without valid pixels are skipped.
  void add(const float* ground_truth, const float* prediction, size_t pixels);
  DepthErrors mean() const;

 private:
  DepthScaling scaling_;
  double scale_, max_depth_;
  DepthErrors sum_;
};

// Median over frames of the per-frame median of ground truth / prediction on valid pixels.
double calibrate_metric_scale(const std::vector<std::vector<float>>& ground_truth,
                              const std::vector<std::vector<float>>& prediction, double max_depth_m);

double median_of(std::vector<double> values);

// Standard deviation of log depth over the pixels whose ground truth is valid (as above), of the ground
// truth and of the prediction on the same pixels: a near-constant prediction has a spread near 0.
struct LogDepthSpread {
  double ground_truth = 0, prediction = 0;
  bool valid = false;
};
LogDepthSpread log_depth_spread(const float* ground_truth, const float* prediction, size_t pixels, double max_depth_m);

}  // namespace dcuprl
