#include "core/blocks.h"

#include <cstdio>
#include <filesystem>

#include "core/error.h"

namespace dcuprl {

Shard parse_shard(const std::string& text) {
  Shard s;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &s.index, &s.count, &tail) != 2) {
    throw InputError("--shard " + text + ": expected i/n");
  }
  shard_range(0, s.index, s.count);  // validates
  return s;
}

std::pair<int64_t, int64_t> shard_range(int64_t total, int i, int n) {
  if (n <= 0 || i < 0 || i >= n) throw InputError("--shard " + std::to_string(i) + "/" + std::to_string(n) + ": need 0 <= i < n");
  return {total * i / n, total * (i + 1) / n};
}

std::string block_file_path(const std::string& out, int64_t block) {
  char name[32];
  std::snprintf(name, sizeof(name), "block_%04lld.h5", static_cast<long long>(block));
  return (std::filesystem::path(out + ".d") / name).string();
}

}  // namespace dcuprl
