#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "splam_mm/core/vision/features.h"
#include "vision_test_util.h"

using namespace splam_mm::core;
using vision_test::Frame;

namespace {

bool hasWarning(const FeatureResult& r, const std::string& part) {
  for (const auto& w : r.warnings) {
    if (w.find(part) != std::string::npos) return true;
  }
  return false;
}

ImageU8 uniform(int w, int h, int channels, uint8_t value) {
  ImageU8 im;
  im.width = w;
  im.height = h;
  im.channels = channels;
  im.data.assign(static_cast<size_t>(w) * h * channels, value);
  return im;
}

}  // namespace

TEST(Features, RealFrameGivesAtMostMaxFeaturesWith3DPointsFromDepth) {
  if (!SPLAM_HAVE_SIFT) GTEST_SKIP() << "the figures are SIFT's; this build has no SIFT";
  const Frame f = vision_test::loadRtabmapFrame("17");
  ASSERT_TRUE(f.ok);
  FeatureConfig sift;
  sift.detector = DetectorType::kSift;
  FeatureExtractor fx(sift);
  FeatureResult r;
  ASSERT_TRUE(fx.extract(f.image, &f.depth, &f.camera, &r).ok());
  EXPECT_GT(r.words.size(), 300u);
  EXPECT_LE(r.words.size(), 400u);
  EXPECT_GT(r.with_point, 200);
  // P = local_transform * [(x-cx)d/fx, (y-cy)d/fy, d] with d at the keypoint's pixel.
  int checked = 0;
  for (const auto& w : r.words) {
    EXPECT_EQ(w.descriptor.size(), 128u);
    EXPECT_EQ(w.word_id, -1);
    if (!w.has_point) continue;
    const int u = static_cast<int>(std::lround(w.keypoint.x));
    const int v = static_cast<int>(std::lround(w.keypoint.y));
    const float d = f.depth.meters[static_cast<size_t>(v) * f.depth.width + u];
    if (!(d > 0.f)) continue;  // taken from a neighbouring pixel
    const Eigen::Vector3d pc((w.keypoint.x - 319.5) * d / 525.0, (w.keypoint.y - 239.5) * d / 525.0,
                             d);
    const Eigen::Vector3d expected = f.camera.local_transform * pc;
    EXPECT_LT((expected - w.point.cast<double>()).norm(), 1e-4);
    // The camera looks forward (x of the base frame) from 0.43 m above the floor.
    EXPECT_NEAR(w.point.x(), d * 0.998, 0.05 * d + 0.05);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(Features, MaxWidthDetectsOnTheDownscaledImageInFullResolutionPixels) {
  const Frame f = vision_test::loadRtabmapFrame("17");
  ASSERT_TRUE(f.ok);
  ASSERT_EQ(f.image.width, 640);
  // Grey input (so both paths see the same pixels); reference: halved by hand (2x2 box average,
  // what area averaging does at exactly 1/2), detected at full size.
  ImageU8 grey;
  grey.width = 640;
  grey.height = 480;
  grey.channels = 1;
  grey.data.resize(640 * 480);
  for (size_t i = 0; i < grey.data.size(); ++i) {
    const uint8_t* p = &f.image.data[i * f.image.channels];
    grey.data[i] = f.image.channels == 1 ? p[0] : static_cast<uint8_t>((p[0] + p[1] + p[2]) / 3);
  }
  ImageU8 half;
  half.width = 320;
  half.height = 240;
  half.channels = 1;
  half.data.resize(320 * 240);
  for (int v = 0; v < 240; ++v) {
    for (int u = 0; u < 320; ++u) {
      const size_t a = static_cast<size_t>(2 * v) * 640 + 2 * u;
      const int sum = grey.data[a] + grey.data[a + 1] + grey.data[a + 640] + grey.data[a + 641];
      half.data[static_cast<size_t>(v) * 320 + u] = static_cast<uint8_t>((sum + 2) / 4);
    }
  }
  FeatureConfig full_cfg;
  full_cfg.max_width = 0;
  FeatureExtractor on_half(full_cfg);
  FeatureResult ref;
  ASSERT_TRUE(on_half.extract(half, nullptr, nullptr, &ref).ok());
  FeatureConfig cfg;
  cfg.max_width = 320;
  FeatureExtractor fx(cfg);
  FeatureResult r;
  ASSERT_TRUE(fx.extract(grey, &f.depth, &f.camera, &r).ok());
  ASSERT_GT(r.words.size(), 100u);
  EXPECT_EQ(r.words.size(), ref.words.size());
  // The same keypoints, at x_full = 2 (x_half + 0.5) - 0.5; most match (grey rounding may differ).
  int same = 0;
  for (const auto& w : r.words) {
    for (const auto& q : ref.words) {
      if (std::abs(w.keypoint.x - (2.f * q.keypoint.x + 0.5f)) < 0.01f &&
          std::abs(w.keypoint.y - (2.f * q.keypoint.y + 0.5f)) < 0.01f) {
        ++same;
        break;
      }
    }
  }
  EXPECT_GT(same, static_cast<int>(0.8 * r.words.size())) << same << " of " << r.words.size();
  // 3D points from the full-resolution depth at the mapped pixel.
  int checked = 0;
  for (const auto& w : r.words) {
    const int u = static_cast<int>(std::lround(w.keypoint.x)), v = static_cast<int>(std::lround(w.keypoint.y));
    const float d = f.depth.meters[static_cast<size_t>(v) * 640 + u];
    if (!w.has_point || !(d > 0.f)) continue;
    const Eigen::Vector3d pc((w.keypoint.x - 319.5) * d / 525.0, (w.keypoint.y - 239.5) * d / 525.0, d);
    EXPECT_LT((f.camera.local_transform * pc - w.point.cast<double>()).norm(), 1e-4);
    ++checked;
  }
  EXPECT_GT(checked, 50);
  FeatureConfig bad;
  bad.max_width = 8;
  EXPECT_FALSE(bad.validate().ok());
}

TEST(Features, UniformImageHasNoWordsAndAWarning) {
  FeatureExtractor fx;
  FeatureResult r;
  ASSERT_TRUE(fx.extract(uniform(320, 240, 3, 128), nullptr, nullptr, &r).ok());
  EXPECT_TRUE(r.words.empty());
  EXPECT_TRUE(hasWarning(r, "no features"));
  ASSERT_TRUE(fx.extract(ImageU8(), nullptr, nullptr, &r).ok());
  EXPECT_TRUE(r.words.empty());
  EXPECT_FALSE(r.warnings.empty());
}

TEST(Features, MismatchedDepthOrMissingIntrinsicsGiveNoWords) {
  const Frame f = vision_test::loadRtabmapFrame("17");
  ASSERT_TRUE(f.ok);
  FeatureExtractor fx;
  FeatureResult r;
  const Frame small = vision_test::cropFrame(f, 0, 0, 320, 240);
  ASSERT_TRUE(fx.extract(f.image, &small.depth, &f.camera, &r).ok());
  EXPECT_TRUE(r.words.empty());
  EXPECT_TRUE(hasWarning(r, "differs from image size"));
  CameraModel none;
  ASSERT_TRUE(fx.extract(f.image, &f.depth, &none, &r).ok());
  EXPECT_TRUE(r.words.empty());
  EXPECT_TRUE(hasWarning(r, "intrinsics"));
  ASSERT_TRUE(fx.extract(f.image, &f.depth, nullptr, &r).ok());
  EXPECT_TRUE(r.words.empty());
}

TEST(Features, ZeroOrNaNDepthKeepsWordsWithoutPoints) {
  const Frame f = vision_test::loadRtabmapFrame("17");
  ASSERT_TRUE(f.ok);
  FeatureExtractor fx;
  for (float bad : {0.f, std::numeric_limits<float>::quiet_NaN(), -1.f}) {
    DepthImage d = f.depth;
    std::fill(d.meters.begin(), d.meters.end(), bad);
    FeatureResult r;
    ASSERT_TRUE(fx.extract(f.image, &d, &f.camera, &r).ok());
    EXPECT_GT(r.words.size(), 300u);
    EXPECT_EQ(r.with_point, 0);
    for (const auto& w : r.words) EXPECT_FALSE(w.has_point);
    EXPECT_TRUE(hasWarning(r, "no valid depth"));
  }
}

TEST(Features, MaxDepthAndDepthMaskBoundThePoints) {
  const Frame f = vision_test::loadRtabmapFrame("17");
  ASSERT_TRUE(f.ok);
  FeatureConfig c;
  c.max_depth = 2.0;
  FeatureExtractor fx(c);
  FeatureResult r;
  ASSERT_TRUE(fx.extract(f.image, &f.depth, &f.camera, &r).ok());
  for (const auto& w : r.words) {
    if (!w.has_point) continue;
    // Depth is the z of the point in the camera optical frame.
    const Eigen::Vector3d pc = f.camera.local_transform.inverse() * w.point.cast<double>();
    EXPECT_LE(pc.z(), 2.0 + 1e-4);
  }
  c.mask_from_depth = true;
  FeatureExtractor masked(c);
  FeatureResult rm;
  ASSERT_TRUE(masked.extract(f.image, &f.depth, &f.camera, &rm).ok());
  ASSERT_FALSE(rm.words.empty());
  // Detected only where the depth is valid: (nearly) every word has its point.
  EXPECT_GT(rm.with_point, static_cast<int>(rm.words.size() * 9 / 10));
}

TEST(Features, EveryDetectorAndGreyOrColourInputs) {
  const Frame f = vision_test::loadTumFrame("1305031102.211214", false);
  ASSERT_TRUE(f.ok);
  ImageU8 grey;
  grey.width = f.image.width;
  grey.height = f.image.height;
  grey.channels = 1;
  for (size_t i = 0; i < f.image.data.size(); i += 3) grey.data.push_back(f.image.data[i + 1]);
  const std::pair<DetectorType, size_t> cases[] = {{DetectorType::kSift, 128},
                                                   {DetectorType::kOrb, 32},
                                                   {DetectorType::kGfttOrb, 32},
                                                   {DetectorType::kAkaze, 61}};
  for (const auto& c : cases) {
    if (c.first == DetectorType::kSift && !SPLAM_HAVE_SIFT) continue;  // ORB instead: the test below
    FeatureConfig config;
    config.detector = c.first;
    config.max_features = 150;
    FeatureExtractor fx(config);
    for (const ImageU8* im : {&f.image, static_cast<const ImageU8*>(&grey)}) {
      FeatureResult r;
      ASSERT_TRUE(fx.extract(*im, nullptr, nullptr, &r).ok());
      EXPECT_GT(r.words.size(), 50u) << detectorTypeName(c.first);
      EXPECT_LE(r.words.size(), 150u) << detectorTypeName(c.first);
      ASSERT_FALSE(r.words.empty());
      EXPECT_EQ(r.words[0].descriptor.size(), c.second) << detectorTypeName(c.first);
    }
  }
}

TEST(Features, CorruptEncodedDataGivesNoWords) {
  FeatureExtractor fx;
  SensorData data;
  data.rgb_jpeg = {0xFF, 0xD8, 0xFF, 0x00, 0x12, 0x34};  // a JPEG header cut short
  FeatureResult r;
  ASSERT_TRUE(fx.extract(data, &r).ok());
  EXPECT_TRUE(r.words.empty());
  EXPECT_TRUE(hasWarning(r, "could not be decoded"));
  ImageU8 im;
  EXPECT_EQ(decodeImage(data.rgb_jpeg, &im).code(), StatusCode::kCorrupt);
}

TEST(Features, SensorDataRoundTripThroughEncodedImages) {
  const Frame f = vision_test::loadRtabmapFrame("154");
  ASSERT_TRUE(f.ok);
  SensorData data;
  ASSERT_TRUE(
      readFileBytes(vision_test::dataDir() + "rtabmap_gtest_rgbd/rgb/154.jpg", &data.rgb_jpeg)
          .ok());
  ASSERT_TRUE(encodeDepthPngMm(f.depth, &data.depth_png).ok());
  data.camera = f.camera;
  FeatureExtractor fx;
  FeatureResult r;
  ASSERT_TRUE(fx.extract(data, &r).ok());
  EXPECT_GT(r.with_point, 200);
}

TEST(Features, ConfigParsingAndValidation) {
  DetectorType t;
  ASSERT_TRUE(parseDetectorType("gftt+orb", &t).ok());
  EXPECT_EQ(t, DetectorType::kGfttOrb);
  EXPECT_FALSE(parseDetectorType("SURF", &t).ok());
  FeatureConfig c;
  EXPECT_TRUE(c.validate().ok());
  for (auto bad : std::vector<std::function<void(FeatureConfig*)>>{
           [](FeatureConfig* x) { x->orb_fast_threshold = 0; },
           [](FeatureConfig* x) { x->orb_edge_threshold = -1; },
           [](FeatureConfig* x) { x->orb_patch_size = 1; },
           [](FeatureConfig* x) { x->orb_scale_factor = 1.0; },
           [](FeatureConfig* x) { x->orb_levels = 0; },
           [](FeatureConfig* x) { x->gftt_quality = 0.0; },
           [](FeatureConfig* x) { x->gftt_min_distance = -1.0; }}) {
    FeatureConfig b;
    bad(&b);
    EXPECT_FALSE(b.validate().ok());
  }
  c.max_features = 0;
  EXPECT_FALSE(c.validate().ok());
  FeatureExtractor fx(c);  // falls back to the defaults and says so
  FeatureResult r;
  ASSERT_TRUE(fx.extract(uniform(64, 64, 1, 0), nullptr, nullptr, &r).ok());
  EXPECT_TRUE(hasWarning(r, "invalid feature config"));
}

// SIFT needs OpenCV >= 4.4 or opencv_contrib's xfeatures2d (CMakeLists.txt sets SPLAM_HAVE_SIFT).
// Where the build has it, a SIFT request gives 128-byte float descriptors; where it has not, ORB's
// 32-byte binary ones with a warning. ORB is the default either way.
TEST(Features, SiftWhereTheBuildHasItElseOrbWithAWarning) {
  const bool have_sift = SPLAM_HAVE_SIFT;
  EXPECT_EQ(FeatureConfig().detector, DetectorType::kOrb);
  const Frame f = vision_test::loadTumFrame("1305031102.211214", false);
  ASSERT_TRUE(f.ok);
  FeatureConfig config;
  config.detector = DetectorType::kSift;
  config.max_features = 150;
  FeatureExtractor fx(config);
  FeatureResult r;
  ASSERT_TRUE(fx.extract(f.image, nullptr, nullptr, &r).ok());
  ASSERT_FALSE(r.words.empty());
  EXPECT_EQ(r.words[0].descriptor.size(), have_sift ? 128u : 32u);
  EXPECT_EQ(fx.descriptorKind(), have_sift ? DescriptorKind::kFloat : DescriptorKind::kBinary);
  EXPECT_EQ(hasWarning(r, "SIFT is not available"), !have_sift);
}

// The default ORB (15 px patch and border, FAST threshold 10) keeps keypoints on a small image
// where OpenCV's stock ORB (31 px patch and border, FAST 20) finds few: a 213x160 tile of a real
// frame, the size of splam_make_lcd_sequence's places.
TEST(Features, DefaultOrbFindsKeypointsOnSmallImagesWhereStockOrbFindsFew) {
  const Frame f = vision_test::loadRtabmapFrame("17");
  ASSERT_TRUE(f.ok);
  const Frame tile = vision_test::cropFrame(f, 213, 160, 213, 160);
  FeatureConfig stock;
  stock.orb_fast_threshold = 20;
  stock.orb_edge_threshold = 31;
  stock.orb_patch_size = 31;
  FeatureExtractor ours{FeatureConfig()}, theirs(stock);
  FeatureResult a, b;
  ASSERT_TRUE(ours.extract(tile.image, nullptr, nullptr, &a).ok());
  ASSERT_TRUE(theirs.extract(tile.image, nullptr, nullptr, &b).ok());
  EXPECT_GE(a.words.size(), 2 * b.words.size() + 20) << a.words.size() << " vs " << b.words.size();
  // The 15 px border: keypoints come within 31 px of the edges, none within 15 - 1 px.
  int near_edge = 0;
  for (const auto& w : a.words) {
    const double m = std::min({w.keypoint.x, w.keypoint.y, tile.image.width - 1 - w.keypoint.x,
                               tile.image.height - 1 - w.keypoint.y});
    EXPECT_GE(m, 14.0);
    near_edge += m < 31.0;
  }
  EXPECT_GT(near_edge, 0);
}

// Upright descriptors (the default) ignore the keypoint's orientation: the same keypoints with
// their own orientations give other descriptors; upright ones are described at angle 0.
TEST(Features, UprightDescriptorsAreTakenAtAngleZero) {
  const Frame f = vision_test::loadRtabmapFrame("17");
  ASSERT_TRUE(f.ok);
  FeatureConfig oriented;
  oriented.upright = false;
  FeatureExtractor up{FeatureConfig()}, rot(oriented);
  FeatureResult a, b;
  ASSERT_TRUE(up.extract(f.image, nullptr, nullptr, &a).ok());
  ASSERT_TRUE(rot.extract(f.image, nullptr, nullptr, &b).ok());
  ASSERT_EQ(a.words.size(), b.words.size());  // same detector, same keypoints
  int differ = 0, tilted = 0;
  for (size_t i = 0; i < a.words.size(); ++i) {
    ASSERT_FLOAT_EQ(a.words[i].keypoint.x, b.words[i].keypoint.x);
    EXPECT_EQ(a.words[i].keypoint.angle, 0.f);
    const float angle = b.words[i].keypoint.angle;
    if (std::min(angle, 360.f - angle) < 10.f) continue;  // nearly upright anyway
    ++tilted;
    differ += a.words[i].descriptor != b.words[i].descriptor;
  }
  EXPECT_GT(tilted, 50);
  EXPECT_GT(differ, tilted * 9 / 10);
}
