#include "core/registry_records.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>

#include "core/build_info.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace dcuprl {
namespace {

constexpr const char* kComplete = ".jsonl";
constexpr const char* kPartial = ".jsonl.partial";

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// Sorts as the start time: 20261223T231005.123456789Z (nanoseconds, so one host's files never tie).
std::string start_time_key() {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now).count();
  const std::time_t seconds = static_cast<std::time_t>(ns / 1000000000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[64];
  std::snprintf(text, sizeof(text), "%04d%02d%02dT%02d%02d%02d.%09lldZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<long long>(ns % 1000000000));
  return text;
}

std::string file_name_safe(std::string s) {
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_') c = '_';
  }
  return s;
}

}  // namespace

std::string registry_records_dir(const std::string& registry_path) { return registry_path + ".d"; }

std::vector<RecordFile> list_record_files(const std::string& dir) {
  std::vector<RecordFile> files;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (ends_with(name, kPartial)) {
      files.push_back({name.substr(0, name.size() - std::strlen(kPartial)), e.path().string(), false});
    } else if (ends_with(name, kComplete)) {
      files.push_back({name.substr(0, name.size() - std::strlen(kComplete)), e.path().string(), true});
    }
  }
  // Listed in the instant of its rename, a file can appear under both names: the complete one counts.
  std::sort(files.begin(), files.end(), [](const RecordFile& a, const RecordFile& b) {
    return a.key != b.key ? a.key < b.key : a.complete && !b.complete;
  });
  files.erase(std::unique(files.begin(), files.end(),
                          [](const RecordFile& a, const RecordFile& b) { return a.key == b.key; }),
              files.end());
  return files;
}

std::vector<nlohmann::json> read_record_lines(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    // Renamed between the listing and the open: the same lines under the final name.
    if (ends_with(path, kPartial)) {
      const std::string done = path.substr(0, path.size() - std::strlen(".partial"));
      if (fs::exists(done)) return read_record_lines(done);
    }
    throw RunError(path + ": cannot read registry records");
  }
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<nlohmann::json> lines;
  size_t begin = 0;
  int64_t number = 0;
  while (true) {
    const size_t end = text.find('\n', begin);
    if (end == std::string::npos) break;  // no newline: a line a kill cut short, never a record
    ++number;
    try {
      nlohmann::json record = nlohmann::json::parse(text.begin() + static_cast<std::ptrdiff_t>(begin),
                                                    text.begin() + static_cast<std::ptrdiff_t>(end));
      if (!record.is_object() || !record.contains("op")) throw std::runtime_error("no field \"op\"");
      lines.push_back(std::move(record));
    } catch (const std::exception& e) {
      throw RunError(path + ": line " + std::to_string(number) + ": not a registry record (" + e.what() + ")");
    }
    begin = end + 1;
  }
  return lines;
}

RecordWriter::RecordWriter(std::string dir) : dir_(std::move(dir)) {}

RecordWriter::~RecordWriter() {
  if (fd_ < 0) return;
  ::fsync(fd_);
  ::close(fd_);
  std::error_code ec;
  fs::rename(partial_path_, dir_ + "/" + key_ + kComplete, ec);  // a failure leaves .partial: still folded
}

void RecordWriter::begin() {
  fs::create_directories(dir_);
  key_ = start_time_key() + "-" + file_name_safe(host_name()) + "-" + std::to_string(::getpid());
  partial_path_ = dir_ + "/" + key_ + kPartial;
  fd_ = ::open(partial_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw RunError(partial_path_ + ": cannot create registry records: " + std::strerror(errno));
  append({{"op", "records"}, {"format", kRegistryRecordsFormat}, {"version", kRegistryRecordsVersion},
          {"host", host_name()}, {"pid", ::getpid()}, {"git_rev", git_revision()}});
}

void RecordWriter::append(const nlohmann::json& record) {
  if (fd_ < 0) begin();
  const std::string line = record.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw RunError(partial_path_ + ": cannot write registry records: " + std::strerror(errno));
    done += static_cast<size_t>(n);
  }
  ++lines_;
}

void RecordWriter::sync() {
  if (fd_ >= 0 && ::fsync(fd_) != 0) throw RunError(partial_path_ + ": fsync: " + std::strerror(errno));
}

}  // namespace dcuprl
