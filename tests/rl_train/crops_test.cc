// CURL's random crops: inside the frame, one box per stack.
#include <gtest/gtest.h>

#include <vector>

#include "core/rng.h"
#include "rl_train/crops.h"

using namespace dcuprl;

TEST(Crops, InsideBoundsWithOneBoxPerStack) {
  // 2 stacks of 3 channels, 10 x 10, pixel value = 10 * row + column (+50 per channel).
  const int S = 10, C = 3, crop = 6;
  std::vector<uint8_t> in(2 * C * S * S);
  for (int b = 0; b < 2; ++b)
    for (int c = 0; c < C; ++c)
      for (int y = 0; y < S; ++y)
        for (int x = 0; x < S; ++x) in[static_cast<size_t>(((b * C + c) * S + y) * S + x)] = static_cast<uint8_t>(c * 50 + y * 10 + x);
  Rng rng(7);
  std::vector<uint8_t> out;
  for (int k = 0; k < 200; ++k) {
    const auto boxes = random_crop(in.data(), 2, C, S, crop, rng, out);
    for (int b = 0; b < 2; ++b) {
      const CropBox& box = boxes[static_cast<size_t>(b)];
      ASSERT_GE(box.x, 0);
      ASSERT_LE(box.x, S - crop);
      ASSERT_GE(box.y, 0);
      ASSERT_LE(box.y, S - crop);
      for (int c = 0; c < C; ++c) {  // same box in every channel of the stack
        const uint8_t top_left = out[static_cast<size_t>((b * C + c) * crop * crop)];
        EXPECT_EQ(top_left, c * 50 + box.y * 10 + box.x);
        EXPECT_EQ(out[static_cast<size_t>((b * C + c) * crop * crop + crop * crop - 1)], top_left + (crop - 1) * 11);
      }
    }
  }
  center_crop(in.data(), 1, C, S, crop, out);
  EXPECT_EQ(out[0], 2 * 10 + 2);
}
