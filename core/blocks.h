// What the long writers (collect, evaluate) share to scale out and survive interrupts (DESIGN.md, data
// formats): --shard i/n as a contiguous range of the global index, and the block files <out>.d/block_NNNN.h5
// a run commits one at a time and assembles into <out> at the end.
#pragma once
#include <cstdint>
#include <string>
#include <utility>

namespace dcuprl {

struct Shard {
  int index = 0, count = 1;
};

// "i/n" with 0 <= i < n; InputError naming --shard otherwise.
Shard parse_shard(const std::string& text);
// Global index range [begin, end) of shard i of n over `total` items.
std::pair<int64_t, int64_t> shard_range(int64_t total, int shard_index, int shard_count);
// <out>.d/block_NNNN.h5: block numbers are global (index / block size), so shards and resumes agree.
std::string block_file_path(const std::string& out, int64_t block);

}  // namespace dcuprl
