// Image crops of observation stacks [B, C, S, S] uint8 -> [B, C, crop, crop]: one box per sample, shared by
// every channel of its stack (CURL's random crop, offsets 0..S - crop), or the centre box for acting.
#pragma once
#include <cstdint>
#include <vector>

#include "core/rng.h"

namespace dcuprl {

struct CropBox {
  int y = 0, x = 0;
};

// Boxes drawn uniformly; out is resized to B * C * crop * crop.
std::vector<CropBox> random_crop(const uint8_t* in, int64_t batch, int channels, int size, int crop, Rng& rng,
                                 std::vector<uint8_t>& out);
void center_crop(const uint8_t* in, int64_t batch, int channels, int size, int crop, std::vector<uint8_t>& out);
void crop_with(const uint8_t* in, int64_t batch, int channels, int size, int crop, const std::vector<CropBox>& boxes,
               std::vector<uint8_t>& out);

}  // namespace dcuprl
