#include "core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/fault_injection.h"

namespace dcuprl {

PartialFile::PartialFile(std::string final_path, bool durable)
    : final_path_(std::move(final_path)), partial_path_(final_path_ + ".partial"), durable_(durable) {
  make_parent_dirs(final_path_);
  std::remove(partial_path_.c_str());
}

PartialFile::~PartialFile() {
  if (!committed_) std::remove(partial_path_.c_str());
}

void PartialFile::commit() {
  int fd = durable_ ? ::open(partial_path_.c_str(), O_RDONLY) : -1;
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  kill_point("rename");
  if (std::rename(partial_path_.c_str(), final_path_.c_str()) != 0) {
    throw RunError(final_path_ + ": cannot rename " + partial_path_ + " into place");
  }
  committed_ = true;
  kill_point("renamed");
}

void write_file_atomically(const std::string& path, const std::string& contents, bool durable) {
  PartialFile file(path, durable);
  {
    std::ofstream out(file.partial_path(), std::ios::binary);
    out << contents;
    out.close();  // a full disk shows at the flush, not at the <<
    if (!out) throw RunError(path + ": write failed (disk full or not writable?)");
  }
  file.commit();
}

void make_parent_dirs(const std::string& path) {
  std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec) throw RunError(parent.string() + ": cannot create directory: " + ec.message());
}

void write_with(const std::string& path, const std::function<void(const std::string& partial_path)>& write, bool durable) {
  PartialFile file(path, durable);
  write(file.partial_path());
  file.commit();
}

std::string partial_directory(const std::string& dir) { return dir + ".partial"; }

void commit_directory(const std::string& dir) {
  namespace fs = std::filesystem;
  const std::string old = dir + ".old";
  fs::remove_all(old);
  if (fs::exists(dir)) {
    kill_point("rename");
    fs::rename(dir, old);
    kill_point("renamed");
  }
  kill_point("rename");
  fs::rename(partial_directory(dir), dir);
  kill_point("renamed");
  fs::remove_all(old);
}

void write_directory(const std::string& dir, const std::function<void(const std::string& partial_dir)>& write) {
  namespace fs = std::filesystem;
  const std::string partial = partial_directory(dir);
  fs::remove_all(partial);
  fs::create_directories(partial);
  try {
    write(partial);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(partial, ec);
    throw;
  }
  commit_directory(dir);
}

void recover_directory(const std::string& dir) {
  namespace fs = std::filesystem;
  const std::string old = dir + ".old";
  fs::remove_all(partial_directory(dir));
  if (fs::exists(old) && !fs::exists(dir)) fs::rename(old, dir);  // <dir> only ever appears complete
  fs::remove_all(old);
}

}  // namespace dcuprl
