#include "rl_train/crops.h"

#include <cstring>
#include <stdexcept>

namespace dcuprl {

void crop_with(const uint8_t* in, int64_t batch, int channels, int size, int crop, const std::vector<CropBox>& boxes,
               std::vector<uint8_t>& out) {
  if (crop > size) throw std::invalid_argument("crop larger than the observation");
  const size_t S = static_cast<size_t>(size), c = static_cast<size_t>(crop);
  out.resize(static_cast<size_t>(batch) * static_cast<size_t>(channels) * c * c);
  for (int64_t b = 0; b < batch; ++b) {
    const CropBox& box = boxes[static_cast<size_t>(b)];
    for (int ch = 0; ch < channels; ++ch) {
      const size_t plane = static_cast<size_t>(b) * static_cast<size_t>(channels) + static_cast<size_t>(ch);
      const uint8_t* src = in + plane * S * S;
      uint8_t* dst = out.data() + plane * c * c;
      for (size_t y = 0; y < c; ++y) std::memcpy(dst + y * c, src + (y + static_cast<size_t>(box.y)) * S + static_cast<size_t>(box.x), c);
    }
  }
}

std::vector<CropBox> random_crop(const uint8_t* in, int64_t batch, int channels, int size, int crop, Rng& rng,
                                 std::vector<uint8_t>& out) {
  std::vector<CropBox> boxes(static_cast<size_t>(batch));
  const uint64_t range = static_cast<uint64_t>(size - crop + 1);
  for (auto& box : boxes) {
    box.y = static_cast<int>(rng.uniform_int(range));
    box.x = static_cast<int>(rng.uniform_int(range));
  }
  crop_with(in, batch, channels, size, crop, boxes, out);
  return boxes;
}

void center_crop(const uint8_t* in, int64_t batch, int channels, int size, int crop, std::vector<uint8_t>& out) {
  const int offset = (size - crop) / 2;
  crop_with(in, batch, channels, size, crop, std::vector<CropBox>(static_cast<size_t>(batch), CropBox{offset, offset}), out);
}

}  // namespace dcuprl
