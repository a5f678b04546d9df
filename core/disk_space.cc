#include "core/disk_space.h"

#include <filesystem>

#include "core/error.h"

namespace dcuprl {

namespace fs = std::filesystem;

void require_free_space(const std::string& path, uint64_t bytes) {
  fs::path where = fs::absolute(path);
  std::error_code ec;
  while (!fs::exists(where, ec) && where.has_parent_path() && where != where.parent_path()) where = where.parent_path();
  const fs::space_info space = fs::space(where, ec);
  if (ec) return;  // unknown: let the write itself report
  if (space.available < bytes) {
    throw RunError(path + ": needs about " + std::to_string(bytes / 1024 + 1) + " KiB free, the disk has " +
                   std::to_string(space.available / 1024) + " KiB (disk full?)");
  }
}

uint64_t total_file_size(const std::vector<std::string>& paths) {
  uint64_t total = 0;
  for (const std::string& p : paths) {
    std::error_code ec;
    const auto size = fs::file_size(p, ec);
    if (!ec) total += size;
  }
  return total;
}

}  // namespace dcuprl
