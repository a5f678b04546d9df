#include "core/sequences_io.h"

#include <cstdio>
#include <set>
#include <utility>

#include "core/error.h"
#include "core/h5.h"

namespace dcuprl {

std::string sequence_name(uint64_t global_index) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "seq_%06llu", static_cast<unsigned long long>(global_index));
  return buf;
}

struct SequencesWriter::Impl {
  h5::File file;
  SequencesHeader header;
  int deflate_level = 1;
};

SequencesWriter::SequencesWriter(const std::string& path, const SequencesHeader& header, int deflate_level)
    : impl_(std::make_unique<Impl>()) {
  impl_->file = h5::File::create(path);
  impl_->header = header;
  impl_->deflate_level = deflate_level;
  hid_t root = impl_->file.id();
  h5::write_attr(root, "format", std::string(kSequencesFormat));
  h5::write_attr(root, "version", kSequencesVersion);
  h5::write_attr(root, "camera_K", std::vector<double>(header.camera_K.begin(), header.camera_K.end()));
  h5::write_attr(root, "image_width", header.image_width);
  h5::write_attr(root, "image_height", header.image_height);
  h5::write_attr(root, "dt", header.dt_s);
  h5::write_attr(root, "far_m", header.far_m);
  h5::write_attr(root, "config", header.config_json);
  h5::write_attr(root, "created_by", header.created_by);
}

SequencesWriter::~SequencesWriter() = default;

void SequencesWriter::write(const Sequence& s) {
  const std::string& context = impl_->file.path();
  const hsize_t T = s.frames(), H = static_cast<hsize_t>(s.height), W = static_cast<hsize_t>(s.width);
  if (s.rgb.size() != T * H * W * 3 || s.depth.size() != T * H * W || s.pose.size() != T * 7 ||
      s.action.size() != T * 2) {
    throw RunError(context + ": " + s.name + ": arrays of inconsistent length");
  }
  h5::Handle group = h5::create_group(impl_->file.id(), s.name, context);
  hid_t g = group.id();
  h5::write_attr(g, "seed", static_cast<int64_t>(s.seed));
  h5::write_attr(g, "world", s.world);
  h5::write_attr(g, "world_sha256", s.world_sha256);
  h5::write_attr(g, "terminated_by", s.terminated_by);
  h5::write_attr(g, "camera_K", std::vector<double>(s.camera_K.begin(), s.camera_K.end()));
  h5::write_attr(g, "image_width", s.width);
  h5::write_attr(g, "image_height", s.height);
  const int level = impl_->deflate_level;
  h5::write_dataset(g, "rgb", s.rgb.data(), {T, H, W, 3}, {{1, H, W, 3}, level, false}, context);
  // Shuffle groups the bytes of each float, which roughly halves the compressed size of depth.
  h5::write_dataset(g, "depth", s.depth.data(), {T, H, W}, {{1, H, W}, level, true}, context);
  h5::write_dataset(g, "pose", s.pose.data(), {T, 7}, {{std::max<hsize_t>(T, 1), 7}, level, true}, context);
  h5::write_dataset(g, "action", s.action.data(), {T, 2}, {{std::max<hsize_t>(T, 1), 2}, level, true}, context);
  h5::write_dataset(g, "clearance", s.clearance.data(), {T}, {{std::max<hsize_t>(T, 1)}, level, true}, context);
}

void SequencesWriter::copy_from(const SequencesReader& reader, const std::string& name) {
  h5::copy_object(static_cast<hid_t>(reader.file_id()), name, impl_->file.id(), name, impl_->file.path());
}

void SequencesWriter::close() { impl_->file.close(); }

struct SequencesReader::Impl {
  h5::File file;
  SequencesHeader header;
  std::vector<std::string> names;
  std::set<std::pair<std::string, std::string>> checked_arrays;  // (sequence, field): checked once, not per frame
};

SequencesReader::SequencesReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->file = h5::File::open_read(path);
  hid_t root = impl_->file.id();
  h5::check_format(root, path, kSequencesFormat, kSequencesVersion, "a sequences file");
  SequencesHeader& h = impl_->header;
  std::vector<double> K = h5::read_attr_doubles(root, "camera_K", path);
  if (K.size() != 9) throw InputError(path + ": attribute camera_K must hold 9 values");
  std::copy(K.begin(), K.end(), h.camera_K.begin());
  h.image_width = h5::read_attr_int(root, "image_width", path);
  h.image_height = h5::read_attr_int(root, "image_height", path);
  h.dt_s = h5::read_attr_double(root, "dt", path);
  h.far_m = h5::read_attr_double(root, "far_m", path);
  h.config_json = h5::read_attr_string(root, "config", path);
  h.created_by = h5::read_attr_string(root, "created_by", path);
  for (const std::string& name : h5::child_names(root, path)) {
    if (name.rfind("seq_", 0) == 0) impl_->names.push_back(name);
  }
}

SequencesReader::~SequencesReader() = default;
const std::string& SequencesReader::path() const { return impl_->file.path(); }
const SequencesHeader& SequencesReader::header() const { return impl_->header; }
const std::vector<std::string>& SequencesReader::names() const { return impl_->names; }
int64_t SequencesReader::file_id() const { return impl_->file.id(); }

size_t SequencesReader::frames(const std::string& name) const {
  const std::string context = path() + ": " + name;
  h5::Handle g = h5::open_group(impl_->file.id(), name, path());
  std::vector<hsize_t> dims = h5::dataset_dims(g.id(), "clearance", context);
  if (dims.size() != 1) throw InputError(context + "/clearance: expected rank 1");
  return dims[0];
}

// The arrays' real shapes and element types against the sequence's frame count and camera size, before a
// caller's buffer (sized from the header) receives them.
void SequencesReader::check_frames_array(int64_t group, const std::string& name, const char* field) const {
  if (impl_->checked_arrays.count({name, field})) return;
  std::array<double, 9> K;
  int64_t W = 0, H = 0;
  camera_of(name, &K, &W, &H);
  const hsize_t T = frames(name);
  const bool rgb = std::string(field) == "rgb";
  std::vector<hsize_t> dims = {T, static_cast<hsize_t>(H), static_cast<hsize_t>(W)};
  if (rgb) dims.push_back(3);
  h5::check_dataset(group, field, dims, rgb ? h5::ElementKind::uint8 : h5::ElementKind::floating, path() + ": " + name);
  impl_->checked_arrays.insert({name, field});  // only once it passed: a failing array fails every read
}

void SequencesReader::read_rgb_frame(const std::string& name, size_t t, uint8_t* rgb) const {
  h5::Handle g = h5::open_group(impl_->file.id(), name, path());
  check_frames_array(g.id(), name, "rgb");
  h5::read_rows(g.id(), "rgb", t, 1, rgb, path() + ": " + name);
}

void SequencesReader::read_depth_frame(const std::string& name, size_t t, float* depth) const {
  h5::Handle g = h5::open_group(impl_->file.id(), name, path());
  check_frames_array(g.id(), name, "depth");
  h5::read_rows(g.id(), "depth", t, 1, depth, path() + ": " + name);
}

std::vector<double> SequencesReader::read_poses(const std::string& name) const {
  const std::string context = path() + ": " + name;
  h5::Handle g = h5::open_group(impl_->file.id(), name, path());
  h5::check_dataset(g.id(), "pose", {frames(name), 7}, h5::ElementKind::floating, context);
  return h5::read_dataset<double>(g.id(), "pose", nullptr, context);
}

void SequencesReader::camera_of(const std::string& name, std::array<double, 9>* K, int64_t* width,
                                int64_t* height) const {
  const std::string context = path() + ": " + name;
  h5::Handle g = h5::open_group(impl_->file.id(), name, path());
  if (h5::has_attr(g.id(), "camera_K")) {
    std::vector<double> k = h5::read_attr_doubles(g.id(), "camera_K", context);
    if (k.size() != 9) throw InputError(context + ": attribute camera_K must hold 9 values");
    std::copy(k.begin(), k.end(), K->begin());
    *width = h5::read_attr_int(g.id(), "image_width", context);
    *height = h5::read_attr_int(g.id(), "image_height", context);
  } else {
    *K = impl_->header.camera_K;
    *width = impl_->header.image_width;
    *height = impl_->header.image_height;
  }
}

Sequence SequencesReader::read(const std::string& name) const {
  const std::string context = path() + ": " + name;
  h5::Handle group = h5::open_group(impl_->file.id(), name, path());
  hid_t g = group.id();
  Sequence s;
  s.name = name;
  s.seed = static_cast<uint64_t>(h5::read_attr_int(g, "seed", context));
  s.world = h5::read_attr_string(g, "world", context);
  s.world_sha256 = h5::read_attr_string(g, "world_sha256", context);
  s.terminated_by = h5::read_attr_string(g, "terminated_by", context);
  if (h5::has_attr(g, "camera_K")) {
    std::vector<double> K = h5::read_attr_doubles(g, "camera_K", context);
    if (K.size() != 9) throw InputError(context + ": attribute camera_K must hold 9 values");
    std::copy(K.begin(), K.end(), s.camera_K.begin());
    s.width = h5::read_attr_int(g, "image_width", context);
    s.height = h5::read_attr_int(g, "image_height", context);
  } else {
    s.camera_K = impl_->header.camera_K;
    s.width = impl_->header.image_width;
    s.height = impl_->header.image_height;
  }
  const hsize_t T = frames(name), H = static_cast<hsize_t>(s.height), W = static_cast<hsize_t>(s.width);
  const std::pair<const char*, std::vector<hsize_t>> arrays[] = {
      {"clearance", {T}}, {"rgb", {T, H, W, 3}}, {"depth", {T, H, W}}, {"pose", {T, 7}}, {"action", {T, 2}}};
  for (const auto& [field, dims] : arrays) {
    h5::check_dataset(g, field, dims, std::string(field) == "rgb" ? h5::ElementKind::uint8 : h5::ElementKind::floating, context);
  }
  s.clearance = h5::read_dataset<float>(g, "clearance", nullptr, context);
  s.rgb = h5::read_dataset<uint8_t>(g, "rgb", nullptr, context);
  s.depth = h5::read_dataset<float>(g, "depth", nullptr, context);
  s.pose = h5::read_dataset<double>(g, "pose", nullptr, context);
  s.action = h5::read_dataset<float>(g, "action", nullptr, context);
  return s;
}

}  // namespace dcuprl
