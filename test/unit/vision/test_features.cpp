#include <gtest/gtest.h>

#include <cmath>
#include <limits>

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
  FeatureExtractor fx;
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
  c.max_features = 0;
  EXPECT_FALSE(c.validate().ok());
  FeatureExtractor fx(c);  // falls back to the defaults and says so
  FeatureResult r;
  ASSERT_TRUE(fx.extract(uniform(64, 64, 1, 0), nullptr, nullptr, &r).ok());
  EXPECT_TRUE(hasWarning(r, "invalid feature config"));
}

// SIFT needs OpenCV >= 4.4 or opencv_contrib's xfeatures2d (CMakeLists.txt sets SPLAM_HAVE_SIFT).
// Where the build has it, it is the default and gives 128-byte float descriptors; where it has
// not, ORB is the default and a SIFT request gives ORB's 32-byte binary ones with a warning.
TEST(Features, SiftWhereTheBuildHasItElseOrbWithAWarning) {
  const bool have_sift = SPLAM_HAVE_SIFT;
  EXPECT_EQ(FeatureConfig().detector, have_sift ? DetectorType::kSift : DetectorType::kOrb);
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
