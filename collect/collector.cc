#include "collect/collector.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <mutex>

#include <nlohmann/json.hpp>

#include "collect/world.h"
#include "core/atomic_file.h"
#include "core/disk_space.h"
#include "core/build_info.h"
#include "core/config.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/registry.h"
#include "core/sha256.h"
#include "core/signals.h"
#include "core/threads.h"

namespace fs = std::filesystem;

namespace dcuprl {

CollectSettings read_collect_settings(const Config& c) {
  CollectSettings s;
  s.flight = read_random_flight_spec(c);
  s.block_sequences = c.get_in_range<int>("collect.block_sequences", s.block_sequences, 1, 1e6);
  s.deflate_level = c.get_in_range<int>("collect.deflate_level", s.deflate_level, 0, 9);
  return s;
}

std::vector<std::string> expand_world_names(const std::string& arg) {
  // procedural:S:N
  if (arg.rfind("procedural:", 0) == 0) {
    const std::string rest = arg.substr(11);
    const size_t colon = rest.find(':');
    if (colon != std::string::npos) {
      try {
        size_t used_s = 0, used_n = 0;
        const unsigned long long s = std::stoull(rest.substr(0, colon), &used_s);
        const unsigned long long n = std::stoull(rest.substr(colon + 1), &used_n);
        if (used_s != colon || used_n != rest.size() - colon - 1 || n == 0) throw std::invalid_argument("");
        std::vector<std::string> names;
        for (unsigned long long i = 0; i < n; ++i) names.push_back("procedural:" + std::to_string(s + i));
        return names;
      } catch (const std::exception&) {
        throw InputError("--world " + arg + ": expected procedural:<seed>:<count> with integers, count >= 1");
      }
    }
  }
  return {arg};
}

Sequence fly_sequence(const World& world, const CollectSettings& settings, uint64_t run_seed, int64_t global_index,
                      int64_t length) {
  const uint64_t seed = derive_seed(run_seed, "collect.sequence", static_cast<uint64_t>(global_index));
  const PinholeCamera& cam = world.camera();
  const size_t pixels = static_cast<size_t>(cam.width) * cam.height;
  Sequence s;
  s.name = sequence_name(static_cast<uint64_t>(global_index));
  s.seed = seed;
  s.world = world.name();
  s.world_sha256 = world.sha256();
  s.camera_K = cam.K();
  s.width = cam.width;
  s.height = cam.height;
  s.rgb.reserve(static_cast<size_t>(length) * pixels * 3);
  s.depth.reserve(static_cast<size_t>(length) * pixels);
  EnvState state;
  reset_env(world, state, seed, length);  // collect's length, not the world's episode limit, ends a sequence
  RandomFlight flight(settings.flight, derive_seed(seed, "flight"));
  s.terminated_by = "length";
  for (int64_t t = 0; t < length; ++t) {
    s.rgb.resize(s.rgb.size() + pixels * 3);
    s.depth.resize(s.depth.size() + pixels);
    world.render(state.vehicle, s.rgb.data() + s.rgb.size() - pixels * 3, s.depth.data() + s.depth.size() - pixels);
    for (double p : pose7(state.vehicle)) s.pose.push_back(p);
    s.clearance.push_back(static_cast<float>(state.clearance_m));
    const BodyVelocity v = flight.next(world, state);
    s.action.push_back(static_cast<float>(v.forward_m_s));
    s.action.push_back(static_cast<float>(v.yaw_rate_rad_s));
    if (t + 1 == length) break;
    if (step_env_velocity(world, state, v).crashed) {
      s.terminated_by = "crash";
      break;
    }
  }
  return s;
}

namespace {

// Worlds are loaded on first use and shared between workers.
class WorldCache {
 public:
  explicit WorldCache(std::vector<std::string> names) : names_(std::move(names)) {}
  std::shared_ptr<const World> for_sequence(int64_t global_index) {
    const std::string& name = names_[static_cast<size_t>(global_index) % names_.size()];
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = worlds_.find(name);
    if (it != worlds_.end()) return it->second;
    if (worlds_.size() >= 8) worlds_.clear();  // bounded memory for many-world pretraining sets
    auto world = World::load(name);
    worlds_[name] = world;
    return world;
  }

 private:
  std::vector<std::string> names_;
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const World>> worlds_;
};

// A block file is reusable on --resume when it opens, carries the same configuration and holds exactly
// the expected sequences, each readable in full. A block from another configuration is an error (mixing
// them would corrupt the dataset); a damaged one is collected again.
bool block_is_complete(const std::string& path, const std::string& config_json, int64_t begin, int64_t end,
                       int64_t* frames, int64_t* crashed) {
  std::unique_ptr<SequencesReader> reader;
  try {
    reader = std::make_unique<SequencesReader>(path);
  } catch (const InputError& e) {
    spdlog::warn("{}: unreadable block, collecting it again ({})", path, e.what());
    return false;
  }
  if (reader->header().config_json != config_json) {
    throw InputError(path + ": written with another configuration; remove it or use another --out");
  }
  std::vector<std::string> expected;
  for (int64_t i = begin; i < end; ++i) expected.push_back(sequence_name(static_cast<uint64_t>(i)));
  if (reader->names() != expected) return false;
  int64_t block_frames = 0, block_crashed = 0;
  try {
    for (const std::string& name : expected) {
      const Sequence s = reader->read(name);
      block_frames += static_cast<int64_t>(s.frames());
      block_crashed += s.terminated_by == "crash";
    }
  } catch (const InputError& e) {
    spdlog::warn("{}: damaged block, collecting it again ({})", path, e.what());
    return false;
  }
  *frames += block_frames;
  *crashed += block_crashed;
  return true;
}

// The run's summary in the registry; the rate only when this process timed the run (a run settled after
// a kill has none).
void record_collect_metrics(Registry& registry, int64_t run_id, const CollectSummary& summary, bool with_rate) {
  registry.add_metric(run_id, 0, "sequences", static_cast<double>(summary.sequences));
  registry.add_metric(run_id, 0, "frames", static_cast<double>(summary.frames));
  registry.add_metric(run_id, 0, "crashed_sequences", static_cast<double>(summary.crashed));
  if (with_rate) registry.add_metric(run_id, 0, "frames_per_s", summary.frames_per_s);
}

// The header every block and the output carry: the configuration as given plus what the command line
// decided, so that a --resume with other arguments is refused.
std::string collect_header_config(const std::string& config_json, const CollectRequest& req) {
  nlohmann::json file_config = nlohmann::json::parse(config_json);
  file_config["world"] = req.world;
  file_config["seed"] = req.seed;
  file_config["sequences"] = req.sequences;
  file_config["length"] = req.length;
  return file_config.dump();
}

SequencesHeader sequences_header(const World& first_world, const std::string& header_config) {
  SequencesHeader header;
  header.camera_K = first_world.camera().K();
  header.image_width = first_world.camera().width;
  header.image_height = first_world.camera().height;
  header.dt_s = first_world.spec().vehicle.dt_s;
  header.far_m = first_world.camera().far_m;
  header.config_json = header_config;
  header.created_by = git_revision();
  return header;
}

// --resume over a finished output: check it is this collection's and report it. Killed after the final
// rename, the run had the blocks and the registry row left to tidy; they are done here.
CollectSummary settle_complete_output(const CollectRequest& req, const std::string& header_config) {
  CollectSummary summary;
  summary.out = req.out;
  SequencesReader existing(req.out);
  if (existing.header().config_json != header_config) {
    throw InputError(req.out + ": written with another configuration; remove it or use another --out");
  }
  summary.already_complete = true;
  summary.sequences = static_cast<int64_t>(existing.names().size());
  for (const auto& name : existing.names()) summary.frames += static_cast<int64_t>(existing.frames(name));
  summary.sha256 = sha256_file(req.out);
  remove_block_folder(req.out);
  Registry registry(req.registry_path);
  registry.settle_completed_run("collect", req.out, "sequences", req.out, [&](int64_t run_id) {
    for (const auto& name : existing.names()) summary.crashed += existing.read(name).terminated_by == "crash";
    record_collect_metrics(registry, run_id, summary, false);
  });
  return summary;
}

// Flies the sequences of the pending blocks on worker threads (a bounded number ahead of the writer) and
// commits each block as its last sequence is written. Returns the frames flown; counts crashes into
// *crashed. Stops with Interrupted between blocks, or while waiting for a sequence, on a stop request.
int64_t collect_pending_blocks(const std::vector<Block>& pending, const CollectSettings& settings,
                               const CollectRequest& req, const SequencesHeader& header, WorldCache& worlds,
                               Progress& progress, int64_t* crashed) {
  std::vector<int64_t> indices;
  for (const Block& block : pending) {
    for (int64_t i = block.begin; i < block.end; ++i) indices.push_back(i);
  }
  const int threads = thread_budget();
  int64_t new_frames = 0;
  OrderedProducer<Sequence> producer(indices.size(), threads, static_cast<size_t>(2 * threads), [&](size_t k) {
    const int64_t i = indices[k];
    return fly_sequence(*worlds.for_sequence(i), settings, req.seed, i, req.length);
  }, "collect");
  for (const Block& block : pending) {
    commit_block(block, [&](const std::string& partial_path) {
      SequencesWriter writer(partial_path, header, settings.deflate_level);
      for (int64_t i = block.begin; i < block.end; ++i) {
        Sequence s = producer.next();
        new_frames += static_cast<int64_t>(s.frames());
        *crashed += s.terminated_by == "crash";
        writer.write(s);
        progress.advance(1);
      }
      writer.close();
    });
    throw_if_stop_requested("collect");
  }
  return new_frames;
}

// The output from the blocks, in order (chunks are copied, not recompressed).
void join_sequence_blocks(const std::vector<std::string>& block_paths, const std::string& out,
                          const SequencesHeader& header, int deflate_level) {
  require_free_space(out, total_file_size(block_paths) + (1 << 20));
  PartialFile file(out);
  SequencesWriter writer(file.partial_path(), header, deflate_level);
  for (const std::string& path : block_paths) {
    SequencesReader reader(path);
    for (const std::string& name : reader.names()) writer.copy_from(reader, name);
  }
  writer.close();
  file.commit();
}

}  // namespace

CollectSummary run_collect(const CollectSettings& settings, const CollectRequest& req, const std::string& config_json) {
  if (req.sequences <= 0) throw InputError("--sequences must be positive");
  if (req.length <= 0) throw InputError("--length must be positive");
  if (req.out.empty()) throw InputError("--out is required");
  const std::pair<int64_t, int64_t> shard = shard_range(req.sequences, req.shard_index, req.shard_count);
  const int64_t begin = shard.first, end = shard.second;  // plain names: lambdas capture them
  WorldCache worlds(expand_world_names(req.world));
  auto first_world = worlds.for_sequence(begin);  // fails early on a bad world
  const std::string header_config = collect_header_config(config_json, req);

  if (fs::exists(req.out)) {
    if (!req.resume) throw InputError(req.out + ": already exists; pass --resume to check and keep it, or remove it");
    return settle_complete_output(req, header_config);
  }
  if (fs::exists(block_folder_path(req.out)) && !req.resume) {
    throw InputError(req.out + ".d: an interrupted collect left blocks here; pass --resume to continue, or remove it");
  }

  CollectSummary summary;
  summary.out = req.out;
  Registry registry(req.registry_path);
  const int64_t run_id = registry.start_run("collect", req.out, header_config, req.resume);
  const auto started = std::chrono::steady_clock::now();
  EmptyBlockFolderRemover remove_empty_block_folder(req.out);
  registry.record_run(run_id, [&] {
    const SequencesHeader header = sequences_header(*first_world, header_config);
    int64_t done_frames = 0;
    const BlockPlan plan = plan_blocks(req.out, begin, end, settings.block_sequences, [&](const Block& block) {
      return req.resume && block_is_complete(block.path, header_config, block.begin, block.end, &done_frames, &summary.crashed);
    });
    if (plan.reused_items > 0) spdlog::info("resuming: {} of {} sequences already collected", plan.reused_items, end - begin);

    Progress progress("collect " + req.out, static_cast<uint64_t>(end - begin), "seq",
                      static_cast<uint64_t>(plan.reused_items));
    const int64_t new_frames = collect_pending_blocks(plan.pending, settings, req, header, worlds, progress, &summary.crashed);
    progress.finish();
    assemble_blocks(plan.all, [&](const std::vector<std::string>& block_paths) {
      join_sequence_blocks(block_paths, req.out, header, settings.deflate_level);
    });
    remove_block_folder(req.out);

    summary.sequences = end - begin;
    summary.frames = done_frames + new_frames;
    summary.sha256 = registry.add_file_artifact(run_id, "sequences", req.out);
    // End to end: flying, rendering, compressing, assembling and hashing.
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    summary.seconds = seconds;
    summary.frames_per_s = seconds > 0 ? static_cast<double>(new_frames) / seconds : 0;
    record_collect_metrics(registry, run_id, summary, true);
  });
  return summary;
}

}  // namespace dcuprl
