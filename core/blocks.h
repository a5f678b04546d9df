// What the long writers (collect, evaluate) share to scale out and survive interrupts (DESIGN.md, data
// formats): --shard i/n as a contiguous range of the global index, and the block files <out>.d/block_NNNN.h5
// a run commits one at a time and assembles into <out> at the end.
//
// A run's life over its blocks: plan_blocks() lays out the blocks of its range and keeps those an earlier
// run completed (the caller's reuse check reads them); the caller produces the pending ones, each through
// commit_block(); assemble_blocks() joins every block into <out> with the caller's joiner; and
// remove_block_folder() tidies up once the caller has nothing left that a kill could interrupt. The block
// formats stay the caller's: this file knows paths, ranges and the order of the steps, not HDF5.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace dcuprl {

struct Shard {
  int index = 0, count = 1;
};

// "i/n" with 0 <= i < n; InputError naming --shard otherwise.
Shard parse_shard(const std::string& text);
// Global index range [begin, end) of shard i of n over `total` items.
std::pair<int64_t, int64_t> shard_range(int64_t total, int shard_index, int shard_count);
// <out>.d: the folder of a run's block files.
std::string block_folder_path(const std::string& out);
// <out>.d/block_NNNN.h5: block numbers are global (index / block size), so shards and resumes agree.
std::string block_file_path(const std::string& out, int64_t block);

// Block `id` of a run's range: the global items [begin, end), committed as the file `path`.
struct Block {
  int64_t id = 0, begin = 0, end = 0;
  std::string path;
  int64_t size() const { return end - begin; }
};

// The blocks covering [begin, end), in order: block b holds the global items [b * block_size, (b + 1) *
// block_size) clipped to the range, so a shard's first and last blocks may hold fewer. An empty range
// [k, k) gives no block when k is a block boundary, else its block with no items (an empty shard of a
// small run then still writes an empty block and an empty output, as the stages always have).
// block_size < 1 is a programming error (the settings' ranges exclude it): std::invalid_argument.
std::vector<Block> blocks_of_range(const std::string& out, int64_t begin, int64_t end, int64_t block_size);

// What a run has left to do over its range.
struct BlockPlan {
  std::vector<Block> all;      // every block of the range, in order: what assemble_blocks() joins
  std::vector<Block> pending;  // those still to produce, in order
  int64_t reused_items = 0;    // items in the blocks kept from an earlier run
};

// Lays out the blocks of [begin, end) and offers each one whose file exists, in order, to reuse(block).
// reuse returns true for a complete block it has read (the caller's totals now count it), false for one
// to produce again (unreadable, damaged or incomplete), and throws for a block an incompatible run wrote
// (mixing them would corrupt the output). Blocks without a file are pending, and reuse is not called.
BlockPlan plan_blocks(const std::string& out, int64_t begin, int64_t end, int64_t block_size,
                      const std::function<bool(const Block& block)>& reuse);

// Writes one block: write(partial_path) fills `<block.path>.partial`, which is renamed to block.path when
// write returns; an exception leaves no partial file. Not fsynced: a block damaged by a power cut fails the
// reuse check of the next run and is produced again.
void commit_block(const Block& block, const std::function<void(const std::string& partial_path)>& write);

// Joins the block files of `blocks`, in order, into the run's output: join(block_paths) writes it (as
// `.partial` and renamed, and after checking the disk has room, since it knows the format). The blocks stay:
// the caller removes them with remove_block_folder() once its own last steps are done.
void assemble_blocks(const std::vector<Block>& blocks,
                     const std::function<void(const std::vector<std::string>& block_paths)>& join);

// Removes <out>.d with everything in it; nothing when there is none.
void remove_block_folder(const std::string& out);

// Removes <out>.d when it is an empty folder, on leaving the scope: a run that fails or stops before its
// first block is committed then leaves no folder behind that would make the next run demand --resume for
// nothing to resume. Never throws.
class EmptyBlockFolderRemover {
 public:
  explicit EmptyBlockFolderRemover(const std::string& out) : folder_(block_folder_path(out)) {}
  ~EmptyBlockFolderRemover();
  EmptyBlockFolderRemover(const EmptyBlockFolderRemover&) = delete;
  EmptyBlockFolderRemover& operator=(const EmptyBlockFolderRemover&) = delete;

 private:
  std::string folder_;
};

}  // namespace dcuprl
