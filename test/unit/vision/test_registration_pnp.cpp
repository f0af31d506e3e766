// registerWordsPnp on real RGB-D frames (../shared/data/rgbd_frames): a crop of a frame registers
// at the identity, a known camera motion applied to a frame's 3D points is recovered despite
// outliers, the two PnP directions agree on two real views of one room, and unrelated
// frames are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "splam_mm/core/vision/features.h"
#include "splam_mm/core/vision/registration.h"
#include "splam_mm/core/vision/vocabulary.h"
#include "vision_test_util.h"

using namespace splam_mm::core;
using vision_test::Frame;

namespace {

/** SIFT: these tests' figures are SIFT's (repeatable words; ORB, the default, is not yet). */
FeatureConfig siftConfig() {
  FeatureConfig c;
  c.detector = DetectorType::kSift;
  return c;
}

std::vector<VisualWord> wordsOf(FeatureExtractor* fx, Vocabulary* voc, NodeId id, const Frame& f) {
  FeatureResult r;
  EXPECT_TRUE(fx->extract(f.image, f.depth.empty() ? nullptr : &f.depth, &f.camera, &r).ok());
  EXPECT_TRUE(voc->addNewNode(id, &r.words).ok());
  return r.words;
}

RegistrationConfig pnpConfig() {
  RegistrationConfig c;
  c.estimation = EstimationType::kPnp;
  return c;
}

double angleOf(const Rigid3& t) { return Eigen::AngleAxisd(t.rotation()).angle(); }

}  // namespace

TEST(RegistrationPnp, CropOfARealFrameRegistersAtIdentity) {
  const Frame f17 = vision_test::loadRtabmapFrame("17");
  ASSERT_TRUE(f17.ok) << "missing " << vision_test::dataDir();
  const Frame crop = vision_test::cropFrame(f17, 48, 36, 520, 400);
  FeatureExtractor fx(siftConfig());
  VocabularyConfig vc;
  vc.kind = fx.descriptorKind();
  Vocabulary voc(vc);
  const auto a = wordsOf(&fx, &voc, 1, f17);
  auto b = wordsOf(&fx, &voc, 2, crop);
  for (VisualWord& w : b) w.has_point = false;  // the query needs no depth at all
  RegistrationResult r;
  ASSERT_TRUE(registerWords(a, b, nullptr, &crop.camera, pnpConfig(), &r).ok());
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_GE(r.inliers, 50);
  EXPECT_LT(r.rms_error, pnpConfig().pnp_reprojection_error);
  EXPECT_LT(r.transform.translation().norm(), 0.02);
  EXPECT_LT(angleOf(r.transform), 0.01);
  RegistrationResult r3;  // 3D-3D needs points in both: none
  ASSERT_TRUE(registerWords3d(a, b, RegistrationConfig(), &r3).ok());
  EXPECT_FALSE(r3.accepted);
}

TEST(RegistrationPnp, KnownCameraMotionIsRecoveredDespiteOutliers) {
  const Frame f17 = vision_test::loadRtabmapFrame("17");
  ASSERT_TRUE(f17.ok);
  FeatureExtractor fx(siftConfig());
  VocabularyConfig vc;
  vc.kind = fx.descriptorKind();
  Vocabulary voc(vc);
  const auto a = wordsOf(&fx, &voc, 1, f17);
  // b: a's 3D points seen by the same camera from base pose T (p_a = T * p_b), projected with the
  // intrinsics; every fourth keypoint moved at random (outliers).
  const Rigid3 truth = Rigid3::fromRpy(0.4, -0.2, 0.0, 0.0, 0.0, 0.15);
  const CameraModel& cam = f17.camera;
  const Rigid3 to_camera = (truth * cam.local_transform).inverse();
  std::vector<VisualWord> b = a;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  int projected = 0;
  for (size_t i = 0; i < b.size(); ++i) {
    b[i].has_point = false;
    const Eigen::Vector3d c = to_camera * a[i].point.cast<double>();
    if (!a[i].has_point || c.z() < 0.1) continue;
    b[i].keypoint.x = static_cast<float>(cam.fx * c.x() / c.z() + cam.cx);
    b[i].keypoint.y = static_cast<float>(cam.fy * c.y() / c.z() + cam.cy);
    if (i % 4 == 0) {
      b[i].keypoint.x = u(rng) * cam.width;
      b[i].keypoint.y = u(rng) * cam.height;
    }
    ++projected;
  }
  ASSERT_GT(projected, 100);
  RegistrationResult r, again;
  ASSERT_TRUE(registerWordsPnp(a, b, cam, pnpConfig(), &r).ok());
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_LT((r.transform.translation() - truth.translation()).norm(), 0.01);
  EXPECT_LT(angleOf(truth.inverse() * r.transform), 0.2 * M_PI / 180.0);
  EXPECT_GT(r.inliers, r.correspondences / 2);
  EXPECT_LT(r.inliers, r.correspondences * 9 / 10);  // the moved quarter is out
  ASSERT_TRUE(registerWordsPnp(a, b, cam, pnpConfig(), &again).ok());  // deterministic
  EXPECT_EQ(again.inliers, r.inliers);
  EXPECT_TRUE(again.transform.matrix().isApprox(r.transform.matrix()));
  for (int i = 0; i < 6; ++i) EXPECT_GT(r.covariance(i, i), 0.0);
  EXPECT_TRUE((r.covariance * r.information).isIdentity(1e-6));
}

TEST(RegistrationPnp, BothDirectionsAgreeOnTwoRealViewsOfARoom) {
  const Frame f17 = vision_test::loadRtabmapFrame("17");
  const Frame f154 = vision_test::loadRtabmapFrame("154");
  ASSERT_TRUE(f17.ok && f154.ok);
  // SIFT's figures (docs/evaluation.md): with ORB, the default since 2026-12-21, the two
  // directions disagree by more in some runs (its approximate word index is not repeatable).
  if (!SPLAM_HAVE_SIFT) GTEST_SKIP() << "SIFT's figures; this build has no SIFT";
  FeatureExtractor fx(siftConfig());
  VocabularyConfig vc;
  vc.kind = fx.descriptorKind();
  Vocabulary voc(vc);
  const auto a = wordsOf(&fx, &voc, 1, f17);
  const auto b = wordsOf(&fx, &voc, 2, f154);
  // No ground truth for these two frames: the two PnP directions use disjoint data (a's depth
  // with b's pixels, b's depth with a's pixels), 3D-3D uses both depths.
  RegistrationResult fw, bw, d3;
  ASSERT_TRUE(registerWordsPnp(a, b, f154.camera, pnpConfig(), &fw).ok());
  ASSERT_TRUE(registerWordsPnp(b, a, f17.camera, pnpConfig(), &bw).ok());
  ASSERT_TRUE(registerWords3d(a, b, RegistrationConfig(), &d3).ok());
  ASSERT_TRUE(fw.accepted && bw.accepted && d3.accepted) << fw.reason << " / " << bw.reason;
  EXPECT_GE(fw.inliers, 20);
  EXPECT_GE(bw.inliers, 20);
  const Rigid3 loop = fw.transform * bw.transform;
  const Rigid3 diff = d3.transform.inverse() * fw.transform;
  std::printf("pnp %d / %d inliers; forward x backward: %.3f m %.2f deg; forward vs 3d3d: %.3f m %.2f deg\n",
              fw.inliers, bw.inliers, loop.translation().norm(), angleOf(loop) * 180 / M_PI,
              diff.translation().norm(), angleOf(diff) * 180 / M_PI);
  EXPECT_LT(loop.translation().norm(), 0.15);
  EXPECT_LT(angleOf(loop), 2.0 * M_PI / 180.0);
  // registerWords keeps the direction with more inliers.
  RegistrationResult best;
  ASSERT_TRUE(registerWords(a, b, &f17.camera, &f154.camera, pnpConfig(), &best).ok());
  EXPECT_EQ(best.inliers, std::max(fw.inliers, bw.inliers));
}

TEST(RegistrationPnp, UnrelatedRealFramesAreRefused) {
  const Frame f17 = vision_test::loadRtabmapFrame("17");
  const Frame f154 = vision_test::loadRtabmapFrame("154");
  const Frame tum = vision_test::loadTumFrame("1305031102.211214", true);
  ASSERT_TRUE(f17.ok && f154.ok && tum.ok);
  for (const Frame* f : {&f17, &f154}) {
    FeatureExtractor fx(siftConfig());
    VocabularyConfig vc;
    vc.kind = fx.descriptorKind();
    Vocabulary voc(vc);
    const auto a = wordsOf(&fx, &voc, 1, *f);
    const auto b = wordsOf(&fx, &voc, 2, tum);
    RegistrationResult ab, ba;
    ASSERT_TRUE(registerWords(a, b, &f->camera, &tum.camera, pnpConfig(), &ab).ok());
    ASSERT_TRUE(registerWords(b, a, &tum.camera, &f->camera, pnpConfig(), &ba).ok());
    EXPECT_FALSE(ab.accepted) << ab.inliers << " inliers";
    EXPECT_FALSE(ba.accepted) << ba.inliers << " inliers";
    EXPECT_FALSE(ab.reason.empty());
  }
}

TEST(RegistrationPnp, BadInputIsAnErrorOrARefusal) {
  std::vector<VisualWord> a(4), b(4);
  for (int i = 0; i < 4; ++i) {
    a[i].word_id = b[i].word_id = i;
    a[i].has_point = true;
    a[i].point = Eigen::Vector3f(i, i * i, 2.f);
  }
  CameraModel cam;  // invalid intrinsics: an error from registerWordsPnp, 3D-3D from registerWords
  RegistrationResult r;
  EXPECT_FALSE(registerWordsPnp(a, b, cam, pnpConfig(), &r).ok());
  ASSERT_TRUE(registerWords(a, b, &cam, &cam, pnpConfig(), &r).ok());
  EXPECT_FALSE(r.accepted);
  cam.fx = cam.fy = 500;
  cam.cx = 320;
  cam.cy = 240;
  cam.width = 640;
  cam.height = 480;
  ASSERT_TRUE(registerWordsPnp(a, b, cam, pnpConfig(), &r).ok());
  EXPECT_FALSE(r.accepted);  // 4 correspondences < 5
  EXPECT_EQ(r.correspondences, 4);
  RegistrationConfig bad = pnpConfig();
  bad.pnp_reprojection_error = 0.0;
  EXPECT_FALSE(registerWordsPnp(a, b, cam, bad, &r).ok());
  EstimationType t;
  EXPECT_TRUE(parseEstimationType("PnP", &t).ok());
  EXPECT_EQ(t, EstimationType::kPnp);
  EXPECT_FALSE(parseEstimationType("icp", &t).ok());
}
