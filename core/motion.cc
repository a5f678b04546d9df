#include "core/motion.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dcuprl {

FrameMotion relative_motion(const double* a, const double* b) {
  // R_a^T (p_b - p_a) for the translation; the angle of q_a^-1 q_b from its scalar part.
  const double aw = a[3], ax = a[4], ay = a[5], az = a[6];
  const double bw = b[3], bx = b[4], by = b[5], bz = b[6];
  const double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
  FrameMotion m;
  m.translation_m = std::sqrt(dx * dx + dy * dy + dz * dz);  // a rotation keeps the length
  const double na = std::sqrt(aw * aw + ax * ax + ay * ay + az * az), nb = std::sqrt(bw * bw + bx * bx + by * by + bz * bz);
  const double dot = (aw * bw + ax * bx + ay * by + az * bz) / (na * nb);  // scalar part of q_a^-1 q_b
  m.rotation_rad = 2 * std::acos(std::min(1.0, std::abs(dot)));
  return m;
}

double rotation_to_parallax(const FrameMotion& m, double median_depth_m) {
  if (m.translation_m <= 0) return m.rotation_rad > 0 ? std::numeric_limits<double>::infinity() : 0.0;
  return m.rotation_rad * median_depth_m / m.translation_m;
}

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  p.count = static_cast<int64_t>(v.size());
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    const size_t rank = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())));
    return v[std::min(v.size() - 1, rank > 0 ? rank - 1 : 0)];
  };
  p.p10 = at(0.1);
  p.median = at(0.5);
  p.p90 = at(0.9);
  return p;
}

SnippetVerdict judge_snippet(const SnippetSelection& s, const FrameMotion& prev, const FrameMotion& next) {
  if (s.max_rotation_rad > 0 && std::max(prev.rotation_rad, next.rotation_rad) > s.max_rotation_rad) {
    return SnippetVerdict::fast_rotation;
  }
  if (s.min_translation_m > 0 && std::min(prev.translation_m, next.translation_m) < s.min_translation_m) {
    return SnippetVerdict::static_motion;
  }
  return SnippetVerdict::keep;
}

}  // namespace dcuprl
