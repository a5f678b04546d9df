// Where training frames come from: a sequences HDF5 file (collect's output) or a KITTI-layout folder
// (SC-SfMLearner's prepared format: folders of %010d.jpg with cam.txt, listed in train.txt / val.txt).
// Both are read frame by frame, so datasets larger than memory work.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace dcuprl {

struct StoredSequence {
  std::string name;
  int64_t frames = 0;
  int64_t width = 0, height = 0;
  std::array<double, 9> K{};
  bool has_depth = false;  // ground truth (sequences files have it, KITTI folders do not)
  std::string split;       // "train" | "val" | "" (KITTI lists decide; sequences files: seeded split)
  std::vector<double> pose;  // [frames,7] world from body; empty where the source has none (KITTI folders)
};

class FrameStore {
 public:
  virtual ~FrameStore() = default;
  virtual const std::string& path() const = 0;
  virtual const std::vector<StoredSequence>& sequences() const = 0;
  virtual void read_rgb(size_t sequence, int64_t t, uint8_t* rgb) const = 0;  // H*W*3, RGB
  virtual void read_depth(size_t sequence, int64_t t, float* depth) const = 0;  // H*W metres
  virtual double far_m() const { return 100.0; }
};

// A .h5 file or a folder; InputError naming the path and what is missing.
std::unique_ptr<FrameStore> open_frame_store(const std::string& path);

}  // namespace dcuprl
