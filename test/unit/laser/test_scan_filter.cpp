#include <gtest/gtest.h>

#include <cmath>

#include "laser/point_index.h"
#include "splam_mm/core/laser/icp2d.h"
#include "splam_mm/core/laser/scan_filter.h"

using namespace splam_mm::core;

namespace {

// A corridor 2 m wide seen from its middle: 361 beams over 180 deg, laser 0.1 m ahead of the base.
LaserScan2D corridorScan(int beams = 361) {
  LaserScan2D s;
  s.laser_pose = Pose2D(0.1, 0.0, 0.0);
  s.max_range = 29.5f;
  for (int i = 0; i < beams; ++i) {
    const double a = -M_PI / 2 + M_PI * i / (beams - 1);
    const double r = std::min(20.0, 1.0 / std::max(1e-3, std::abs(std::sin(a))));
    s.points.emplace_back(static_cast<float>(0.1 + r * std::cos(a)), static_cast<float>(r * std::sin(a)));
  }
  return s;
}

TEST(ScanFilter, ClampsTheDeclaredRangeToThePhysicalLimit) {
  EXPECT_FLOAT_EQ(clampLaserRange(4.f), 4.f);
  EXPECT_FLOAT_EQ(clampLaserRange(1e21f), kMaxLaserRange);
  EXPECT_FLOAT_EQ(clampLaserRange(NAN), kMaxLaserRange);
  EXPECT_FLOAT_EQ(clampLaserRange(INFINITY), kMaxLaserRange);
  EXPECT_FLOAT_EQ(clampLaserRange(0.f), kMaxLaserRange);
}

TEST(ScanFilter, DropsNonFiniteAndFarPointsAndCountsThem) {
  LaserScan2D in = corridorScan();
  in.max_range = 1e21f;  // declared by a faulty driver
  const size_t n = in.points.size();
  for (size_t i = 0; i < n; i += 2) in.points[i] = Eigen::Vector2f(1e20f, 3e19f);
  in.points.emplace_back(NAN, 0.f);
  LaserScan2D out;
  const ScanFilterCounts c = filterScan(in, 0, &out);
  EXPECT_FLOAT_EQ(out.max_range, kMaxLaserRange);
  EXPECT_EQ(c.non_finite, 1u);
  EXPECT_EQ(c.out_of_range, (n + 1) / 2);
  EXPECT_EQ(c.decimated, 0u);
  EXPECT_EQ(out.points.size(), n / 2);
  for (const auto& p : out.points) EXPECT_LE((p - Eigen::Vector2f(0.1f, 0.f)).norm(), 20.01f);
}

TEST(ScanFilter, RangeIsMeasuredFromTheLaserNotTheBase) {
  LaserScan2D in;
  in.laser_pose = Pose2D(1.0, 0.0, 0.0);
  in.max_range = 4.f;
  in.points = {Eigen::Vector2f(4.9f, 0.f), Eigen::Vector2f(5.1f, 0.f), Eigen::Vector2f(-2.9f, 0.f)};
  LaserScan2D out;
  const ScanFilterCounts c = filterScan(in, 0, &out);
  ASSERT_EQ(out.points.size(), 2u);  // 3.9 m and 3.9 m from the laser; 4.1 m is beyond
  EXPECT_EQ(c.out_of_range, 1u);
}

TEST(ScanFilter, DecimatesEvenlyToTheBudgetInBeamOrder) {
  LaserScan2D in;
  in.max_range = 10.f;
  for (int i = 0; i < 200000; ++i) in.points.emplace_back(1.f + 1e-5f * i, 0.f);
  LaserScan2D out;
  const ScanFilterCounts c = filterScan(in, 1000, &out);
  ASSERT_EQ(out.points.size(), 1000u);
  EXPECT_EQ(c.decimated, 199000u);
  for (size_t i = 0; i < out.points.size(); ++i) {
    EXPECT_FLOAT_EQ(out.points[i].x(), 1.f + 1e-5f * static_cast<float>(i * 200));  // every 200th
  }
}

TEST(PointIndex2D, OverflowingCoordinatesGiveNoNeighbourInsteadOfGarbage) {
  const std::vector<Eigen::Vector2f> pts = {Eigen::Vector2f(1e20f, 1e20f), Eigen::Vector2f(-1e20f, 2e20f)};
  const PointIndex2D index(pts);
  int idx = 12345;
  float d2 = 0.f;
  // Squared distances overflow to inf: no valid nearest point, never an index out of range.
  const bool found = index.nearest(Eigen::Vector2f(0.f, 0.f), &idx, &d2);
  if (found) {
    EXPECT_GE(idx, 0);
    EXPECT_LT(idx, 2);
    EXPECT_TRUE(std::isfinite(d2));
  }
  for (int i : index.knn(Eigen::Vector2f(0.f, 0.f), 2)) {
    EXPECT_GE(i, 0);
    EXPECT_LT(i, 2);
  }
  EXPECT_FALSE(index.nearest(Eigen::Vector2f(NAN, 0.f), &idx, &d2));
}

TEST(Icp2D, HugeFiniteCoordinatesAreAnErrorNotACrash) {
  const LaserScan2D ref = corridorScan();
  LaserScan2D bad = ref;
  for (size_t i = 0; i < bad.points.size(); i += 2) bad.points[i] = Eigen::Vector2f(1e20f, 1e20f);
  IcpResult r;
  EXPECT_EQ(Icp2D().align(ref, bad, Pose2D(), &r).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Icp2D().align(bad, ref, Pose2D(), &r).code(), StatusCode::kInvalidArgument);
  // Filtered first, as the engine does, the same scan registers.
  LaserScan2D filtered;
  bad.max_range = 1e21f;
  filterScan(bad, 0, &filtered);
  ASSERT_TRUE(Icp2D().align(ref, filtered, Pose2D(), &r).ok());
  EXPECT_TRUE(r.accepted) << r.reason;
  EXPECT_NEAR(r.transform.x, 0.0, 1e-3);
}

}  // namespace
