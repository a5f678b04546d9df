// Files appear under their final name only when complete: written as `<path>.partial`, renamed on commit.
// A crash leaves at most a `.partial` that the next run removes or overwrites; the final file is never
// half-written.
#pragma once
#include <functional>
#include <string>

namespace dcuprl {

class PartialFile {
 public:
  // durable: fsync before the rename, so the file survives a power cut, not only a killed process.
  explicit PartialFile(std::string final_path, bool durable = true);
  ~PartialFile();  // removes the partial file unless committed
  PartialFile(const PartialFile&) = delete;
  PartialFile& operator=(const PartialFile&) = delete;

  const std::string& partial_path() const { return partial_path_; }
  const std::string& final_path() const { return final_path_; }
  void commit();  // fsyncs and renames; throws RunError

 private:
  std::string final_path_;
  std::string partial_path_;
  bool durable_;
  bool committed_ = false;
};

// durable as PartialFile's; a file inside a folder committed as a set needs no fsync of its own
// (checkpoints: the set is what a kill must not split).
void write_file_atomically(const std::string& path, const std::string& contents, bool durable = true);
// write(partial_path) produces the file (e.g. torch::save); it appears under `path` only if write returns.
void write_with(const std::string& path, const std::function<void(const std::string& partial_path)>& write,
                bool durable = false);
void make_parent_dirs(const std::string& path);

// Folders that are replaced as one set (checkpoints): the caller writes `<dir>.partial` whole, then
// commit_directory swaps it in by two renames (`<dir>` -> `<dir>.old`, `<dir>.partial` -> `<dir>`).
// A kill anywhere leaves one complete set; recover_directory, at the next start, keeps it: a half-written
// `.partial` goes, and `<dir>.old` becomes `<dir>` when the second rename did not happen, else goes too.
std::string partial_directory(const std::string& dir);
void commit_directory(const std::string& dir);
void recover_directory(const std::string& dir);
// The whole cycle: write(partial) fills a fresh `<dir>.partial`, then commit_directory. A write that
// throws (a full disk) leaves no `.partial` behind.
void write_directory(const std::string& dir, const std::function<void(const std::string& partial_dir)>& write);

}  // namespace dcuprl
