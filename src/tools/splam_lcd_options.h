// Command-line options of splam_lcd (see splam_lcd.cpp); header-only, included once.
#pragma once

#include <cstdio>
#include <map>
#include <string>

#include "splam_mm/core/vision/features.h"
#include "splam_mm/core/vision/registration.h"
#include "splam_mm/core/vision/vocabulary.h"

namespace splam_lcd {

namespace core = splam_mm::core;

/** The defaults of the detector, features, vocabulary and verification are the core's (the
 *  robot's, config/slam.yaml); the memory's are the paper's Table 1. */
struct Options {
  std::string image_dir, gt, depth_dir, intrinsics, verify = "auto",
      detector = core::detectorTypeName(core::FeatureConfig().detector);
  bool json = false, quiet = false;
  double depth_scale = 1000.0, time_limit = 0.2, threshold = 0.11, similarity = 0.3;
  int stm_size = 20, max_features = core::FeatureConfig().max_features,
      min_inliers = core::RegistrationConfig().min_inliers,
      epipolar_min_inliers = core::RegistrationConfig().epipolar_min_inliers;
  int max_retrieved = 2, max_size = 1280,
      mask_from_depth = core::FeatureConfig().mask_from_depth ? 1 : 0,
      background_rebuild = core::VocabularyConfig().background_rebuild ? 1 : 0;
  std::string float_index = core::floatIndexTypeName(core::VocabularyConfig().float_index),
              binary_index = core::binaryIndexTypeName(core::VocabularyConfig().binary_index);
};

const char* kUsage =
    "usage: splam_lcd IMAGE_DIR [--gt GT_IMAGE] [--json] [options]\n"
    "  --depth-dir DIR        registered depth images, matched by file stem (16-bit or float)\n"
    "  --depth-scale U        16-bit depth units per metre (default 1000; TUM: 5000)\n"
    "  --intrinsics SPEC      fx,fy,cx,cy or a calibration YAML (camera_matrix)\n"
    "  --threshold H          loop closure threshold (default 0.11)\n"
    "  --time-limit T         s, detection time limit of memory management (0.2; 0 = off)\n"
    "  --stm-size S           STM nodes (default 20)\n"
    "  --max-retrieved M      LTM nodes retrieved per iteration (default 2)\n"
    "  --detector NAME        ORB (default: upright, FAST 10, 15 px patch), SIFT, GFTT_ORB,\n"
    "                         AKAZE\n"
    "  --max-features N       default 400\n"
    "  --min-inliers I        3D RANSAC inliers (default 5)\n"
    "  --mask-from-depth 0|1  with depth, detect features only where the depth is valid (0)\n"
    "  --epipolar-min-inliers N  without depth (default 20)\n"
    "  --verify MODE          auto (3D when both nodes have depth, epipolar when not or when\n"
    "                         they share fewer than I words with depth), 3d, epipolar, none\n"
    "  --similarity Y         STM weight rule threshold (default 0.3)\n"
    "  --max-size PX          images without depth larger than this are downscaled (1280; 0 off)\n"
    "  --float-index KIND     SIFT vocabulary index: kmeans (default, deterministic) or kdtrees\n"
    "  --binary-index KIND    ORB/AKAZE vocabulary index: hierarchical (default), linear\n"
    "                         (exact) or lsh\n"
    "  --background-rebuild 0|1  rebuild the word index on a thread (1, the robot's way) or in\n"
    "                         the iteration (0: with --time-limit 0, runs depend less on timing)\n"
    "  --quiet                no per-image lines\n";

inline bool parseArgs(int argc, char** argv, Options* o, std::string* err) {
  std::map<std::string, std::string*> strings{{"--gt", &o->gt},
                                              {"--depth-dir", &o->depth_dir},
                                              {"--intrinsics", &o->intrinsics},
                                              {"--verify", &o->verify},
                                              {"--detector", &o->detector},
                                              {"--float-index", &o->float_index},
                                              {"--binary-index", &o->binary_index}};
  std::map<std::string, double*> doubles{{"--depth-scale", &o->depth_scale},
                                         {"--time-limit", &o->time_limit},
                                         {"--threshold", &o->threshold},
                                         {"--similarity", &o->similarity}};
  std::map<std::string, int*> ints{
      {"--stm-size", &o->stm_size},           {"--max-features", &o->max_features},
      {"--min-inliers", &o->min_inliers},     {"--epipolar-min-inliers", &o->epipolar_min_inliers},
      {"--max-retrieved", &o->max_retrieved}, {"--max-size", &o->max_size},
      {"--mask-from-depth", &o->mask_from_depth},
      {"--background-rebuild", &o->background_rebuild}};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      o->json = true;
      continue;
    }
    if (a == "--quiet") {
      o->quiet = true;
      continue;
    }
    if (a == "--help" || a == "-h") {
      *err = "";
      return false;
    }
    if (!a.empty() && a[0] != '-') {
      if (!o->image_dir.empty()) {
        *err = "more than one IMAGE_DIR: " + a;
        return false;
      }
      o->image_dir = a;
      continue;
    }
    if (!strings.count(a) && !doubles.count(a) && !ints.count(a)) {
      *err = "unknown option " + a;
      return false;
    }
    if (i + 1 >= argc) {
      *err = "missing value after " + a;
      return false;
    }
    const std::string v = argv[++i];
    try {
      if (strings.count(a))
        *strings[a] = v;
      else if (doubles.count(a))
        *doubles[a] = std::stod(v);
      else
        *ints[a] = std::stoi(v);
    } catch (const std::exception&) {
      *err = "bad value for " + a + ": " + v;
      return false;
    }
  }
  if (o->image_dir.empty()) {
    *err = "IMAGE_DIR is required";
    return false;
  }
  // As MemoryConfig::validate: S >= 1 (the new node's neighbours live there), M >= 0, T >= 0.
  if (o->stm_size < 1 || o->max_retrieved < 0 || !(o->time_limit >= 0) || !(o->depth_scale > 0) ||
      o->max_size < 0) {
    *err = "--stm-size must be >= 1, --max-retrieved, --time-limit and --max-size >= 0, --depth-scale > 0";
    return false;
  }
  if (o->verify != "auto" && o->verify != "3d" && o->verify != "epipolar" && o->verify != "none") {
    *err = "--verify must be auto, 3d, epipolar or none";
    return false;
  }
  return true;
}

}  // namespace splam_lcd
