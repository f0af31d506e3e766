#include <gtest/gtest.h>

#include "splam_mm/core/vision/image_files.h"
#include "vision_test_util.h"

using namespace splam_mm::core;

TEST(ImageFiles, ListsImagesSortedByName) {
  std::vector<std::string> paths;
  ASSERT_TRUE(listImageFiles(vision_test::dataDir() + "tum_fr1xyz/rgb", &paths).ok());
  ASSERT_EQ(paths.size(), 3u);
  EXPECT_EQ(fileName(paths[0]), "1305031102.211214.png");
  EXPECT_EQ(fileStem(paths[2]), "1305031102.411258");
  // Calibration YAML files are not images.
  ASSERT_TRUE(listImageFiles(vision_test::dataDir() + "rtabmap_gtest_rgbd/calib", &paths).ok());
  EXPECT_TRUE(paths.empty());
  EXPECT_FALSE(listImageFiles(vision_test::dataDir() + "no_such_folder", &paths).ok());
  EXPECT_TRUE(hasImageExtension("a/B.JPG"));
  EXPECT_TRUE(hasImageExtension("x.bmp"));
  EXPECT_FALSE(hasImageExtension("x.yaml"));
}

TEST(ImageFiles, IntrinsicsFromTextOrCalibrationFile) {
  CameraModel c;
  ASSERT_TRUE(parseIntrinsics("517.3,516.5,318.6,255.3", &c).ok());
  EXPECT_DOUBLE_EQ(c.fx, 517.3);
  EXPECT_DOUBLE_EQ(c.cy, 255.3);
  // rtabmap calibration: camera_matrix as rows/cols/data with fx = fy = 525, cx 319.5, cy 239.5.
  ASSERT_TRUE(
      parseIntrinsics(vision_test::dataDir() + "rtabmap_gtest_rgbd/calib/17.yaml", &c).ok());
  EXPECT_DOUBLE_EQ(c.fx, 525.0);
  EXPECT_DOUBLE_EQ(c.fy, 525.0);
  EXPECT_DOUBLE_EQ(c.cx, 319.5);
  EXPECT_DOUBLE_EQ(c.cy, 239.5);
  EXPECT_FALSE(parseIntrinsics("1,2,3", &c).ok());
  EXPECT_FALSE(parseIntrinsics("0,0,3,4", &c).ok());
  EXPECT_FALSE(parseIntrinsics(vision_test::dataDir() + "missing.yaml", &c).ok());
}

TEST(ImageFiles, LimitImageSizeKeepsTheAspect) {
  ImageU8 im;
  im.width = 400;
  im.height = 100;
  im.channels = 3;
  im.data.assign(400 * 100 * 3, 7);
  limitImageSize(&im, 200);
  EXPECT_EQ(im.width, 200);
  EXPECT_EQ(im.height, 50);
  EXPECT_TRUE(im.isConsistent());
  EXPECT_EQ(im.data[0], 7);
  limitImageSize(&im, 0);  // no limit
  EXPECT_EQ(im.width, 200);
}
