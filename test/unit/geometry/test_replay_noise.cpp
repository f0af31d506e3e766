// splam_replay's odometry noise over a log's odometry stream (src/tools/replay_options.h).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "../../../src/tools/replay_options.h"
#include "splam_mm/core/geometry/trajectory.h"

namespace splam_mm {
namespace tools {
namespace {

using core::Pose2D;

TEST(OdometryStepRatio, FourEqualMessagesPerFrameHalveTheRandomPart) {
  // Frames 1 m apart along x, three messages between each pair: four 0.25 m noise steps per frame.
  std::vector<Pose2D> frames;
  std::vector<std::vector<Pose2D>> before;
  for (int k = 0; k < 5; ++k) {
    frames.emplace_back(1.0 * k, 0.0, 0.0);
    before.emplace_back();
    if (k > 0) for (int m = 1; m <= 3; ++m) before.back().emplace_back(k - 1 + 0.25 * m, 0.0, 0.0);
  }
  EXPECT_NEAR(odometryStepRatio(frames, before), 0.5, 1e-12);  // sqrt(4 * 0.25^2 / 1^2)
  EXPECT_DOUBLE_EQ(odometryStepRatio(frames, {}), 1.0);       // no messages: one step per frame
  EXPECT_DOUBLE_EQ(odometryStepRatio({Pose2D()}, {}), 1.0);
}

TEST(OdometryStepRatio, ScaledModelMatchesTheSpreadOfTheNoiseApplied) {
  // Irregular messages (0.1, 0.3, 0.6 m) between frames 1 m apart; the noise stepped per message.
  std::vector<Pose2D> frames{Pose2D()}, stream{Pose2D()};
  std::vector<std::vector<Pose2D>> before{{}};
  for (int k = 1; k <= 20; ++k) {
    before.push_back({Pose2D(k - 0.9, 0, 0), Pose2D(k - 0.6, 0, 0)});
    frames.emplace_back(k, 0.0, 0.0);
  }
  const double ratio = odometryStepRatio(frames, before);
  EXPECT_NEAR(ratio, std::sqrt(0.01 + 0.09 + 0.36), 1e-12);
  core::OdometryNoiseModel m;
  m.distance_scale_error = 0.0;
  m.heading_drift_per_meter = 0.0;
  m.rotation_sigma_per_meter = 0.0;
  core::EngineConfig cfg;
  setOdometryModel(m, 1, &cfg, ratio);
  double sq = 0.0;
  int n = 0;
  for (uint32_t seed = 1; seed <= 400; ++seed) {
    core::OdometryNoise noise(m, seed);
    Pose2D last = noisyFrameOdometry(&noise, before[0], frames[0], false);
    for (size_t k = 1; k < frames.size(); ++k) {
      const Pose2D now = noisyFrameOdometry(&noise, before[k], frames[k], false);  // as splam_replay
      const Pose2D step = last.inverse() * now;  // true step: (1, 0, 0); no rotation noise
      sq += (step.x - 1.0) * (step.x - 1.0) + step.y * step.y;
      ++n;
      last = now;
    }
  }
  const double sigma_per_axis = std::sqrt(sq / (2.0 * n));
  EXPECT_NEAR(sigma_per_axis, cfg.odometry_linear_sigma_per_m * 1.0, 0.05 * cfg.odometry_linear_sigma_per_m);
  EXPECT_LT(cfg.odometry_linear_sigma_per_m, 0.75 * m.translation_sigma_ratio);
}

TEST(NoisyFrameOdometry, PerScanIgnoresTheMessagesBetweenFrames) {
  const core::OdometryNoiseModel m;
  const std::vector<Pose2D> before{Pose2D(0.3, 0, 0), Pose2D(0.6, 0.1, 0.1)};
  core::OdometryNoise a(m, 7), b(m, 7), one(m, 7);
  noisyFrameOdometry(&a, {}, Pose2D(), true);
  noisyFrameOdometry(&b, {}, Pose2D(), false);
  one.apply(Pose2D());
  const Pose2D per_scan = noisyFrameOdometry(&a, before, Pose2D(1, 0, 0), true);
  const Pose2D per_message = noisyFrameOdometry(&b, before, Pose2D(1, 0, 0), false);
  const Pose2D one_step = one.apply(Pose2D(1, 0, 0));  // one 1 m step, the messages ignored
  EXPECT_DOUBLE_EQ(per_scan.x, one_step.x);
  EXPECT_DOUBLE_EQ(per_scan.y, one_step.y);
  EXPECT_DOUBLE_EQ(per_scan.theta, one_step.theta);
  EXPECT_NE(per_message.x, one_step.x);  // three steps: other draws
}

}  // namespace
}  // namespace tools
}  // namespace splam_mm

namespace splam_mm {
namespace tools {
namespace {

TEST(ReplayOptions, GivenValuesAlwaysReachTheConfigWhichRefusesBadOnes) {
  ReplayOptions o;
  o.bag = "x.bag";
  core::EngineConfig unset;
  ASSERT_TRUE(replayEngineConfig(o, &unset).ok());
  EXPECT_DOUBLE_EQ(unset.acquisition_period, core::EngineConfig().acquisition_period);  // not given
  EXPECT_EQ(unset.neighbor_map_nodes, core::EngineConfig().neighbor_map_nodes);
  EXPECT_TRUE(unset.validate().ok());
  // Values that the -1 sentinels used to turn silently into defaults.
  const auto bad = [](ReplayOptions x) {
    core::EngineConfig c;
    return !replayEngineConfig(x, &c).ok() || !c.validate().ok();
  };
  ReplayOptions a = o; a.close_radius = -1.0; EXPECT_TRUE(bad(a));
  ReplayOptions b = o; b.period = std::nan(""); EXPECT_TRUE(bad(b));
  ReplayOptions c = o; c.icp_info_scale = std::nan(""); EXPECT_TRUE(bad(c));
  ReplayOptions d = o; d.toro_refine_rate = INFINITY; EXPECT_TRUE(bad(d));
  ReplayOptions e = o; e.toro_refine = 2000000000; EXPECT_TRUE(bad(e));
  ReplayOptions f = o; f.correlative_mode = -3; EXPECT_TRUE(bad(f));
  ReplayOptions g = o; g.toro_init = "foo"; EXPECT_TRUE(bad(g));
  ReplayOptions h = o; h.period = 0.0; h.neighbor_map_nodes = 0;  // valid values, also the zeros
  core::EngineConfig ch;
  ASSERT_TRUE(replayEngineConfig(h, &ch).ok());
  EXPECT_TRUE(ch.validate().ok());
  EXPECT_DOUBLE_EQ(ch.acquisition_period, 0.0);
  EXPECT_EQ(ch.neighbor_map_nodes, 0);
  EXPECT_THROW(parseSeed("-1"), std::invalid_argument);
  EXPECT_THROW(parseSeed("4294967296"), std::invalid_argument);
  EXPECT_THROW(parseSeed("3x"), std::invalid_argument);
  EXPECT_EQ(parseSeed("4294967295"), 4294967295u);
}

}  // namespace
}  // namespace tools
}  // namespace splam_mm
