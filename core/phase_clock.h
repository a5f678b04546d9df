// Where a long loop's wall time goes: seconds summed per named phase, in the order the phases first ran,
// so that a run's log says what to make faster (rl_train: acting, env steps, updates, evaluations).
#pragma once
#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace dcuprl {

class PhaseClock {
 public:
  // Runs fn and adds its wall time to the phase's total.
  template <typename Fn>
  void time(const char* phase, Fn&& fn) {
    const auto start = std::chrono::steady_clock::now();
    std::forward<Fn>(fn)();
    add(phase, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  void add(const std::string& phase, double seconds);
  double seconds(const std::string& phase) const;  // 0 for a phase that never ran
  double total_seconds() const;
  // "acting 12.0 s (10 %), updates 96.1 s (80 %), ...", the phases in the order they first ran.
  std::string summary() const;

 private:
  std::vector<std::pair<std::string, double>> phases_;
};

}  // namespace dcuprl
