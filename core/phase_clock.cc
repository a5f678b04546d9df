#include "core/phase_clock.h"

#include <cmath>
#include <cstdio>

namespace dcuprl {

void PhaseClock::add(std::string_view phase, double seconds) {
  for (auto& [name, total] : phases_) {
    if (name == phase) {
      total += seconds;
      return;
    }
  }
  phases_.emplace_back(std::string(phase), seconds);
}

double PhaseClock::seconds(std::string_view phase) const {
  for (const auto& [name, total] : phases_) {
    if (name == phase) return total;
  }
  return 0;
}

double PhaseClock::total_seconds() const {
  double sum = 0;
  for (const auto& p : phases_) sum += p.second;
  return sum;
}

std::string PhaseClock::summary() const {
  const double all = total_seconds();
  std::string out;
  for (const auto& [name, total] : phases_) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s%s %.1f s (%.0f %%)", out.empty() ? "" : ", ", name.c_str(), total,
                  all > 0 ? std::round(100 * total / all) : 0.0);
    out += buf;
  }
  return out;
}

}  // namespace dcuprl
