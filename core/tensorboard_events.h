// TensorBoard event files (events.out.tfevents.*) beside a run's CSV logs: scalars and PNG images as
// protobuf Event records (core/tensorboard_event.proto) in TFRecord framing (length, masked CRC-32C of the
// length, data, masked CRC-32C of the data). A resumed run keeps the records through its checkpoint's step
// and appends from there, like keep_csv_rows_through, so the stream never holds a step twice.
#pragma once
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace dcuprl {

inline constexpr char kEventFileName[] = "events.out.tfevents.dcuprl";

uint32_t crc32c(const void* data, size_t size);
uint32_t masked_crc32c(const void* data, size_t size);  // TFRecord's: rotate right by 15, add 0xa282ead8

class EventWriter {
 public:
  // Opens <dir>/events.out.tfevents.dcuprl (created), or the event file already there, which is rewritten (atomically) with
  // the records of step <= keep_through_step; a fresh run passes 0 and keeps only the file version record.
  EventWriter(const std::string& dir, int64_t keep_through_step);
  void scalar(int64_t step, const std::string& tag, double value);
  void image(int64_t step, const std::string& tag, const std::vector<uint8_t>& png, int height, int width, int channels);
  void flush();  // after each logged row, like the CSV
  const std::string& path() const { return path_; }

 private:
  void write_record(const std::string& event);
  std::string path_;
  std::ofstream out_;
};

// What an event file holds, record by record in order (the file version record first, at step 0).
// InputError for a truncated record or a CRC mismatch, naming the file and the record.
struct EventRecord {
  int64_t step = 0;
  std::string tag;     // "" for the file version record
  double value = 0;    // scalars
  int image_width = 0, image_height = 0;  // images
};
std::vector<EventRecord> read_event_file(const std::string& path);

}  // namespace dcuprl
