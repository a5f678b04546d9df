#include "core/blocks.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;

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

std::string block_folder_path(const std::string& out) { return out + ".d"; }

std::string block_file_path(const std::string& out, int64_t block) {
  char name[32];
  std::snprintf(name, sizeof(name), "block_%04lld.h5", static_cast<long long>(block));
  return (fs::path(block_folder_path(out)) / name).string();
}

std::vector<Block> blocks_of_range(const std::string& out, int64_t begin, int64_t end, int64_t block_size) {
  if (block_size < 1) throw std::invalid_argument("blocks_of_range: block_size " + std::to_string(block_size) + " < 1");
  std::vector<Block> blocks;
  for (int64_t b = begin / block_size; b * block_size < end; ++b) {
    blocks.push_back(Block{b, std::max(begin, b * block_size), std::min(end, (b + 1) * block_size), block_file_path(out, b)});
  }
  return blocks;
}

BlockPlan plan_blocks(const std::string& out, int64_t begin, int64_t end, int64_t block_size,
                      const std::function<bool(const Block&)>& reuse) {
  BlockPlan plan;
  plan.all = blocks_of_range(out, begin, end, block_size);
  for (const Block& block : plan.all) {
    if (fs::exists(block.path) && reuse(block)) {
      plan.reused_items += block.size();
    } else {
      plan.pending.push_back(block);
    }
  }
  return plan;
}

void commit_block(const Block& block, const std::function<void(const std::string& partial_path)>& write) {
  write_with(block.path, write, /*durable=*/false);
}

void assemble_blocks(const std::vector<Block>& blocks, const std::function<void(const std::vector<std::string>&)>& join) {
  std::vector<std::string> paths;
  for (const Block& block : blocks) paths.push_back(block.path);
  join(paths);
}

void remove_block_folder(const std::string& out) { fs::remove_all(block_folder_path(out)); }

EmptyBlockFolderRemover::~EmptyBlockFolderRemover() {
  std::error_code ec;
  if (fs::is_directory(folder_, ec) && fs::is_empty(folder_, ec)) fs::remove(folder_, ec);
}

}  // namespace dcuprl
