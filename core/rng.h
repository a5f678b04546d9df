// Seeded random streams. Every purpose (spawn noise, actuation noise, random flight, ...) gets its own
// stream derived from (run seed, purpose, index), so adding a draw in one place never shifts another,
// and sharding a job never changes its data. The generator and distributions are our own code, so the
// numbers are the same on every compiler and standard library.
#pragma once
#include <array>
#include <cstdint>
#include <string_view>

namespace dcuprl {

uint64_t derive_seed(uint64_t run_seed, std::string_view purpose, uint64_t index = 0);

// xoshiro256** with Box-Muller normals.
class Rng {
 public:
  explicit Rng(uint64_t seed = 0);

  uint64_t next_u64();
  double uniform();                      // [0, 1)
  double uniform(double lo, double hi);  // [lo, hi)
  uint64_t uniform_int(uint64_t n);      // [0, n)
  double normal();                       // mean 0, sd 1

  struct State {
    std::array<uint64_t, 4> s;
    double spare_normal;
    bool has_spare;
  };
  State state() const { return {s_, spare_, has_spare_}; }
  void set_state(const State& state);

 private:
  std::array<uint64_t, 4> s_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace dcuprl
