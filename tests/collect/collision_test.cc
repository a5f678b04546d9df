#include "collect/collision.h"

#include <gtest/gtest.h>

#include <cmath>

#include "collect/env.h"
#include "core/rng.h"
#include "test_world.h"

using namespace dcuprl;
using namespace dcuprl::testing;

TEST(Clearance, EqualsAxisDistanceMinusRadiusForCylinder) {
  // 256 segments: the facets lie within r (1 - cos(pi/256)) = 4.5e-5 m of the true circle.
  const double r = 0.6;
  std::vector<TriangleMesh> meshes = {obstacle(make_cylinder({1.0f, -2.0f}, static_cast<float>(r), 0, 5, 256, 1), "cyl")};
  ObstacleField field(meshes);
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    const double angle = rng.uniform(0, 2 * M_PI), d = rng.uniform(0.65, 4.0);
    const Eigen::Vector3d p(1.0 + d * std::cos(angle), -2.0 + d * std::sin(angle), rng.uniform(0.5, 4.5));
    const ClearanceQuery q = field.clearance(p);
    ASSERT_NEAR(q.clearance_m, std::abs(d - r), 1e-4) << "d=" << d << " angle=" << angle;
    EXPECT_EQ(q.mesh, 0);
  }
}

TEST(Clearance, EqualsDistanceToAWallPlane) {
  ObstacleField field({wall_at(4.9f)});
  for (double x : {0.0, 3.0, 4.28, 4.5}) {
    EXPECT_NEAR(field.clearance({x, 1.0, 2.0}).clearance_m, 4.9 - x, 1e-6);
  }
  EXPECT_NEAR(field.clearance({4.9, 0, 2}).clearance_m, 0.0, 1e-4);  // touching
}

TEST(Clearance, OnlyObstaclesCount) {
  TriangleMesh floor = make_plane(0, 0, 20, 20, 0, true, 1);  // not an obstacle
  ObstacleField field({floor, wall_at(3.0f)});
  // 2 m above the floor and 3 m from the wall: the wall is nearest among obstacles.
  EXPECT_NEAR(field.clearance({0, 0, 2.0}).clearance_m, 3.0, 1e-6);
  EXPECT_EQ(field.clearance({0, 0, 2.0}).mesh, 1);
}

TEST(Clearance, InsideAnObstacleIsDetected) {
  auto world = world_of({obstacle(make_cylinder({0, 0}, 1.5f, 0, 5, 128, 1), "cyl"), wall_at(6.0f)});
  EXPECT_TRUE(world->inside_obstacle({0.2, 0.1, 2.0}));
  EXPECT_FALSE(world->inside_obstacle({3.0, 0.1, 2.0}));
}

namespace {

// Flies straight at a wall face at x = 5 for one control period from clearance `start`, at full speed.
StepResult approach_wall(double end_clearance, EnvState* out = nullptr) {
  WorldSpec spec = default_spec("wall");
  spec.vehicle.actuation_noise = 0;
  auto world = world_of({wall_at(5.0f)}, spec);
  const double travel = spec.vehicle.max_linear_m_s * spec.vehicle.dt_s;
  EnvState s;
  s.vehicle = {5.0 - end_clearance - travel, 0, 2, 0};
  s.clearance_m = end_clearance + travel;
  StepResult r = step_env(*world, s, 1.0, 0.0);
  if (out) *out = s;
  return r;
}

}  // namespace

TEST(Crash, ThresholdFlipsBetween061And063) {
  EnvState s;
  StepResult safe = approach_wall(0.63, &s);
  EXPECT_FALSE(safe.crashed);
  EXPECT_DOUBLE_EQ(safe.reward, 0.01);
  EXPECT_NEAR(s.clearance_m, 0.63, 1e-6);
  EXPECT_NEAR(s.vehicle.x, 5.0 - 0.63, 1e-9);

  StepResult crash = approach_wall(0.61, &s);
  EXPECT_TRUE(crash.crashed);
  EXPECT_DOUBLE_EQ(crash.reward, -1.0);
  EXPECT_TRUE(s.done());
  // Stopped at the first sub-step (<= 1 cm of travel each) below 0.62 m.
  EXPECT_LT(s.clearance_m, 0.62);
  EXPECT_GT(s.clearance_m, 0.62 - 0.0101);
  EXPECT_EQ(s.crash_mesh, 0);
}

TEST(Crash, SubStepsCatchAnObstacleGrazedMidPeriod) {
  // Fly past a thin post: clearance at both ends of the period is fine, but not in between.
  WorldSpec spec = default_spec("post");
  auto world = world_of({obstacle(make_cylinder({0, 0.7f}, 0.1f, 0, 5, 64, 1), "post")}, spec);
  const BodyVelocity fast{3.0, 0, 0};  // 60 cm in a period
  // From 30 cm before the post to 30 cm past it, 0.7 m from its axis (clearance 0.6 at the closest point).
  const VehicleState from{-0.3, 0, 2, 0};
  const double c0 = world->clearance({-0.3, 0, 2}).clearance_m;
  const double c1 = world->clearance({0.3, 0, 2}).clearance_m;
  ASSERT_GT(c0, 0.62);
  ASSERT_GT(c1, 0.62);
  const PathCheck check = check_path(*world, from, c0, fast, 0.2, 0.01, 0.62);
  EXPECT_TRUE(check.crashed);
  EXPECT_LT(check.fraction, 1.0);
}
