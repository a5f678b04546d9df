// Where a long loop's wall time goes: seconds summed per named phase, in the order the phases first ran,
// so that a run's log says what to make faster (rl_train: acting, env steps, updates, evaluations).
#pragma once
#include <chrono>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dcuprl {

class PhaseClock {
 public:
  // Runs fn and adds its wall time to the phase's total.
  template <typename Fn>
  void time(std::string_view phase, Fn&& fn) {
    const auto start = std::chrono::steady_clock::now();
    std::forward<Fn>(fn)();
    add(phase, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  // Phases are few (a linear search) and named by the caller: core knows no loop's phases.
  void add(std::string_view phase, double seconds);
  double seconds(std::string_view phase) const;  // 0 for a phase that never ran
  double total_seconds() const;
  // "acting 12.0 s (10 %), updates 96.1 s (80 %), ...", the phases in the order they first ran.
  std::string summary() const;

 private:
  std::vector<std::pair<std::string, double>> phases_;
};

}  // namespace dcuprl
