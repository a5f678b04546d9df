// The agent's view of a rendered frame (DESIGN.md, Agent): depth in metres -> uint8 round(min(d, 5 m) x 51)
// with NaN and sky (>= far_m) at 255, or RGB, resized to size x size with INTER_AREA and written
// channel-first. rl_train stacks these; depth_train eval measures its error on them.
#pragma once
#include <cstdint>
#include <vector>

namespace dcuprl {

constexpr double kObservationMaxDepthM = 5.0;

// out: size * size bytes.
void depth_observation(const float* depth, int width, int height, double far_m, int size, uint8_t* out);
std::vector<uint8_t> depth_observation(const float* depth, int width, int height, double far_m, int size = 100);
// rgb: H x W x 3; out: 3 x size x size (channel-first).
void rgb_observation(const uint8_t* rgb, int width, int height, int size, uint8_t* out);

}  // namespace dcuprl
