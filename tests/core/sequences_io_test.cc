#include "core/sequences_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/h5.h"

using namespace dcuprl;

namespace {

Sequence make_sequence(uint64_t index, size_t frames) {
  Sequence s;
  s.name = sequence_name(index);
  s.seed = 1000 + index;
  s.world = "stage1";
  s.world_sha256 = "00ff";
  s.terminated_by = "length";
  s.width = 16;
  s.height = 8;
  s.camera_K = {8, 0, 8, 0, 8, 4, 0, 0, 1};
  const size_t px = 16 * 8;
  for (size_t i = 0; i < frames * px * 3; ++i) s.rgb.push_back(static_cast<uint8_t>(i * 7 + index));
  for (size_t i = 0; i < frames * px; ++i) s.depth.push_back(0.5f + static_cast<float>(i % 97) * 0.1f);
  for (size_t i = 0; i < frames * 7; ++i) s.pose.push_back(static_cast<double>(i) * 0.25);
  for (size_t i = 0; i < frames * 2; ++i) s.action.push_back(static_cast<float>(i) * 0.5f);
  for (size_t i = 0; i < frames; ++i) s.clearance.push_back(1.0f + static_cast<float>(i));
  return s;
}

SequencesHeader make_header() {
  SequencesHeader h;
  h.camera_K = {8, 0, 8, 0, 8, 4, 0, 0, 1};
  h.image_width = 16;
  h.image_height = 8;
  h.dt_s = 0.2;
  h.far_m = 100;
  h.config_json = "{}";
  h.created_by = "test";
  return h;
}

std::string expect_input_error(const std::string& path) {
  try {
    SequencesReader r(path);
    for (const auto& n : r.names()) r.read(n);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SequencesIo, RoundTripsEveryArrayAndAttribute) {
  const std::string path = ::testing::TempDir() + "/seq_roundtrip.h5";
  const Sequence a = make_sequence(3, 5), b = make_sequence(12, 1);
  {
    SequencesWriter w(path, make_header(), 4);
    w.write(a);
    w.write(b);
    w.close();
  }
  SequencesReader r(path);
  EXPECT_EQ(r.names(), (std::vector<std::string>{"seq_000003", "seq_000012"}));
  EXPECT_EQ(r.header().dt_s, 0.2);
  EXPECT_EQ(r.frames("seq_000003"), 5u);
  const Sequence got = r.read("seq_000003");
  EXPECT_EQ(got.rgb, a.rgb);
  EXPECT_EQ(got.depth, a.depth);
  EXPECT_EQ(got.pose, a.pose);
  EXPECT_EQ(got.action, a.action);
  EXPECT_EQ(got.clearance, a.clearance);
  EXPECT_EQ(got.seed, a.seed);
  EXPECT_EQ(got.terminated_by, "length");
  EXPECT_EQ(got.camera_K, a.camera_K);
}

TEST(SequencesIo, RejectsAnotherFormatOrVersionNamingFileAndValues) {
  const std::string other = ::testing::TempDir() + "/seq_other_format.h5";
  {
    h5::File f = h5::File::create(other);
    h5::write_attr(f.id(), "format", std::string("dcuprl.episodes"));
    h5::write_attr(f.id(), "version", int64_t{1});
  }
  std::string msg = expect_input_error(other);
  EXPECT_NE(msg.find(other), std::string::npos) << msg;
  EXPECT_NE(msg.find("dcuprl.episodes"), std::string::npos) << msg;
  EXPECT_NE(msg.find("dcuprl.sequences"), std::string::npos) << msg;

  const std::string newer = ::testing::TempDir() + "/seq_newer.h5";
  {
    h5::File f = h5::File::create(newer);
    h5::write_attr(f.id(), "format", std::string(kSequencesFormat));
    h5::write_attr(f.id(), "version", int64_t{2});
  }
  msg = expect_input_error(newer);
  EXPECT_NE(msg.find("version is 2, expected 1"), std::string::npos) << msg;
}

TEST(SequencesIo, TruncatedOrForeignFilesAreInputErrors) {
  const std::string path = ::testing::TempDir() + "/seq_truncated.h5";
  {
    SequencesWriter w(path, make_header(), 1);
    w.write(make_sequence(0, 20));
    w.close();
  }
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  std::string msg = expect_input_error(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;

  const std::string text = ::testing::TempDir() + "/seq_text.h5";
  std::ofstream(text) << "not hdf5 at all";
  msg = expect_input_error(text);
  EXPECT_NE(msg.find("not an HDF5 file"), std::string::npos) << msg;
  EXPECT_NE(expect_input_error("/nonexistent/file.h5").find("no such file"), std::string::npos);
}

TEST(SequencesIo, WrongShapesAreReportedWithTheField) {
  const std::string path = ::testing::TempDir() + "/seq_shape.h5";
  {
    SequencesWriter w(path, make_header(), 1);
    w.write(make_sequence(0, 3));
    w.close();
  }
  {  // replace pose with a [3,6] array
    h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    h5::Handle g(H5Gopen2(f.id(), "seq_000000", H5P_DEFAULT), H5Gclose);
    H5Ldelete(g.id(), "pose", H5P_DEFAULT);
    std::vector<double> bad(18, 0.0);
    h5::write_dataset(g.id(), "pose", bad.data(), {3, 6}, {}, path);
  }
  const std::string msg = expect_input_error(path);
  EXPECT_NE(msg.find("seq_000000/pose: shape 3x6, expected 3x7"), std::string::npos) << msg;
}

namespace {

// Rewrites a root attribute the way other tools store it: h5py's variable-length UTF-8 strings, one-element
// arrays instead of scalars, space-padded fixed strings, 32-bit integers, integral floats.
void replace_attr(hid_t obj, const char* name, hid_t type, bool as_array, const void* value) {
  H5Adelete(obj, name);
  const hsize_t one = 1;
  h5::Handle space(as_array ? H5Screate_simple(1, &one, nullptr) : H5Screate(H5S_SCALAR), H5Sclose);
  h5::Handle attr(H5Acreate2(obj, name, type, space.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  ASSERT_GE(H5Awrite(attr.id(), type, value), 0) << name;
}

void replace_dataset_u8_as_float(const std::string& path, const std::string& group, const std::string& field) {
  h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
  h5::Handle g(H5Gopen2(f.id(), group.c_str(), H5P_DEFAULT), H5Gclose);
  const std::vector<hsize_t> dims = h5::dataset_dims(g.id(), field, path);
  size_t n = 1;
  for (hsize_t d : dims) n *= d;
  H5Ldelete(g.id(), field.c_str(), H5P_DEFAULT);
  std::vector<float> values(n, 0.5f);
  h5::write_dataset(g.id(), field, values.data(), dims, {}, path);
}

}  // namespace

TEST(SequencesIo, AttributesInEveryLegalEncodingOtherToolsWrite) {
  const std::string path = ::testing::TempDir() + "/seq_h5py.h5";
  {
    SequencesWriter w(path, make_header(), 1);
    w.write(make_sequence(0, 2));
    w.close();
  }
  {
    h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    h5::Handle vlen_utf8(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(vlen_utf8.id(), H5T_VARIABLE);
    H5Tset_cset(vlen_utf8.id(), H5T_CSET_UTF8);
    const char* format = kSequencesFormat;
    replace_attr(f.id(), "format", vlen_utf8.id(), false, &format);
    const char* created = "h5py \xc3\xa9";  // non-ASCII UTF-8
    replace_attr(f.id(), "created_by", vlen_utf8.id(), true, &created);
    h5::Handle spaced(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(spaced.id(), 6);
    H5Tset_strpad(spaced.id(), H5T_STR_SPACEPAD);
    replace_attr(f.id(), "config", spaced.id(), false, "{}    ");
    const int32_t version = 1;
    replace_attr(f.id(), "version", H5T_NATIVE_INT32, true, &version);
    const double width = 16.0;
    replace_attr(f.id(), "image_width", H5T_NATIVE_DOUBLE, true, &width);
    const float dt = 0.2f;
    replace_attr(f.id(), "dt", H5T_NATIVE_FLOAT, true, &dt);
  }
  {  // closed before the file is modified again (HDF5 opens a file once per process)
    SequencesReader r(path);
    EXPECT_EQ(r.header().created_by, "h5py \xc3\xa9");
    EXPECT_EQ(r.header().config_json, "{}");
    EXPECT_EQ(r.header().image_width, 16);
    EXPECT_NEAR(r.header().dt_s, 0.2, 1e-7);
    EXPECT_EQ(r.read("seq_000000").frames(), 2u);
  }
  {  // Two values where one is expected, and a fractional integer: errors naming the attribute.
    h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    H5Adelete(f.id(), "image_height");
    const hsize_t two = 2;
    h5::Handle space(H5Screate_simple(1, &two, nullptr), H5Sclose);
    h5::Handle attr(H5Acreate2(f.id(), "image_height", H5T_NATIVE_INT64, space.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    const int64_t values[2] = {8, 8};
    H5Awrite(attr.id(), H5T_NATIVE_INT64, values);
  }
  std::string msg = expect_input_error(path);
  EXPECT_NE(msg.find("attribute 'image_height' holds 2 values, expected one"), std::string::npos) << msg;
  {
    h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    const double height = 8.5;
    replace_attr(f.id(), "image_height", H5T_NATIVE_DOUBLE, false, &height);
  }
  msg = expect_input_error(path);
  EXPECT_NE(msg.find("attribute 'image_height' is 8.5"), std::string::npos) << msg;
}

TEST(SequencesIo, FrameReadsCheckTheArraysRealShapeAndTypeAgainstTheHeader) {
  const std::string path = ::testing::TempDir() + "/seq_frame_shape.h5";
  {
    SequencesWriter w(path, make_header(), 1);
    w.write(make_sequence(0, 3));
    Sequence wide = make_sequence(1, 3);  // rgb and depth 32 wide under a 16-wide header
    wide.width = 32;
    wide.rgb.resize(wide.rgb.size() * 2);
    wide.depth.resize(wide.depth.size() * 2);
    w.write(wide);
    w.close();
  }
  {  // the second sequence's own attributes said 32: make them claim the file's 16
    h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    h5::Handle g(H5Gopen2(f.id(), "seq_000001", H5P_DEFAULT), H5Gclose);
    h5::write_attr(g.id(), "image_width", int64_t{16});
  }
  std::vector<uint8_t> rgb(16 * 8 * 3);
  std::vector<float> depth(16 * 8);
  {
    SequencesReader r(path);
    r.read_rgb_frame("seq_000000", 1, rgb.data());
    try {
      r.read_rgb_frame("seq_000001", 1, rgb.data());
      ADD_FAILURE() << "a 32-wide rgb array read into a 16-wide frame";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("seq_000001/rgb: shape 3x8x32x3, expected 3x8x16x3"), std::string::npos) << e.what();
    }
    try {
      r.read_depth_frame("seq_000001", 0, depth.data());
      ADD_FAILURE() << "a 32-wide depth array read into a 16-wide frame";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("seq_000001/depth: shape 3x8x32, expected 3x8x16"), std::string::npos) << e.what();
    }
  }
  replace_dataset_u8_as_float(path, "seq_000000", "rgb");
  SequencesReader again(path);
  try {
    again.read_rgb_frame("seq_000000", 0, rgb.data());
    ADD_FAILURE() << "float rgb read as bytes";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("seq_000000/rgb: element type is not 8-bit unsigned integer"), std::string::npos)
        << e.what();
  }
}
