#include "evaluate/episodes_file.h"

#include <cmath>
#include <filesystem>
#include <set>

#include "core/atomic_file.h"
#include "core/disk_space.h"
#include "core/error.h"
#include "core/h5.h"

namespace dcuprl {

std::string episode_group_name(int64_t episode) {
  char name[32];
  std::snprintf(name, sizeof(name), "episode_%06lld", static_cast<long long>(episode));
  return name;
}

namespace {

void write_header(hid_t root, const EpisodesHeader& h) {
  h5::write_attr(root, "format", std::string(kEpisodesFormat));
  h5::write_attr(root, "version", kEpisodesVersion);
  h5::write_attr(root, "world", h.world);
  h5::write_attr(root, "world_sha256", h.world_sha256);
  h5::write_attr(root, "policy", h.policy);
  h5::write_attr(root, "input", h.input);
  h5::write_attr(root, "agent", h.agent);
  h5::write_attr(root, "checkpoint", h.checkpoint);
  h5::write_attr(root, "config", h.config_json);
  h5::write_attr(root, "created_by", h.created_by);
  h5::write_attr(root, "seed", static_cast<int64_t>(h.seed));
  h5::write_attr(root, "max_steps", h.max_steps);
  h5::write_attr(root, "episodes_total", h.episodes_total);
  h5::write_attr(root, "dt", h.dt_s);
  h5::write_attr(root, "action_repeat", h.action_repeat);
  h5::write_attr(root, "precision", h.precision);
  h5::write_attr(root, "image_width", static_cast<int64_t>(h.image_width));
  h5::write_attr(root, "image_height", static_cast<int64_t>(h.image_height));
  h5::write_attr(root, "obs_channels", static_cast<int64_t>(h.obs_channels));
  h5::write_attr(root, "obs_size", static_cast<int64_t>(h.obs_size));
}

EpisodesHeader read_header(hid_t root, const std::string& path) {
  EpisodesHeader h;
  h.world = h5::read_attr_string(root, "world", path);
  h.world_sha256 = h5::read_attr_string(root, "world_sha256", path);
  h.policy = h5::read_attr_string(root, "policy", path);
  h.input = h5::read_attr_string(root, "input", path);
  h.agent = h5::read_attr_string(root, "agent", path);
  h.checkpoint = h5::read_attr_string(root, "checkpoint", path);
  h.config_json = h5::read_attr_string(root, "config", path);
  h.created_by = h5::read_attr_string(root, "created_by", path);
  h.seed = static_cast<uint64_t>(h5::read_attr_int(root, "seed", path));
  h.max_steps = h5::read_attr_int(root, "max_steps", path);
  h.episodes_total = h5::read_attr_int(root, "episodes_total", path);
  h.dt_s = h5::read_attr_double(root, "dt", path);
  h.action_repeat = h5::has_attr(root, "action_repeat") ? h5::read_attr_int(root, "action_repeat", path) : 1;
  h.precision = h5::has_attr(root, "precision") ? h5::read_attr_string(root, "precision", path) : "fp32";
  h.image_width = static_cast<int>(h5::read_attr_int(root, "image_width", path));
  h.image_height = static_cast<int>(h5::read_attr_int(root, "image_height", path));
  h.obs_channels = static_cast<int>(h5::read_attr_int(root, "obs_channels", path));
  h.obs_size = static_cast<int>(h5::read_attr_int(root, "obs_size", path));
  return h;
}

}  // namespace

bool same_evaluation(const EpisodesHeader& a, const EpisodesHeader& b) {
  return a.precision == b.precision && a.world == b.world && a.world_sha256 == b.world_sha256 &&
         a.policy == b.policy && a.agent == b.agent && a.checkpoint == b.checkpoint && a.seed == b.seed &&
         a.max_steps == b.max_steps && a.input == b.input && a.action_repeat == b.action_repeat;
}

void write_episodes(const std::string& path, const EpisodesHeader& header, const std::vector<EpisodeRecord>& episodes) {
  make_parent_dirs(path);
  write_with(path, [&](const std::string& partial) {
    h5::File file = h5::File::create(partial);
    write_header(file.id(), header);
    const h5::WriteOptions plain;
    for (const EpisodeRecord& e : episodes) {
      const std::string name = episode_group_name(e.episode), ctx = path + ":/" + name;
      h5::Handle g = h5::create_group(file.id(), name, ctx);
      const EpisodeOutcome& o = e.outcome;
      h5::write_attr(g.id(), "seed", static_cast<int64_t>(o.seed));
      h5::write_attr(g.id(), "success", static_cast<int64_t>(o.success));
      h5::write_attr(g.id(), "crashed", static_cast<int64_t>(o.crashed));
      h5::write_attr(g.id(), "steps", o.steps);
      h5::write_attr(g.id(), "return", o.episode_return);
      h5::write_attr(g.id(), "path_length_m", o.path_length_m);
      h5::write_attr(g.id(), "min_clearance_m", o.min_clearance_m);
      h5::write_attr(g.id(), "net_displacement_m", o.net_displacement_m);
      h5::write_attr(g.id(), "cells_visited", o.cells_visited);
      h5::write_attr(g.id(), "crash_obstacle", e.crash_obstacle);
      const EpisodeTrace& t = e.trace;
      const hsize_t T = static_cast<hsize_t>(o.steps);
      if (t.pose.size() != 4 * (T + 1) || t.action.size() != 2 * T || t.reward.size() != T || t.clearance.size() != T + 1) {
        throw RunError(ctx + ": the trace does not match the episode's " + std::to_string(T) + " steps");
      }
      std::vector<double> pose(7 * (T + 1));
      for (hsize_t k = 0; k <= T; ++k) {
        const double* p = t.pose.data() + 4 * k;
        double* q = pose.data() + 7 * k;
        q[0] = p[0], q[1] = p[1], q[2] = p[2];
        q[3] = std::cos(p[3] / 2), q[4] = 0, q[5] = 0, q[6] = std::sin(p[3] / 2);  // yaw about +z
      }
      h5::write_dataset(g.id(), "pose", pose.data(), {T + 1, 7}, plain, ctx);
      h5::write_dataset(g.id(), "action", t.action.data(), {T, 2}, plain, ctx);
      h5::write_dataset(g.id(), "reward", t.reward.data(), {T}, plain, ctx);
      h5::write_dataset(g.id(), "clearance", t.clearance.data(), {T + 1}, plain, ctx);
      if (!t.rgb.empty()) {
        const hsize_t H = static_cast<hsize_t>(header.image_height), W = static_cast<hsize_t>(header.image_width);
        const hsize_t C = static_cast<hsize_t>(header.obs_channels), S = static_cast<hsize_t>(header.obs_size);
        h5::write_dataset(g.id(), "rgb", t.rgb.data(), {T, H, W, 3}, {{1, H, W, 3}, 1, false}, ctx);
        if (!t.observation.empty()) {
          h5::write_dataset(g.id(), "observation", t.observation.data(), {T, C, S, S}, {{1, C, S, S}, 1, false}, ctx);
        }
      }
    }
    file.close();
  });
}

struct EpisodesReader::Impl {
  h5::File file;
  std::string path;
};

EpisodesReader::EpisodesReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->file = h5::File::open_read(path);
  const hid_t root = impl_->file.id();
  h5::check_format(root, path, kEpisodesFormat, kEpisodesVersion, "an episodes file");
  header_ = read_header(root, path);
  for (const std::string& name : h5::child_names(root, path)) {
    long long k = 0;
    if (std::sscanf(name.c_str(), "episode_%lld", &k) != 1) throw InputError(path + ": unexpected group /" + name);
    indices_.push_back(k);
  }
}

EpisodesReader::~EpisodesReader() = default;

EpisodeRecord EpisodesReader::read(int64_t episode, bool with_trace, bool with_frames) const {
  const std::string name = episode_group_name(episode), ctx = impl_->path + ":/" + name;
  h5::Handle g = h5::open_group(impl_->file.id(), name, ctx);
  EpisodeRecord e;
  e.episode = episode;
  EpisodeOutcome& o = e.outcome;
  o.seed = static_cast<uint64_t>(h5::read_attr_int(g.id(), "seed", ctx));
  o.success = h5::read_attr_int(g.id(), "success", ctx) != 0;
  o.crashed = h5::read_attr_int(g.id(), "crashed", ctx) != 0;
  o.steps = h5::read_attr_int(g.id(), "steps", ctx);
  o.episode_return = h5::read_attr_double(g.id(), "return", ctx);
  o.path_length_m = h5::read_attr_double(g.id(), "path_length_m", ctx);
  o.min_clearance_m = h5::read_attr_double(g.id(), "min_clearance_m", ctx);
  o.net_displacement_m = h5::read_attr_double(g.id(), "net_displacement_m", ctx);
  o.cells_visited = h5::read_attr_int(g.id(), "cells_visited", ctx);
  e.crash_obstacle = h5::read_attr_string(g.id(), "crash_obstacle", ctx);
  if (with_trace) {
    const std::vector<double> pose = h5::read_dataset<double>(g.id(), "pose", nullptr, ctx);
    for (size_t k = 0; k + 7 <= pose.size(); k += 7) {
      e.trace.pose.insert(e.trace.pose.end(), {pose[k], pose[k + 1], pose[k + 2], 2 * std::atan2(pose[k + 6], pose[k + 3])});
    }
    e.trace.action = h5::read_dataset<float>(g.id(), "action", nullptr, ctx);
    e.trace.reward = h5::read_dataset<float>(g.id(), "reward", nullptr, ctx);
    e.trace.clearance = h5::read_dataset<float>(g.id(), "clearance", nullptr, ctx);
    if (e.trace.pose.size() != 4 * static_cast<size_t>(o.steps + 1)) {
      throw InputError(ctx + "/pose: " + std::to_string(e.trace.pose.size() / 4) + " rows for " + std::to_string(o.steps) +
                       " steps (expected steps + 1)");
    }
  }
  if (with_frames && H5Lexists(g.id(), "rgb", H5P_DEFAULT) > 0) {
    e.trace.rgb = h5::read_dataset<uint8_t>(g.id(), "rgb", nullptr, ctx);
    if (H5Lexists(g.id(), "observation", H5P_DEFAULT) > 0) {
      e.trace.observation = h5::read_dataset<uint8_t>(g.id(), "observation", nullptr, ctx);
    }
  }
  return e;
}

void join_episodes(const std::vector<std::string>& parts, const std::string& out, const std::function<bool(int64_t)>& keep_frames) {
  if (parts.empty()) throw InputError(out + ": no episode files to join");
  std::vector<std::unique_ptr<EpisodesReader>> readers;
  std::set<int64_t> seen;
  for (const std::string& p : parts) {
    readers.push_back(std::make_unique<EpisodesReader>(p));
    const EpisodesHeader &a = readers.front()->header(), &b = readers.back()->header();
    if (!same_evaluation(a, b)) {
      throw InputError(p + ": not of the same evaluation as " + parts.front() + " (world, policy, agent, checkpoint, "
                       "seed, step limit, input, action repeat or precision differ)");
    }
    for (int64_t k : readers.back()->episode_indices()) {
      if (!seen.insert(k).second) throw InputError(p + ": episode " + std::to_string(k) + " is also in another part");
    }
  }
  make_parent_dirs(out);
  require_free_space(out, total_file_size(parts) + (1 << 20));
  write_with(out, [&](const std::string& partial) {
    h5::File file = h5::File::create(partial);
    write_header(file.id(), readers.front()->header());
    for (size_t i = 0; i < parts.size(); ++i) {
      h5::File src = h5::File::open_read(parts[i]);
      for (int64_t k : readers[i]->episode_indices()) {
        const std::string name = episode_group_name(k);
        h5::copy_object(src.id(), name, file.id(), name, parts[i]);
        if (keep_frames && !keep_frames(k)) {
          h5::Handle g = h5::open_group(file.id(), name, partial + ":/" + name);
          for (const char* frames : {"rgb", "observation"}) {
            if (H5Lexists(g.id(), frames, H5P_DEFAULT) > 0 && H5Ldelete(g.id(), frames, H5P_DEFAULT) < 0) {
              throw RunError(partial + ":/" + name + "/" + frames + ": cannot remove");
            }
          }
        }
      }
    }
    file.close();
  });
}

}  // namespace dcuprl
