#include "core/blocks.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "core/error.h"

using namespace dcuprl;
namespace fs = std::filesystem;

namespace {

// A fresh folder per test, with the run's output path inside it.
std::string fresh_out(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("dcuprl_blocks_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return (dir / "out.h5").string();
}

void write_text(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << text;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

TEST(Blocks, ShardsSplitTheRangeContiguouslyWithoutGapsOrOverlap) {
  int64_t next = 0;
  for (int i = 0; i < 3; ++i) {
    const auto [begin, end] = shard_range(10, i, 3);
    EXPECT_EQ(begin, next);
    next = end;
  }
  EXPECT_EQ(next, 10);
  EXPECT_EQ(parse_shard("1/4").index, 1);
  EXPECT_EQ(parse_shard("1/4").count, 4);
  EXPECT_THROW(parse_shard("4/4"), InputError);
  EXPECT_THROW(parse_shard("1/4x"), InputError);
}

TEST(Blocks, AreNumberedByGlobalIndexSoAShardsEdgeBlocksAreClipped) {
  const std::vector<Block> blocks = blocks_of_range("/d/out.h5", 5, 23, 8);
  ASSERT_EQ(blocks.size(), 3u);
  EXPECT_EQ(blocks[0].id, 0);
  EXPECT_EQ(blocks[0].begin, 5);
  EXPECT_EQ(blocks[0].end, 8);
  EXPECT_EQ(blocks[1].id, 1);
  EXPECT_EQ(blocks[1].begin, 8);
  EXPECT_EQ(blocks[1].end, 16);
  EXPECT_EQ(blocks[2].id, 2);
  EXPECT_EQ(blocks[2].begin, 16);
  EXPECT_EQ(blocks[2].end, 23);
  EXPECT_EQ(blocks[2].size(), 7);
  EXPECT_EQ(blocks[1].path, "/d/out.h5.d/block_0001.h5");
  EXPECT_EQ(block_file_path("/d/out.h5", 12345), "/d/out.h5.d/block_12345.h5");
  EXPECT_EQ(block_folder_path("/d/out.h5"), "/d/out.h5.d");
  EXPECT_TRUE(blocks_of_range("/d/out.h5", 8, 8, 8).empty());
  const std::vector<Block> inside = blocks_of_range("/d/out.h5", 7, 7, 8);  // an empty shard of a small run
  ASSERT_EQ(inside.size(), 1u);
  EXPECT_EQ(inside[0].size(), 0);
  EXPECT_THROW(blocks_of_range("/d/out.h5", 0, 7, 0), std::invalid_argument);
}

TEST(Blocks, ShardsOfOneRunAgreeOnTheBlocksTheyShare) {
  // Shard 0/2 of 10 items ends inside block 1 and shard 1/2 starts there: both name the same file, each
  // with its own part of the block's items.
  const auto [b0, e0] = shard_range(10, 0, 2);
  const auto [b1, e1] = shard_range(10, 1, 2);
  const std::vector<Block> first = blocks_of_range("o", b0, e0, 4), second = blocks_of_range("o", b1, e1, 4);
  ASSERT_EQ(first.back().id, second.front().id);
  EXPECT_EQ(first.back().path, second.front().path);
  EXPECT_EQ(first.back().end, second.front().begin);
}

TEST(Blocks, PlanOffersOnlyExistingFilesToReuseAndKeepsWhatItAccepts) {
  const std::string out = fresh_out("plan");
  const std::vector<Block> blocks = blocks_of_range(out, 0, 10, 3);  // [0,3) [3,6) [6,9) [9,10)
  write_text(blocks[0].path, "complete");
  write_text(blocks[2].path, "damaged");
  write_text(blocks[3].path, "complete");
  std::vector<int64_t> offered;
  const BlockPlan plan = plan_blocks(out, 0, 10, 3, [&](const Block& block) {
    offered.push_back(block.id);
    return read_text(block.path) == "complete";
  });
  EXPECT_EQ(offered, (std::vector<int64_t>{0, 2, 3}));  // in order, never block 1 (no file)
  ASSERT_EQ(plan.all.size(), 4u);
  ASSERT_EQ(plan.pending.size(), 2u);
  EXPECT_EQ(plan.pending[0].id, 1);
  EXPECT_EQ(plan.pending[1].id, 2);
  EXPECT_EQ(plan.reused_items, 3 + 1);
}

TEST(Blocks, PlanLetsTheReuseCheckRefuseAnotherRunsBlock) {
  const std::string out = fresh_out("refuse");
  write_text(block_file_path(out, 0), "other configuration");
  EXPECT_THROW(plan_blocks(out, 0, 4, 4, [](const Block& b) -> bool { throw InputError(b.path + ": another run"); }),
               InputError);
}

TEST(Blocks, CommitShowsABlockOnlyWhenItsWriteReturns) {
  const std::string out = fresh_out("commit");
  const Block block = blocks_of_range(out, 0, 2, 2).front();
  EXPECT_THROW(commit_block(block, [&](const std::string& partial) {
    EXPECT_EQ(partial, block.path + ".partial");
    write_text(partial, "half");
    throw RunError("disk full");
  }),
               RunError);
  EXPECT_FALSE(fs::exists(block.path));
  EXPECT_FALSE(fs::exists(block.path + ".partial"));
  commit_block(block, [&](const std::string& partial) {
    EXPECT_FALSE(fs::exists(block.path));
    write_text(partial, "whole");
  });
  EXPECT_EQ(read_text(block.path), "whole");
  EXPECT_FALSE(fs::exists(block.path + ".partial"));
}

TEST(Blocks, AssembleJoinsEveryBlockInOrderAndLeavesThemForTheCallerToRemove) {
  const std::string out = fresh_out("assemble");
  const std::vector<Block> blocks = blocks_of_range(out, 2, 9, 3);
  for (const Block& block : blocks) {
    commit_block(block, [&](const std::string& partial) {
      write_text(partial, "[" + std::to_string(block.begin) + "," + std::to_string(block.end) + ")");
    });
  }
  assemble_blocks(blocks, [&](const std::vector<std::string>& paths) {
    std::string joined;
    for (const std::string& p : paths) joined += read_text(p);
    write_text(out, joined);
  });
  EXPECT_EQ(read_text(out), "[2,3)[3,6)[6,9)");
  EXPECT_TRUE(fs::exists(blocks[0].path));
  remove_block_folder(out);
  EXPECT_FALSE(fs::exists(block_folder_path(out)));
  EXPECT_TRUE(fs::exists(out));
  remove_block_folder(out);  // none left: nothing to do
}

TEST(Blocks, EmptyFolderRemoverKeepsAFolderWithBlocks) {
  const std::string out = fresh_out("remover");
  { EmptyBlockFolderRemover remover(out); }  // no folder: nothing to do
  fs::create_directories(block_folder_path(out));
  { EmptyBlockFolderRemover remover(out); }
  EXPECT_FALSE(fs::exists(block_folder_path(out)));
  {
    EmptyBlockFolderRemover remover(out);
    write_text(block_file_path(out, 0), "block");
  }
  EXPECT_TRUE(fs::exists(block_file_path(out, 0)));
}
