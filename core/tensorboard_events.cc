#include "core/tensorboard_events.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <filesystem>

#include <spdlog/spdlog.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "tensorboard_event.pb.h"

namespace dcuprl {
namespace fs = std::filesystem;

namespace {

// Castagnoli polynomial, reflected (the CRC TFRecord uses).
std::array<uint32_t, 256> crc32c_table() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
    t[i] = c;
  }
  return t;
}

double wall_time_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string le64(uint64_t v) {
  std::string s(8, '\0');
  for (int i = 0; i < 8; ++i) s[static_cast<size_t>(i)] = static_cast<char>((v >> (8 * i)) & 0xff);
  return s;
}
std::string le32(uint32_t v) {
  std::string s(4, '\0');
  for (int i = 0; i < 4; ++i) s[static_cast<size_t>(i)] = static_cast<char>((v >> (8 * i)) & 0xff);
  return s;
}
uint64_t read_le(const std::string& s, size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<uint8_t>(s[at + static_cast<size_t>(i)]);
  return v;
}

std::string framed(const std::string& data) {
  const std::string len = le64(data.size());
  return len + le32(masked_crc32c(len.data(), len.size())) + data + le32(masked_crc32c(data.data(), data.size()));
}

// The records' payloads. A record cut short at the end (a run killed while writing) ends the list when
// `tolerate_cut_tail`; anything else that does not check out is an error.
std::vector<std::string> read_records(const std::string& path, bool tolerate_cut_tail) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the event file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> records;
  size_t at = 0;
  while (at < bytes.size()) {
    const std::string where = path + ": record " + std::to_string(records.size()) + " at byte " + std::to_string(at);
    if (bytes.size() - at < 12) {
      if (tolerate_cut_tail) break;
      throw InputError(where + ": truncated length");
    }
    const uint64_t len = read_le(bytes, at, 8);
    if (static_cast<uint32_t>(read_le(bytes, at + 8, 4)) != masked_crc32c(bytes.data() + at, 8)) {
      throw InputError(where + ": the length's CRC does not match");
    }
    if (bytes.size() - at - 12 < len + 4) {
      if (tolerate_cut_tail) break;
      throw InputError(where + ": truncated data");
    }
    const std::string data = bytes.substr(at + 12, len);
    if (static_cast<uint32_t>(read_le(bytes, at + 12 + len, 4)) != masked_crc32c(data.data(), data.size())) {
      throw InputError(where + ": the data's CRC does not match");
    }
    records.push_back(data);
    at += 12 + len + 4;
  }
  return records;
}

int64_t step_of(const std::string& record, const std::string& path) {
  tensorboard::Event e;
  if (!e.ParseFromString(record)) throw InputError(path + ": a record is not an Event");
  return e.step();
}

std::string existing_event_file(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& f : fs::directory_iterator(dir)) {
    const std::string name = f.path().filename().string();
    if (f.is_regular_file() && name.rfind("events.out.tfevents.", 0) == 0 && name.find(".partial") == std::string::npos) {
      found.push_back(f.path().string());
    }
  }
  std::sort(found.begin(), found.end());
  return found.empty() ? "" : found.front();
}

}  // namespace

uint32_t crc32c(const void* data, size_t size) {
  static const std::array<uint32_t, 256> table = crc32c_table();
  const auto* p = static_cast<const uint8_t*>(data);
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) c = table[(c ^ p[i]) & 0xff] ^ (c >> 8);
  return ~c;
}

uint32_t masked_crc32c(const void* data, size_t size) {
  const uint32_t c = crc32c(data, size);
  return ((c >> 15) | (c << 17)) + 0xa282ead8u;
}

EventWriter::EventWriter(const std::string& dir, int64_t keep_through_step) {
  fs::create_directories(dir);
  path_ = existing_event_file(dir);
  std::string kept;
  if (!path_.empty()) {
    size_t dropped = 0;
    for (const std::string& r : read_records(path_, true)) {
      if (step_of(r, path_) <= keep_through_step) {
        kept += framed(r);
      } else {
        ++dropped;
      }
    }
    if (dropped > 0) spdlog::info("{}: {} records after step {} dropped (they are written again)", path_, dropped, keep_through_step);
  } else {
    // One file per run, under a fixed name: a resumed run rewrites it rather than adding a second, and two
    // runs of the same work list the same files (TensorBoard needs only "tfevents" in the name).
    path_ = (fs::path(dir) / kEventFileName).string();
    tensorboard::Event version;
    version.set_wall_time(wall_time_now());
    version.set_file_version("brain.Event:2");
    kept = framed(version.SerializeAsString());
  }
  write_file_atomically(path_, kept);
  out_.open(path_, std::ios::binary | std::ios::app);
  if (!out_) throw RunError(path_ + ": cannot write the event file (read-only folder?)");
}

void EventWriter::write_record(const std::string& event) {
  out_ << framed(event);
  if (!out_) throw RunError(path_ + ": cannot write the event file (disk full?)");
}

void EventWriter::scalar(int64_t step, const std::string& tag, double value) {
  tensorboard::Event e;
  e.set_wall_time(wall_time_now());
  e.set_step(step);
  tensorboard::Summary::Value* v = e.mutable_summary()->add_value();
  v->set_tag(tag);
  v->set_simple_value(static_cast<float>(value));
  write_record(e.SerializeAsString());
}

void EventWriter::image(int64_t step, const std::string& tag, const std::vector<uint8_t>& png, int height, int width, int channels) {
  tensorboard::Event e;
  e.set_wall_time(wall_time_now());
  e.set_step(step);
  tensorboard::Summary::Value* v = e.mutable_summary()->add_value();
  v->set_tag(tag);
  tensorboard::Summary::Image* img = v->mutable_image();
  img->set_height(height);
  img->set_width(width);
  img->set_colorspace(channels);
  img->set_encoded_image_string(std::string(png.begin(), png.end()));
  write_record(e.SerializeAsString());
}

void EventWriter::flush() {
  out_.flush();
  if (!out_) throw RunError(path_ + ": cannot write the event file (disk full?)");
}

std::vector<EventRecord> read_event_file(const std::string& path) {
  std::vector<EventRecord> out;
  for (const std::string& r : read_records(path, false)) {
    tensorboard::Event e;
    if (!e.ParseFromString(r)) throw InputError(path + ": record " + std::to_string(out.size()) + " is not an Event");
    EventRecord rec;
    rec.step = e.step();
    if (e.has_summary()) {
      for (const auto& v : e.summary().value()) {
        rec.tag = v.tag();
        rec.value = v.simple_value();
        rec.image_width = v.has_image() ? v.image().width() : 0;
        rec.image_height = v.has_image() ? v.image().height() : 0;
        out.push_back(rec);
      }
    } else {
      out.push_back(rec);
    }
  }
  return out;
}

}  // namespace dcuprl
