#include <gtest/gtest.h>

#include <cmath>

#include "collect/world.h"
#include "test_world.h"

using namespace dcuprl;
using namespace dcuprl::testing;

namespace {

struct Frame {
  std::vector<uint8_t> rgb;
  std::vector<float> depth;
};

Frame render(const World& world, const VehicleState& s) {
  const PinholeCamera& cam = world.camera();
  Frame f{std::vector<uint8_t>(static_cast<size_t>(cam.width) * cam.height * 3),
          std::vector<float>(static_cast<size_t>(cam.width) * cam.height)};
  world.render(s, f.rgb.data(), f.depth.data());
  return f;
}

float depth_at(const World& w, const Frame& f, int row, int col) {
  return f.depth[static_cast<size_t>(row) * w.camera().width + col];
}

}  // namespace

TEST(Render, DepthOfAWallFacingTheCameraIsItsDistance) {
  auto world = world_of({wall_at(3.25f)});
  const Frame f = render(*world, {0, 0, 2, 0});  // facing +x
  const int H = world->camera().height, W = world->camera().width;
  // z-depth of a fronto-parallel plane is the same at every pixel, the centre included.
  EXPECT_NEAR(depth_at(*world, f, H / 2, W / 2), 3.25, 1e-3);
  EXPECT_NEAR(depth_at(*world, f, H / 2 - 1, W / 2 - 1), 3.25, 1e-3);
  EXPECT_NEAR(depth_at(*world, f, 0, 0), 3.25, 1e-3);
  EXPECT_NEAR(depth_at(*world, f, H - 1, W - 1), 3.25, 1e-3);
}

TEST(Render, YawTurnsTheViewCounterClockwise) {
  // A wall only at +y: visible when yawed +90 degrees (left turn), not at yaw 0.
  TriangleMesh m = obstacle(make_box({0, 4.1f, 5}, {40, 0.2f, 10}, 0, 2), "north");
  auto world = world_of({m});
  const int H = world->camera().height, W = world->camera().width;
  EXPECT_NEAR(depth_at(*world, render(*world, {0, 0, 2, M_PI / 2}), H / 2, W / 2), 4.0, 1e-3);
  EXPECT_GE(depth_at(*world, render(*world, {0, 0, 2, 0}), H / 2, W / 2), 99.0);
}

TEST(Render, OffAxisPixelOnTheFloorHasAnalyticDepth) {
  TriangleMesh floor = make_plane(0, 0, 200, 200, 0, true, 2);
  floor.name = "floor";
  auto world = world_of({floor});
  const Frame f = render(*world, {0, 0, 2.0, 0.3});
  const PinholeCamera& cam = world->camera();
  for (auto [row, col] : {std::pair{100, 20}, {127, 159}, {70, 80}, {90, 3}}) {
    // The ray through (row, col) descends (v - cy) / fy metres per metre of depth: z = h fy / (v - cy).
    const double yn = (row + 0.5 - cam.cy) / cam.fy;
    EXPECT_NEAR(depth_at(*world, f, row, col), 2.0 / yn, 1e-3 * (2.0 / yn)) << row << "," << col;
  }
}

TEST(Render, RaysThatMissStoreTheFarPlaneAndSky) {
  TriangleMesh floor = make_plane(0, 0, 200, 200, 0, true, 2);
  auto world = world_of({floor});
  const Frame f = render(*world, {0, 0, 2.0, 0});
  const int W = world->camera().width;
  for (int col = 0; col < W; ++col) EXPECT_EQ(depth_at(*world, f, 0, col), 100.0f);
  // Sky: blue channel above red, brighter towards the zenith than at the horizon.
  EXPECT_GT(f.rgb[2], f.rgb[0]);
}

TEST(Render, TexturedSurfacesShowTheirTextureAndRenderingIsDeterministic) {
  auto world = world_of({wall_at(2.0f)});
  const VehicleState s{0, 0.3, 2, 0.1};
  const Frame a = render(*world, s), b = render(*world, s);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.depth, b.depth);
  double mean = 0, var = 0;
  for (uint8_t v : a.rgb) mean += v;
  mean /= static_cast<double>(a.rgb.size());
  for (uint8_t v : a.rgb) var += (v - mean) * (v - mean);
  // An untextured plane under one directional light is uniform (sd ~0); the bricks are not.
  EXPECT_GT(std::sqrt(var / static_cast<double>(a.rgb.size())), 2.0) << "a textured wall should not be flat";
}

TEST(Render, FramesChangeSmoothlyUnderSmallMotion) {
  // Mip-mapped texture filtering: a 1 cm move changes the image a little, not by texel aliasing.
  auto world = world_of({wall_at(6.0f)});
  const Frame a = render(*world, {0, 0, 2, 0}), b = render(*world, {0, 0.01, 2, 0});
  double diff = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) diff += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  EXPECT_LT(diff / static_cast<double>(a.rgb.size()), 8.0);
}
