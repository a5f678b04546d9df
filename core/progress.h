// Progress of long work: a bar with rate and ETA on a terminal, a log line every few seconds otherwise.
#pragma once
#include <chrono>
#include <cstdint>
#include <string>

namespace dcuprl {

class Progress {
 public:
  Progress(std::string label, uint64_t total, std::string unit, uint64_t already_done = 0);
  ~Progress();
  void advance(uint64_t n = 1);
  void finish();
  double rate_per_s() const;  // units since start (excluding already_done)

 private:
  void draw(bool final);

  std::string label_, unit_;
  uint64_t total_, done_, start_done_;
  bool tty_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

std::string format_duration(double seconds);

}  // namespace dcuprl
