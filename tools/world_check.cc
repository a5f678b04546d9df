// world_check: a world's obstacle list, start clearance and narrowest passage, and a preview render
// (RGB | depth) from the start pose.
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "collect/env.h"
#include "collect/mesh_distance.h"
#include "collect/world.h"
#include "core/cli.h"
#include "core/error.h"

using namespace dcuprl;

int main(int argc, char** argv) {
  CLI::App app("Check a world: obstacles, start clearance, narrowest passage between obstacles, preview render.",
               "world_check");
  std::string world_name, preview;
  double min_passage = 0;
  std::vector<double> view;
  app.add_option("world", world_name, "stage1 | stage2 | path to world.yaml | procedural:SEED")->required();
  app.add_option("--preview", preview, "write RGB | depth from the start pose to this PNG");
  app.add_option("--view", view, "x y yaw_rad of the preview (default: the start pose)")->expected(3);
  app.add_option("--min-passage", min_passage, "exit 1 when a gap between obstacles is in (0, this) metres");
  return run_cli(app, argc, argv, [&] {
    auto world = World::load(world_name);
    const auto& meshes = world->meshes();
    std::printf("world %s (%s), sha256 %s\n", world->name().c_str(), world->spec().source.c_str(),
                world->sha256().c_str());
    std::vector<int> obstacles;
    for (size_t i = 0; i < meshes.size(); ++i) {
      std::printf("  %-18s %-8s %6zu triangles  texture %d\n", meshes[i].name.c_str(),
                  meshes[i].obstacle ? "obstacle" : "", meshes[i].triangles.size(), meshes[i].texture);
      if (meshes[i].obstacle) obstacles.push_back(static_cast<int>(i));
    }
    const auto& sp = world->spec().spawn;
    const ClearanceQuery start = world->clearance(sp.position);
    std::printf("start (%.2f, %.2f, %.2f): clearance %.3f m to %s\n", sp.position.x(), sp.position.y(),
                sp.position.z(), start.clearance_m, start.mesh >= 0 ? meshes[static_cast<size_t>(start.mesh)].name.c_str() : "-");
    // The spawn disc on a polar grid: the share of it that env's reset can draw from (clear by
    // spawn.min_clearance_m, outside every obstacle). None clear: every episode would fail to start.
    int clear = 0, samples = 0;
    for (int ring = 0; ring <= 10; ++ring) {
      const double r = sp.position_noise_m * ring / 10.0;
      const int around = ring == 0 ? 1 : 8 * ring;
      for (int k = 0; k < around; ++k, ++samples) {
        const double a = 2 * M_PI * k / around;
        const Eigen::Vector3d p = sp.position + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0);
        clear += world->clearance(p).clearance_m >= sp.min_clearance_m && !world->inside_obstacle(p);
      }
    }
    std::printf("spawn disc (radius %.2f m): %d of %d points clear by >= %.2f m%s\n", sp.position_noise_m, clear, samples,
                sp.min_clearance_m, start.clearance_m < sp.min_clearance_m ? "; the start itself is NOT clear" : "");
    if (clear == 0) {  // the world file is at fault: bad input, as every stage that loads it says
      throw InputError(world->spec().source + ": spawn: no point of the spawn disc is clear by spawn.min_clearance_m " +
                     std::to_string(sp.min_clearance_m) + " m (closest obstacle at the start: " +
                     std::to_string(start.clearance_m) + " m)");
    }
    // Touching pieces (gap ~0) form one obstacle; the narrowest passage is the smallest gap above that.
    const MeshDistances gaps(meshes);
    double narrowest = std::numeric_limits<double>::infinity();
    std::string between;
    for (size_t a = 0; a < obstacles.size(); ++a) {
      for (size_t b = a + 1; b < obstacles.size(); ++b) {
        const double d = gaps.between(static_cast<size_t>(obstacles[a]), static_cast<size_t>(obstacles[b]));
        if (d > 1e-3 && d < narrowest) {
          narrowest = d;
          between = meshes[static_cast<size_t>(obstacles[a])].name + " - " + meshes[static_cast<size_t>(obstacles[b])].name;
        }
      }
    }
    std::printf("narrowest passage: %.3f m (%s)\n", narrowest, between.c_str());
    if (!preview.empty()) {
      const PinholeCamera& cam = world->camera();
      std::vector<uint8_t> rgb(static_cast<size_t>(cam.width) * cam.height * 3);
      std::vector<float> depth(static_cast<size_t>(cam.width) * cam.height);
      VehicleState s{sp.position.x(), sp.position.y(), sp.position.z(), sp.yaw_rad};
      if (view.size() == 3) s = {view[0], view[1], sp.position.z(), view[2]};
      world->render(s, rgb.data(), depth.data());
      cv::Mat rgb_mat(cam.height, cam.width, CV_8UC3, rgb.data()), bgr;
      cv::cvtColor(rgb_mat, bgr, cv::COLOR_RGB2BGR);
      cv::Mat depth_mat(cam.height, cam.width, CV_32F, depth.data()), depth8, colored;
      depth_mat.convertTo(depth8, CV_8U, -255.0 / 10.0, 255.0);  // 0 m white .. 10 m black
      cv::applyColorMap(depth8, colored, cv::COLORMAP_INFERNO);
      cv::Mat both;
      cv::hconcat(bgr, colored, both);
      cv::resize(both, both, {}, 3, 3, cv::INTER_NEAREST);
      if (!cv::imwrite(preview, both)) throw RunError(preview + ": cannot write preview");
      std::printf("preview written to %s\n", preview.c_str());
    }
    if (min_passage > 0 && narrowest < min_passage) {
      throw RunError("narrowest passage " + std::to_string(narrowest) + " m is below --min-passage");
    }
  });
}
