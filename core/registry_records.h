// The run registry's record files, for a registry on a network file system (DESIGN.md, run registry):
// each process appends its registry writes as JSON lines to a file of its own in `<registry>.d/`, named
// `<UTC time>-<host>-<pid>.jsonl`, written as `.jsonl.partial` and renamed when the process closes its
// registry. One writer per file, no locks, no file rewritten: a kill leaves every line it finished.
// Readers fold the lines into their view; `registry fold` folds them into the registry file itself.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace dcuprl {

constexpr const char* kRegistryRecordsFormat = "dcuprl.registry_records";
constexpr int kRegistryRecordsVersion = 1;

std::string registry_records_dir(const std::string& registry_path);

struct RecordFile {
  std::string key;   // the name without .jsonl / .jsonl.partial: the same while the file is renamed
  std::string path;
  bool complete = false;  // renamed: its process closed the registry
};

// The record files of `dir` in key order (their start times), none when the folder is absent.
std::vector<RecordFile> list_record_files(const std::string& dir);

// The complete lines of a record file, parsed; a last line without its newline (a kill mid-write) is
// left out. RunError naming the file and line where a complete line is not a record.
std::vector<nlohmann::json> read_record_lines(const std::string& path);

class RecordWriter {
 public:
  explicit RecordWriter(std::string dir);
  ~RecordWriter();  // syncs and renames the file to .jsonl (when one was begun)
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;

  const std::string& key() const { return key_; }  // empty until the first line
  int64_t lines() const { return lines_; }
  void append(const nlohmann::json& record);  // one write of one line; the file begins on the first
  void sync();                                // fsync: the lines so far survive a power cut

 private:
  void begin();
  std::string dir_, key_, partial_path_;
  int fd_ = -1;
  int64_t lines_ = 0;
};

}  // namespace dcuprl
