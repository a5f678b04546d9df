// The sequences format v1 (DESIGN.md, data formats): what `collect` writes and `depth_train` reads.
// The reader checks format and version on open and the shape of every array it reads, and names the file
// and the field when something is wrong.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace dcuprl {

inline constexpr const char* kSequencesFormat = "dcuprl.sequences";
inline constexpr int64_t kSequencesVersion = 1;

struct SequencesHeader {
  std::array<double, 9> camera_K{};  // row-major 3x3
  int64_t image_width = 0, image_height = 0;
  double dt_s = 0.0, far_m = 0.0;
  std::string config_json, created_by;
};

struct Sequence {
  std::string name;  // seq_NNNNNN, the global index
  uint64_t seed = 0;
  std::string world, world_sha256, terminated_by;  // terminated_by: crash | length
  std::array<double, 9> camera_K{};
  int64_t width = 0, height = 0;
  std::vector<uint8_t> rgb;      // [T,H,W,3]
  std::vector<float> depth;      // [T,H,W] metres
  std::vector<double> pose;      // [T,7] x y z qw qx qy qz
  std::vector<float> action;     // [T,2] linear m/s, yaw rate rad/s
  std::vector<float> clearance;  // [T] metres
  size_t frames() const { return clearance.size(); }
};

std::string sequence_name(uint64_t global_index);

class SequencesWriter {
 public:
  // Writes to exactly `path` (callers use PartialFile for the rename).
  SequencesWriter(const std::string& path, const SequencesHeader& header, int deflate_level);
  ~SequencesWriter();
  void write(const Sequence& sequence);
  // Copies a sequence group from another file without recompressing.
  void copy_from(const class SequencesReader& reader, const std::string& name);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class SequencesReader {
 public:
  explicit SequencesReader(const std::string& path);  // InputError on wrong format, version, or file
  ~SequencesReader();
  const std::string& path() const;
  const SequencesHeader& header() const;
  const std::vector<std::string>& names() const;
  size_t frames(const std::string& name) const;
  Sequence read(const std::string& name) const;
  // One frame without reading the rest: rgb H*W*3 bytes, depth H*W floats (sizes from the sequence).
  void read_rgb_frame(const std::string& name, size_t t, uint8_t* rgb) const;
  void read_depth_frame(const std::string& name, size_t t, float* depth) const;
  std::vector<double> read_poses(const std::string& name) const;  // [T,7], checked against the frame count
  // Intrinsics and image size of one sequence (its own attributes, else the file's).
  void camera_of(const std::string& name, std::array<double, 9>* K, int64_t* width, int64_t* height) const;
  int64_t file_id() const;  // hid_t, for copy_from

 private:
  void check_frames_array(int64_t group, const std::string& name, const char* field) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dcuprl
