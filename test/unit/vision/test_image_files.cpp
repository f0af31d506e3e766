#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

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

TEST(ImageFiles, NaturalOrderComparesDigitRunsAsNumbers) {
  EXPECT_TRUE(naturalLess("2.jpg", "10.jpg"));
  EXPECT_FALSE(naturalLess("10.jpg", "2.jpg"));
  EXPECT_TRUE(naturalLess("img9_b.png", "img10_a.png"));   // the number decides before the rest
  EXPECT_TRUE(naturalLess("img10_a.png", "img10_b.png"));  // same number: the rest decides
  EXPECT_TRUE(naturalLess("a.jpg", "b.jpg"));              // no digits: plain order
  EXPECT_FALSE(naturalLess("b.jpg", "a.jpg"));
  EXPECT_TRUE(naturalLess("abc.jpg", "abcd.jpg"));
  EXPECT_TRUE(naturalLess("9.jpg", "a.jpg"));              // '9' < 'a' as characters
  EXPECT_TRUE(naturalLess("x2", "x2y"));                   // a prefix comes first
  EXPECT_TRUE(naturalLess("99999999999999999999.png", "100000000000000000000.png"));  // > 64 bits
  // Leading zeros: 007 is 7, after 6 and before 8; "007" and "7" tie as numbers, the string decides.
  EXPECT_TRUE(naturalLess("006.jpg", "7.jpg"));
  EXPECT_TRUE(naturalLess("007.jpg", "8.jpg"));
  EXPECT_TRUE(naturalLess("007.jpg", "7.jpg"));
  EXPECT_FALSE(naturalLess("7.jpg", "007.jpg"));
  EXPECT_FALSE(naturalLess("7.jpg", "7.jpg"));  // irreflexive
  std::vector<std::string> v{"10.jpg", "img2.png", "1.jpg", "001.jpg", "b.jpg", "2.jpg", "img10.png", "a.jpg"};
  std::sort(v.begin(), v.end(), naturalLess);
  const std::vector<std::string> want{"001.jpg", "1.jpg", "2.jpg", "10.jpg", "a.jpg", "b.jpg", "img2.png",
                                      "img10.png"};
  EXPECT_EQ(v, want);
}

TEST(ImageFiles, ListsNumberedFilesInNumericOrder) {
  char tmpl[] = "/tmp/splam_image_files_XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl;
  for (int i = 12; i >= 1; --i) {  // created out of order: the order must come from the names
    std::ofstream(dir + "/" + std::to_string(i) + ".jpg") << "x";
  }
  std::ofstream(dir + "/notes.txt") << "not an image";
  std::vector<std::string> paths;
  ASSERT_TRUE(listImageFiles(dir, &paths).ok());
  ASSERT_EQ(paths.size(), 12u);
  for (int i = 1; i <= 12; ++i) EXPECT_EQ(fileName(paths[i - 1]), std::to_string(i) + ".jpg");
  for (const auto& p : paths) std::remove(p.c_str());
  std::remove((dir + "/notes.txt").c_str());
  rmdir(tmpl);
}
