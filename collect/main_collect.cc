// collect: fly random sequences through a world and write them as a sequences HDF5 file.
#include <cstdio>

#include <opencv2/core.hpp>

#include "collect/collector.h"
#include "core/cli.h"
#include "core/error.h"

int main(int argc, char** argv) {
  using namespace dcuprl;
  CLI::App app("Fly temporally correlated random actions through a mesh world and store RGB, ground-truth depth, "
               "poses, actions and clearance as HDF5 sequences (DESIGN.md, sequences format v1).",
               "collect");
  CommonOptions common;
  CollectRequest req;
  std::string shard = "0/1";
  add_common_options(app, common);
  app.add_option("--world", req.world, "stage1 | stage2 | path to world.yaml | procedural:SEED[:COUNT]")->required();
  app.add_option("--sequences", req.sequences, "number of sequences (all shards together)")
      ->check(CLI::PositiveNumber);
  app.add_option("--length", req.length, "frames per sequence at most (a crash ends one earlier)")
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", req.seed, "run seed; each sequence's seed derives from it and its index")
      ->capture_default_str();
  app.add_option("--out", req.out, "output file, e.g. runs/quick/sequences.h5");
  app.add_option("--shard", shard, "i/n: collect the i-th of n contiguous ranges (0-based)")->capture_default_str();
  app.add_flag("--resume", req.resume, "keep complete blocks of an interrupted run and collect the rest");
  return run_cli(app, argc, argv, [&] {
    Config config = load_config(common);
    allow_other_sections(config, "collect");
    const CollectSettings settings = read_collect_settings(config);
    // The command line wins over the profile; both keys are read so that neither is reported unknown.
    const int64_t config_sequences = config.get_in_range<int64_t>("collect.sequences", 8, 1, 1e8);
    const int64_t config_length = config.get_in_range<int64_t>("collect.length", 100, 1, 1e8);
    if (req.sequences == 0) req.sequences = config_sequences;
    if (req.length == 0) req.length = config_length;
    config.check_all_keys_known();
    if (common.print_config) {
      std::fputs(config.resolved_yaml().c_str(), stdout);
      return;
    }
    if (req.out.empty()) throw InputError("--out is required");
    const Shard sh = parse_shard(shard);
    req.shard_index = sh.index;
    req.shard_count = sh.count;
    req.registry_path = common.registry_path;
    cv::setNumThreads(1);
    // Only what shapes the data identifies it: the collect section (not threads, not other stages).
    const CollectSummary s = run_collect(settings, req, "{\"collect\":" + config.resolved_json("collect") + "}");
    if (s.already_complete) {
      std::printf("%s: already complete: %lld sequences, %lld frames (sha256 %s)\n", s.out.c_str(),
                  static_cast<long long>(s.sequences), static_cast<long long>(s.frames), s.sha256.c_str());
    } else {
      std::printf("%s: %lld sequences (%lld ended by a crash), %lld frames, %.1f s, %.0f frames/s, sha256 %s\n",
                  s.out.c_str(), static_cast<long long>(s.sequences), static_cast<long long>(s.crashed),
                  static_cast<long long>(s.frames), s.seconds, s.frames_per_s, s.sha256.c_str());
    }
  });
}
