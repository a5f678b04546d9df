// TensorBoard event files: the CRC against its published check value, a round trip, a resume that drops
// what followed the checkpoint, a record cut short by a kill, and a corrupted record named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/tensorboard_events.h"

using namespace dcuprl;
namespace fs = std::filesystem;

namespace {

std::string fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("dcuprl_core_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::string event_file(const std::string& dir) { return dir + "/" + kEventFileName; }

std::vector<int64_t> steps_of(const std::vector<EventRecord>& records) {
  std::vector<int64_t> s;
  for (const auto& r : records) s.push_back(r.step);
  return s;
}

}  // namespace

TEST(TensorBoardEvents, Crc32cMatchesItsCheckValue) {
  // The CRC-32C (Castagnoli) of "123456789" is 0xE3069283 (RFC 3720, appendix B.4).
  EXPECT_EQ(crc32c("123456789", 9), 0xE3069283u);
  EXPECT_EQ(crc32c("", 0), 0u);
  const uint32_t c = crc32c("abc", 3);
  EXPECT_EQ(masked_crc32c("abc", 3), ((c >> 15) | (c << 17)) + 0xa282ead8u);
}

TEST(TensorBoardEvents, ScalarsAndImagesRoundTrip) {
  const std::string dir = fresh_dir("tb_roundtrip");
  {
    EventWriter w(dir, 0);
    w.scalar(10, "eval/return", 1.25);
    w.scalar(10, "eval/alpha", -0.5);
    w.image(20, "samples/x", {0x89, 'P', 'N', 'G'}, 3, 7, 3);
    w.flush();
  }
  const std::vector<EventRecord> r = read_event_file(event_file(dir));
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].tag, "");  // the file version record
  EXPECT_EQ(r[1].tag, "eval/return");
  EXPECT_EQ(r[1].step, 10);
  EXPECT_EQ(r[1].value, 1.25);
  EXPECT_EQ(r[2].value, -0.5);
  EXPECT_EQ(r[3].tag, "samples/x");
  EXPECT_EQ(r[3].image_width, 7);
  EXPECT_EQ(r[3].image_height, 3);
}

TEST(TensorBoardEvents, AResumeKeepsTheRecordsThroughItsStepAndAppends) {
  const std::string dir = fresh_dir("tb_resume");
  {
    EventWriter w(dir, 0);
    for (int64_t s : {5, 10, 15, 20}) w.scalar(s, "x", static_cast<double>(s));
  }
  {
    EventWriter w(dir, 10);  // resumed from the checkpoint of step 10
    for (int64_t s : {15, 20, 25}) w.scalar(s, "x", static_cast<double>(s));
  }
  EXPECT_EQ(steps_of(read_event_file(event_file(dir))), (std::vector<int64_t>{0, 5, 10, 15, 20, 25}));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1) << "one file, no leftovers";
  {
    EventWriter w(dir, 0);  // a fresh run over an old stream keeps nothing of it
  }
  EXPECT_EQ(steps_of(read_event_file(event_file(dir))), (std::vector<int64_t>{0}));
}

TEST(TensorBoardEvents, ARecordCutShortByAKillIsDroppedOnResume) {
  const std::string dir = fresh_dir("tb_cut");
  {
    EventWriter w(dir, 0);
    w.scalar(1, "x", 1);
    w.scalar(2, "x", 2);
  }
  fs::resize_file(event_file(dir), fs::file_size(event_file(dir)) - 3);
  EXPECT_THROW(read_event_file(event_file(dir)), InputError);
  {
    EventWriter w(dir, 100);
    w.scalar(2, "x", 2);
  }
  EXPECT_EQ(steps_of(read_event_file(event_file(dir))), (std::vector<int64_t>{0, 1, 2}));
}

TEST(TensorBoardEvents, ACorruptedRecordIsNamed) {
  const std::string dir = fresh_dir("tb_corrupt");
  {
    EventWriter w(dir, 0);
    w.scalar(1, "x", 1);
  }
  {
    std::fstream f(event_file(dir), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-6, std::ios::end);  // inside the last record's data
    f.put('\x7f');
  }
  try {
    read_event_file(event_file(dir));
    FAIL() << "a corrupted record was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(kEventFileName), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("record 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
  EXPECT_THROW(EventWriter(dir, 0), InputError) << "a resume refuses a stream it cannot read";
}
