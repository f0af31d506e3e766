// Robot motion, collisions, odometry noise statistics and determinism.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "sim_test_util.h"
#include "splam_mm/core/sim/route.h"

namespace splam_mm {
namespace core {
namespace sim {
namespace {

using test::exactConfig;
using test::initOrDie;
using test::wallWorld;

struct Stats {
  double mean = 0.0, sd = 0.0;
};

Stats stats(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x;
  s.mean /= v.size();
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(s.sd / (v.size() - 1));
  return s;
}

/** Final odometry (x, heading) after `steps` equal true increments, over `runs` seeds. */
void drive(const OdometryNoiseConfig& c, int runs, int steps, double ds, double dth, std::vector<double>* xs,
           std::vector<double>* ths) {
  for (int r = 0; r < runs; ++r) {
    WheelOdometry odo(c, 1000u + r);
    double heading = 0.0;  // unwrapped
    for (int k = 0; k < steps; ++k) {
      const double before = odo.pose().theta;
      odo.integrate(ds, dth);
      heading += normalizeAngle(odo.pose().theta - before);
    }
    xs->push_back(odo.pose().x);
    ths->push_back(heading);
  }
}

constexpr int kRuns = 400;

TEST(OdometryNoise, StraightLineDistanceBiasAndSpread) {
  OdometryNoiseConfig c;
  c.var_ang_per_m = c.var_ang_per_rad = 0.0;  // no heading noise: x is the measured distance
  c.curvature_bias = 0.0;
  for (int steps : {1000, 100}) {  // 10 m in 1 cm or 10 cm steps: same statistics (random walk)
    std::vector<double> xs, ths;
    drive(c, kRuns, steps, 10.0 / steps, 0.0, &xs, &ths);
    const Stats s = stats(xs);
    const double sd = std::sqrt(c.var_lin_per_m * 10.0);  // 0.0316 m
    EXPECT_NEAR(s.mean, 10.0 * (1.0 + c.linear_bias), 4.0 * sd / std::sqrt(kRuns)) << steps;
    EXPECT_NEAR(s.sd, sd, 0.15 * sd) << steps;
  }
}

TEST(OdometryNoise, RotationBiasAndSpread) {
  OdometryNoiseConfig c;
  c.var_lin_per_rad = 0.0;
  std::vector<double> xs, ths;
  drive(c, kRuns, 500, 0.0, 2.0 / 500, &xs, &ths);  // 2 rad in place
  const Stats s = stats(ths);
  const double sd = std::sqrt(c.var_ang_per_rad * 2.0);
  EXPECT_NEAR(s.mean, 2.0 * (1.0 + c.angular_bias), 4.0 * sd / std::sqrt(kRuns));
  EXPECT_NEAR(s.sd, sd, 0.15 * sd);
  EXPECT_NEAR(stats(xs).sd, 0.0, 1e-12);  // turning in place does not translate
}

TEST(OdometryNoise, HeadingDriftPerMetre) {
  OdometryNoiseConfig c;
  c.curvature_bias = 0.003;
  std::vector<double> xs, ths;
  drive(c, kRuns, 500, 0.02, 0.0, &xs, &ths);  // 10 m straight
  const Stats s = stats(ths);
  const double sd = std::sqrt(c.var_ang_per_m * 10.0);
  EXPECT_NEAR(s.mean, 0.03, 4.0 * sd / std::sqrt(kRuns));
  EXPECT_NEAR(s.sd, sd, 0.15 * sd);
}

TEST(OdometryNoise, AtRestReadsNothingAndSeedsDiffer) {
  OdometryNoiseConfig c;
  WheelOdometry a(c, 1), b(c, 1), other(c, 2);
  for (int k = 0; k < 100; ++k) {
    a.integrate(0.0, 0.0);
    b.integrate(0.01, 0.0);
    other.integrate(0.01, 0.0);
  }
  EXPECT_EQ(a.pose().x, 0.0);
  EXPECT_EQ(a.pose().theta, 0.0);
  EXPECT_NE(b.pose().x, other.pose().x);
}

TEST(DiffDrive, AccelerationLimitsAndTimeout) {
  Simulator sim;
  initOrDie(&sim, wallWorld(4.5), exactConfig());
  ASSERT_TRUE(sim.setCommand(1.0, 0.0).ok());
  for (int k = 0; k < 10; ++k) sim.step();  // 0.1 s at 0.8 m/s^2
  EXPECT_NEAR(sim.trueLinearVelocity(), 0.08, 1e-9);
  // Distance = 0.5 a t^2 discretised: sum of 0.008 k * 0.01 for k = 1..10 = 0.0044 m.
  EXPECT_NEAR(sim.groundTruth().x, 0.0044, 1e-9);
  for (int k = 0; k < 60; ++k) sim.step();  // the command times out after 0.5 s
  EXPECT_LT(sim.trueLinearVelocity(), 0.4);
  for (int k = 0; k < 100; ++k) sim.step();
  EXPECT_EQ(sim.trueLinearVelocity(), 0.0);
}

TEST(DiffDrive, CollisionStopsAndIsCountedOnce) {
  Simulator sim;
  initOrDie(&sim, wallWorld(2.0), exactConfig());
  for (int k = 0; k < 800; ++k) {
    if (k % 10 == 0) {
      ASSERT_TRUE(sim.setCommand(0.6, 0.0).ok());
    }
    sim.step();
  }
  EXPECT_EQ(sim.collisions(), 1);
  EXPECT_LT(sim.groundTruth().x, 2.0 - 0.3 + 1e-9);  // footprint radius 0.3 m
  EXPECT_GT(sim.groundTruth().x, 2.0 - 0.3 - 0.02);
  // Backing off and hitting again counts a second collision.
  for (int k = 0; k < 200; ++k) {
    if (k % 10 == 0) {
      ASSERT_TRUE(sim.setCommand(-0.5, 0.0).ok());
    }
    sim.step();
  }
  for (int k = 0; k < 400; ++k) {
    if (k % 10 == 0) {
      ASSERT_TRUE(sim.setCommand(0.6, 0.0).ok());
    }
    sim.step();
  }
  EXPECT_EQ(sim.collisions(), 2);
  EXPECT_EQ(sim.staticCollisions(), 2);  // both with the wall
  EXPECT_EQ(sim.personCollisions(), 0);
}

TEST(DiffDrive, BadCommandsAreRefused) {
  Simulator sim;
  initOrDie(&sim, wallWorld(4.5), exactConfig());
  ASSERT_TRUE(sim.setCommand(0.5, 0.0).ok());
  EXPECT_EQ(sim.setCommand(std::nan(""), 0.0).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(sim.setCommand(0.0, INFINITY).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(sim.setCommand(1e6, 0.0).code(), StatusCode::kInvalidArgument);
  for (int k = 0; k < 30; ++k) sim.step();
  EXPECT_NEAR(sim.trueLinearVelocity(), 0.24, 1e-9);  // the last good command stands (0.8 m/s^2)
  EXPECT_TRUE(sim.teleport(Pose2D(3.0, 0.0, 0.0)).ok());   // 1.5 m from the wall at x = 4.5
  EXPECT_FALSE(sim.teleport(Pose2D(4.4, 0.0, 0.0)).ok());  // footprint overlaps the wall
  EXPECT_FALSE(sim.teleport(Pose2D(50.0, 0.0, 0.0)).ok());  // outside the world
  EXPECT_FALSE(sim.teleport(Pose2D(NAN, 0.0, 0.0)).ok());
}

TEST(Simulator, SameSeedSameOutputs) {
  SimulatorConfig c;  // with noise
  std::vector<float> ranges[3];
  std::vector<uint16_t> depth[3];
  double x[3];
  for (int r = 0; r < 3; ++r) {
    c.seed = r < 2 ? 5 : 6;
    Simulator sim;
    initOrDie(&sim, wallWorld(3.0), c);
    for (int k = 0; k < 150; ++k) {
      ASSERT_TRUE(sim.setCommand(0.3, 0.2).ok());
      sim.step();
    }
    LaserScanData scan;
    RgbdImage img;
    sim.scan(&scan);
    sim.renderCamera(&img);
    ranges[r] = scan.ranges;
    depth[r] = img.depth_mm;
    x[r] = sim.odometry().x;
  }
  EXPECT_EQ(ranges[0], ranges[1]);
  EXPECT_EQ(depth[0], depth[1]);
  EXPECT_EQ(x[0], x[1]);
  EXPECT_NE(ranges[0], ranges[2]);
  EXPECT_NE(depth[0], depth[2]);
  EXPECT_NE(x[0], x[2]);
}

TEST(Simulator, SensorRatesAndSessions) {
  Simulator sim;
  initOrDie(&sim, wallWorld(3.0), exactConfig());
  int scans = 0, frames = 0;
  for (int k = 0; k < 300; ++k) {  // 3 s
    const StepEvents e = sim.step();
    scans += e.scan;
    frames += e.camera;
  }
  EXPECT_EQ(scans, 30);   // 10 Hz
  EXPECT_EQ(frames, 45);  // 15 Hz
  for (int k = 0; k < 100; ++k) {
    sim.setCommand(0.5, 0.0);
    sim.step();
  }
  EXPECT_GT(sim.odometry().x, 0.1);
  const double before = sim.exposure();
  sim.resetOdometry();
  EXPECT_EQ(sim.odometry().x, 0.0);
  EXPECT_EQ(sim.session(), 1);
  EXPECT_GT(sim.groundTruth().x, 0.1);  // the robot itself did not move
  EXPECT_NE(sim.exposure(), before);
}

TEST(RouteFollower, DrivesThroughThePoses) {
  Simulator sim;
  initOrDie(&sim, wallWorld(4.8), exactConfig());
  RouteConfig rc;
  RouteFollower route({Pose2D(2.0, 0.0, 0.0), Pose2D(2.0, 2.5, M_PI / 2), Pose2D(-2.0, 2.5, M_PI)}, rc);
  double v = 0.0, w = 0.0;
  int k = 0;
  for (; k < 10000 && route.command(sim.groundTruth(), &v, &w); ++k) {
    ASSERT_TRUE(sim.setCommand(v, w).ok());
    sim.step();
  }
  EXPECT_TRUE(route.done());
  EXPECT_LT((sim.groundTruth().translation() - Eigen::Vector2d(-2.0, 2.5)).norm(), rc.reach_radius);
  EXPECT_LT(std::abs(normalizeAngle(sim.groundTruth().theta - M_PI)), 0.06);
  EXPECT_EQ(sim.collisions(), 0);
}

}  // namespace
}  // namespace sim
}  // namespace core
}  // namespace splam_mm
