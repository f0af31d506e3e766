// splam_bench_lcd --images DIR --gt GT [splam_lcd options]: the splam_lcd pipeline over a real
// image folder, with the time of each stage per image (median, p99, max) and where the
// ground-truth loops are lost. Header-only, included once by splam_bench_lcd.cpp.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lcd_pipeline.h"
#include "sample_stats.h"

namespace splam_lcd {

using splam_mm::tools::quantile;

inline void printStage(const char* name, const std::vector<double>& v) {
  std::printf("  %-22s median %7.2f  p99 %7.2f  max %7.2f ms\n", name, median(v),
              quantile(v, 0.99), maxOf(v));
}

inline void printStageTable(const Totals& t) {
  std::vector<double> read, extract, quantize, likelihood, posterior, verify, memory;
  for (const StageTimes& s : t.stages) {
    read.push_back(s.read);
    extract.push_back(s.extract);
    quantize.push_back(s.quantize);
    likelihood.push_back(s.likelihood);
    posterior.push_back(s.posterior);
    verify.push_back(s.verify);
    memory.push_back(s.memory);
  }
  std::printf("time per image, %zu images, OpenCV threads %d:\n", t.stages.size(),
              cv::getNumThreads());
  printStage("read + decode (file)", read);
  printStage("extract", extract);
  printStage("quantize", quantize);
  printStage("likelihood", likelihood);
  printStage("posterior", posterior);
  printStage("verify", verify);
  printStage("memory (STM/WM/LTM)", memory);
  printStage("per image (no reading)", t.processing_ms);
}

/** argv[0] is the program, then splam_lcd's IMAGE_DIR and options; --threads N sets OpenCV's. */
inline int runImageBench(int argc, char** argv) {
  std::vector<char*> args{argv[0]};
  int threads = -1;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--threads" && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
      continue;
    }
    args.push_back(argv[i]);
  }
  Options opt;
  std::string err;
  if (!parseArgs(static_cast<int>(args.size()), args.data(), &opt, &err)) {
    std::fprintf(stderr, "splam_bench_lcd --images: %s\n%s", err.c_str(), kUsage);
    return 2;
  }
  if (threads >= 0) cv::setNumThreads(threads);
  Setup setup;
  std::vector<std::string> images;
  Status listed = listImageFiles(opt.image_dir, &images);
  if (!listed.ok() || !configure(opt, &setup, &err)) {
    std::fprintf(stderr, "splam_bench_lcd --images: %s\n",
                 listed.ok() ? err.c_str() : listed.message().c_str());
    return 2;
  }
  Totals totals;
  totals.images = static_cast<int>(images.size());
  Lcd lcd(opt, setup.lc, setup.fc, setup.rc);
  auto gt = [&](int i, int j) { return groundTruth(setup.gt, i, j); };
  if (!setup.gt.empty()) lcd.setGroundTruth(gt);
  for (int i = 1; i <= totals.images; ++i) {
    Iteration it;
    if (!processImage(opt, setup, images[i - 1], i, &lcd, &totals, &it)) ++totals.skipped;
  }
  const LcdMetrics m = evaluateLoopClosures(totals.records, gt, totals.images);
  std::printf("%s: %d images (%d skipped), detector %s, %d max features, binary index %s\n",
              opt.image_dir.c_str(), totals.images, totals.skipped,
              detectorTypeName(setup.fc.detector), setup.fc.max_features,
              binaryIndexTypeName(setup.lc.vocabulary.binary_index));
  printStageTable(totals);
  if (setup.gt.empty()) return 0;
  const LcdStageLosses l = countStageLosses(totals.records, gt, opt.threshold);
  std::printf("recall at 100%% precision %.4f (threshold %.4f); precision %.4f, recall %.4f at H\n",
              m.recall_at_100_precision, m.threshold_at_100_precision, m.precision, m.recall);
  std::printf(
      "ground-truth loop images %d: lost not in WM %d, no hypothesis %d, wrong hypothesis %d, "
      "below H %d, by verification %d; accepted %d. Wrong hypotheses >= H %d, verified %d\n",
      l.positives, l.not_in_wm, l.no_hypothesis, l.wrong_hypothesis, l.below_threshold,
      l.rejected, l.accepted, l.false_reaching_h, l.false_accepted);
  return 0;
}

}  // namespace splam_lcd
