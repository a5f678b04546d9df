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
