#include "depth_train/depth_metrics.h"

#include <algorithm>
#include <cmath>

namespace dcuprl {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) {
    m = (m + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid))) / 2.0;
  }
  return m;
}

namespace {
bool valid_gt(float gt, double max_depth) { return std::isfinite(gt) && gt > 1e-3f && gt < max_depth; }
constexpr double kMinPred = 1e-3, kMaxPred = 80.0;
}  // namespace

void DepthErrorAccumulator::add(const float* gt, const float* pred, size_t pixels) {
  std::vector<double> g, p;
  for (size_t i = 0; i < pixels; ++i) {
    if (!valid_gt(gt[i], max_depth_) || !std::isfinite(pred[i])) continue;
    g.push_back(gt[i]);
    p.push_back(pred[i]);
  }
  if (g.empty()) return;
  const double scale = scaling_ == DepthScaling::median ? median_of(g) / std::max(median_of(p), 1e-12) : scale_;
  double abs_rel = 0, sq_rel = 0, sq = 0, sq_log = 0, a1 = 0, a2 = 0, a3 = 0;
  for (size_t i = 0; i < g.size(); ++i) {
    const double pr = std::clamp(p[i] * scale, kMinPred, kMaxPred), gt_i = g[i];
    const double ratio = std::max(gt_i / pr, pr / gt_i);
    a1 += ratio < 1.25;
    a2 += ratio < 1.25 * 1.25;
    a3 += ratio < 1.25 * 1.25 * 1.25;
    abs_rel += std::abs(gt_i - pr) / gt_i;
    sq_rel += (gt_i - pr) * (gt_i - pr) / gt_i;
    sq += (gt_i - pr) * (gt_i - pr);
    sq_log += (std::log(gt_i) - std::log(pr)) * (std::log(gt_i) - std::log(pr));
  }
  const double n = static_cast<double>(g.size());
  sum_.abs_rel += abs_rel / n;
  sum_.sq_rel += sq_rel / n;
  sum_.rmse += std::sqrt(sq / n);
  sum_.rmse_log += std::sqrt(sq_log / n);
  sum_.a1 += a1 / n;
  sum_.a2 += a2 / n;
  sum_.a3 += a3 / n;
  sum_.images += 1;
}

DepthErrors DepthErrorAccumulator::mean() const {
  DepthErrors m = sum_;
  if (m.images == 0) return m;
  const double n = static_cast<double>(m.images);
  m.abs_rel /= n;
  m.sq_rel /= n;
  m.rmse /= n;
  m.rmse_log /= n;
  m.a1 /= n;
  m.a2 /= n;
  m.a3 /= n;
  return m;
}

double calibrate_metric_scale(const std::vector<std::vector<float>>& gt, const std::vector<std::vector<float>>& pred,
                              double max_depth_m) {
  std::vector<double> per_frame;
  for (size_t f = 0; f < gt.size(); ++f) {
    std::vector<double> ratios;
    for (size_t i = 0; i < gt[f].size(); ++i) {
      if (valid_gt(gt[f][i], max_depth_m) && pred[f][i] > 0) ratios.push_back(gt[f][i] / pred[f][i]);
    }
    if (!ratios.empty()) per_frame.push_back(median_of(ratios));
  }
  return per_frame.empty() ? 1.0 : median_of(per_frame);
}

LogDepthSpread log_depth_spread(const float* gt, const float* pred, size_t pixels, double max_depth_m) {
  double sg = 0, sg2 = 0, sp = 0, sp2 = 0;
  size_t n = 0;
  for (size_t i = 0; i < pixels; ++i) {
    if (!(gt[i] > 1e-3f && gt[i] < max_depth_m)) continue;
    const double g = std::log(static_cast<double>(gt[i]));
    const double p = std::log(std::clamp(static_cast<double>(pred[i]), 1e-3, 80.0));
    sg += g;
    sg2 += g * g;
    sp += p;
    sp2 += p * p;
    ++n;
  }
  LogDepthSpread out;
  if (n < 2) return out;
  const double dn = static_cast<double>(n);
  out.ground_truth = std::sqrt(std::max(0.0, sg2 / dn - (sg / dn) * (sg / dn)));
  out.prediction = std::sqrt(std::max(0.0, sp2 / dn - (sp / dn) * (sp / dn)));
  out.valid = true;
  return out;
}

}  // namespace dcuprl
