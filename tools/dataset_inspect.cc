// dataset_inspect: a readable summary of a sequences file (header, sequences, lengths, how they ended,
// depth and clearance ranges), with --sequence one sequence in detail, and with --motion the camera motion
// between frames (with --out also kept as DIR/table.md, a results table the docs copy).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include "core/atomic_file.h"
#include "core/build_info.h"
#include "core/cli.h"
#include "core/error.h"
#include "core/machine_info.h"
#include "core/motion.h"
#include "core/sequences_io.h"

using namespace dcuprl;

namespace {

double median_valid_depth(std::vector<float> depth, double far_m) {
  depth.erase(std::remove_if(depth.begin(), depth.end(), [&](float d) { return !(d > 1e-3f && d < far_m); }), depth.end());
  if (depth.empty()) return far_m;
  std::nth_element(depth.begin(), depth.begin() + static_cast<std::ptrdiff_t>(depth.size() / 2), depth.end());
  return depth[depth.size() / 2];
}

// Translation, rotation and rotation flow / parallax between frames t and t + stride of every sequence,
// printed; with out_dir also written as out_dir/table.md under a line naming the command, revision and machine.
void print_motion(const SequencesReader& reader, int stride, const std::string& out_dir, const std::string& command) {
  const SequencesHeader& h = reader.header();
  std::vector<double> translation, rotation, ratio, flow_px, parallax_px;
  for (const std::string& name : reader.names()) {
    const std::vector<double> pose = reader.read_poses(name);
    std::array<double, 9> K;
    int64_t width = 0, height = 0;
    reader.camera_of(name, &K, &width, &height);
    const size_t T = pose.size() / 7;
    std::vector<float> depth(static_cast<size_t>(width * height));
    for (size_t t = 0; t + static_cast<size_t>(stride) < T; ++t) {
      const FrameMotion m = relative_motion(&pose[7 * t], &pose[7 * (t + static_cast<size_t>(stride))]);
      reader.read_depth_frame(name, t, depth.data());
      const double z = median_valid_depth(depth, h.far_m);
      translation.push_back(m.translation_m);
      rotation.push_back(m.rotation_rad);
      ratio.push_back(rotation_to_parallax(m, z));
      flow_px.push_back(K[0] * m.rotation_rad);
      parallax_px.push_back(K[0] * m.translation_m / z);
    }
  }
  std::printf("  motion between frames t and t + %d (%.2f s), %zu pairs:      p10    median       p90\n", stride,
              stride * h.dt_s, translation.size());
  std::ostringstream md;
  char line[256];
  std::snprintf(line, sizeof(line), "%zu pairs of frames t and t + %d (%.2f s) of every sequence", translation.size(), stride,
                stride * h.dt_s);
  md << "# Camera motion of " << std::filesystem::path(reader.path()).filename().string() << "\n\nWritten " << utc_timestamp()
     << " by `" << command << "` at revision " << git_revision() << "; " << machine_description() << ". " << line
     << "; the parallax at each frame's median depth.\n\n| between the frames | p10 | median | p90 |\n|---|---|---|---|\n";
  auto row = [&](const char* what, const std::vector<double>& v) {
    const Percentiles p = percentiles(v);
    std::printf("    %-44s %9.4f %9.4f %9.4f\n", what, p.p10, p.median, p.p90);
    std::string cell = what;  // a | inside a Markdown cell is escaped
    for (size_t at = cell.find('|'); at != std::string::npos; at = cell.find('|', at + 2)) cell.insert(at, "\\");
    std::snprintf(line, sizeof(line), "| %s | %.4f | %.4f | %.4f |\n", cell.c_str(), p.p10, p.median, p.p90);
    md << line;
  };
  row("translation m", translation);
  row("rotation rad", rotation);
  row("rotation flow px (fx x angle)", flow_px);
  row("parallax px (fx x |t| / median depth)", parallax_px);
  row("rotation flow / parallax (KITTI ~0.3-1.4)", ratio);
  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    write_file_atomically((std::filesystem::path(out_dir) / "table.md").string(), md.str());
    std::printf("  written to %s/table.md\n", out_dir.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Summarise a sequences HDF5 file written by collect.", "dataset_inspect");
  std::string path, only;
  bool full = false;
  bool motion = false;
  int motion_stride = 4;
  app.add_option("file", path, "sequences file")->required();
  app.add_flag("--motion", motion,
               "camera motion between frames t and t + --stride: translation, rotation, rotation flow / parallax "
               "(median and p10-p90)");
  app.add_option("--stride", motion_stride, "frames between the pair --motion measures (depth.stride)")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--sequence", only, "show one sequence frame by frame (every 10th frame)");
  app.add_flag("--full", full, "read every array (checks the whole file; slower)");
  std::string out_dir;
  app.add_option("--out", out_dir, "with --motion: also write DIR/table.md (the table, with the command, revision and machine)");
  return run_cli(app, argc, argv, [&] {
    SequencesReader reader(path);
    const SequencesHeader& h = reader.header();
    std::printf("%s: %s v%lld, created by %s\n", path.c_str(), kSequencesFormat, static_cast<long long>(kSequencesVersion),
                h.created_by.c_str());
    std::printf("  image %lld x %lld, dt %.3f s, far %.1f m, K = [%.2f 0 %.2f; 0 %.2f %.2f; 0 0 1]\n",
                static_cast<long long>(h.image_width), static_cast<long long>(h.image_height), h.dt_s, h.far_m,
                h.camera_K[0], h.camera_K[2], h.camera_K[4], h.camera_K[5]);
    if (!out_dir.empty() && !motion) throw InputError("--out: only with --motion");
    if (motion) {
      if (motion_stride < 1) throw InputError("--motion: the stride must be >= 1, found " + std::to_string(motion_stride));
      print_motion(reader, motion_stride, out_dir,
                   "dataset_inspect " + path + " --motion --stride " + std::to_string(motion_stride) + (out_dir.empty() ? "" : " --out " + out_dir));
      return;
    }
    if (!only.empty()) {
      Sequence s = reader.read(only);
      std::printf("%s: world %s, seed %llu, %zu frames, ended by %s\n", s.name.c_str(), s.world.c_str(),
                  static_cast<unsigned long long>(s.seed), s.frames(), s.terminated_by.c_str());
      std::printf("  %5s %8s %8s %8s %9s %9s %10s\n", "frame", "x", "y", "yaw", "v m/s", "w rad/s", "clear m");
      for (size_t t = 0; t < s.frames(); t += (t + 10 < s.frames() ? 10 : std::max<size_t>(1, s.frames() - 1 - t))) {
        const double qw = s.pose[t * 7 + 3], qz = s.pose[t * 7 + 6];
        std::printf("  %5zu %8.3f %8.3f %8.3f %9.3f %9.3f %10.3f\n", t, s.pose[t * 7], s.pose[t * 7 + 1],
                    2 * std::atan2(qz, qw), s.action[t * 2], s.action[t * 2 + 1], s.clearance[t]);
        if (t + 1 >= s.frames()) break;
      }
      return;
    }
    std::map<std::string, int> ended, worlds;
    size_t frames = 0, shortest = std::numeric_limits<size_t>::max(), longest = 0;
    float min_clear = std::numeric_limits<float>::infinity(), min_depth = min_clear, max_depth = 0;
    double valid = 0, total_px = 0;
    for (const std::string& name : reader.names()) {
      if (full) {
        Sequence s = reader.read(name);
        ended[s.terminated_by]++;
        worlds[s.world]++;
        frames += s.frames();
        shortest = std::min(shortest, s.frames());
        longest = std::max(longest, s.frames());
        for (float c : s.clearance) min_clear = std::min(min_clear, c);
        for (float d : s.depth) {
          total_px += 1;
          if (d < h.far_m) {
            valid += 1;
            min_depth = std::min(min_depth, d);
            max_depth = std::max(max_depth, d);
          }
        }
      } else {
        size_t n = reader.frames(name);
        frames += n;
        shortest = std::min(shortest, n);
        longest = std::max(longest, n);
      }
    }
    const size_t n = reader.names().size();
    std::printf("  %zu sequences, %zu frames (length %zu..%zu, mean %.1f)\n", n, frames, n ? shortest : 0, longest,
                n ? static_cast<double>(frames) / static_cast<double>(n) : 0.0);
    if (full) {
      for (const auto& [how, count] : ended) std::printf("  ended by %-7s %d\n", how.c_str(), count);
      for (const auto& [world, count] : worlds) std::printf("  world %-20s %d sequences\n", world.c_str(), count);
      std::printf("  clearance min %.3f m; depth %.3f..%.3f m on %.1f%% of pixels (the rest is sky)\n", min_clear,
                  min_depth, max_depth, total_px > 0 ? 100.0 * valid / total_px : 0.0);
    } else {
      std::printf("  (--full reads every array: how sequences ended, worlds, depth and clearance ranges)\n");
    }
  });
}
