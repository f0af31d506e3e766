// splam_lcd: runs the appearance-based loop closure detector (with STM/WM/LTM memory management)
// over a directory of images in natural file-name order (2.jpg before 10.jpg, listImageFiles) and,
// with a ground-truth image, measures it.
//
//   splam_lcd IMAGE_DIR [--gt GT_IMAGE] [--json] [options]   (--help lists them)
//
// The pipeline, its memory and the ground truth's format: lcd_pipeline.h.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cli_usage.h"
#include "lcd_pipeline.h"

using namespace splam_mm::core;
using namespace splam_lcd;

namespace {

std::string jsonNumber(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", std::isfinite(v) ? v : 0.0);
  return b;
}

void printLine(const Setup& setup, const std::string& name, const Iteration& it, double ms) {
  const int i = it.record.image, h = it.record.hypothesis_image;
  std::string tag;
  if (!setup.gt.empty()) {
    bool positive = false;
    for (int j = 1; j < i && !positive; ++j) positive = groundTruth(setup.gt, i, j);
    if (it.record.accepted)
      tag = groundTruth(setup.gt, i, h) ? " TP" : " FP";
    else if (positive)
      tag = " (missed)";
  }
  std::printf(
      "%4d %-24s closure: %-5s highest: %-4s %.4f new %.3f words %3d inliers %3d wm %zu "
      "%.1f ms%s\n",
      i, name.c_str(), it.record.accepted ? std::to_string(h).c_str() : "-",
      h ? std::to_string(h).c_str() : "-", it.record.value, it.result.new_place, it.words,
      it.inliers, it.wm, ms, tag.c_str());
  if (it.result.proposed && !it.refused.empty())
    std::printf("     verification: %s\n", it.refused.c_str());
  for (const auto& w : it.warnings) std::printf("     warning: %s\n", w.c_str());
  std::fflush(stdout);
}


/** Where the ground-truth loops are lost, stage by stage (countStageLosses). */
void printLosses(const LcdStageLosses& l, double threshold) {
  std::printf(
      "ground-truth loop images %d: not in WM %d, no hypothesis %d, wrong highest hypothesis %d, "
      "below H %d, refused by verification %d, accepted %d; wrong hypotheses >= H %d, of them "
      "verified %d (threshold %.4f)\n",
      l.positives, l.not_in_wm, l.no_hypothesis, l.wrong_hypothesis, l.below_threshold,
      l.rejected, l.accepted, l.false_reaching_h, l.false_accepted, threshold);
}

void printJson(const Options& opt, const Setup& setup, const Totals& t, const LcdMetrics& m,
               const LcdStageLosses& l, const Lcd& lcd) {
  std::printf(
      "{\"images\": %d, \"skipped\": %d, \"accepted\": %d, \"true_positives\": %d, "
      "\"false_positives\": %d, \"ground_truth_loops\": %d, \"has_ground_truth\": %s, "
      "\"precision\": %s, \"recall\": %s, \"recall_at_100_precision\": %s, "
      "\"threshold_at_100_precision\": %s, \"threshold\": %s, \"time_ms_median\": %s, "
      "\"time_ms_max\": %s, \"processing_ms_median\": %s, \"processing_ms_max\": %s, "
      "\"detection_ms_median\": %s, \"detection_ms_max\": %s, "
      "\"wm_size_max\": %zu, \"ltm_size\": %zu, \"vocabulary_size\": %zu, "
      "\"lost_not_in_wm\": %d, \"lost_no_hypothesis\": %d, \"lost_wrong_hypothesis\": %d, "
      "\"lost_below_threshold\": %d, \"lost_verification\": %d, \"false_reaching_h\": %d, "
      "\"false_verified\": %d}\n",
      t.images, t.skipped, m.accepted, m.true_positives, m.false_positives, m.positives,
      setup.gt.empty() ? "false" : "true", jsonNumber(m.precision).c_str(),
      jsonNumber(m.recall).c_str(), jsonNumber(m.recall_at_100_precision).c_str(),
      jsonNumber(m.threshold_at_100_precision).c_str(), jsonNumber(opt.threshold).c_str(),
      jsonNumber(median(t.total_ms)).c_str(), jsonNumber(maxOf(t.total_ms)).c_str(),
      jsonNumber(median(t.processing_ms)).c_str(), jsonNumber(maxOf(t.processing_ms)).c_str(),
      jsonNumber(median(t.lcd_ms)).c_str(), jsonNumber(maxOf(t.lcd_ms)).c_str(), t.wm_max,
      lcd.ltmSize(), lcd.vocabularySize(), l.not_in_wm, l.no_hypothesis, l.wrong_hypothesis,
      l.below_threshold, l.rejected, l.false_reaching_h, l.false_accepted);
}

void printSummary(const Options& opt, const Setup& setup, const Totals& t, const LcdMetrics& m,
                  const Lcd& lcd) {
  std::printf("images: %d (%d skipped)\n", t.images, t.skipped);
  std::printf("accepted: %d (true positives %d, false positives %d, ground-truth loops %d%s)\n",
              m.accepted, m.true_positives, m.false_positives, m.positives,
              setup.gt.empty() ? ", no ground truth" : "");
  std::printf("precision %.4f, recall %.4f, recall at 100%% precision %.4f (threshold %.4f)\n",
              m.precision, m.recall, m.recall_at_100_precision, m.threshold_at_100_precision);
  const LcdStageLosses l = countStageLosses(
      t.records, [&](int i, int j) { return groundTruth(setup.gt, i, j); }, opt.threshold);
  if (!setup.gt.empty()) printLosses(l, opt.threshold);
  std::printf(
      "time per image: median %.1f ms, max %.1f ms with file reading; %.1f ms, max %.1f "
      "without (extraction included); detection only: median %.1f, max %.1f\n",
      median(t.total_ms), maxOf(t.total_ms), median(t.processing_ms), maxOf(t.processing_ms),
      median(t.lcd_ms), maxOf(t.lcd_ms));
  std::printf("WM size: max %zu; LTM %zu nodes; vocabulary %zu words\n", t.wm_max, lcd.ltmSize(),
              lcd.vocabularySize());
  if (opt.json) printJson(opt, setup, t, m, l, lcd);
}

// The order the images are processed in (their ids 1..N, the ground truth's rows and columns):
// the count and the first and last few names, so a misnumbered folder shows at once.
void printOrder(const std::vector<std::string>& images) {
  const size_t n = images.size(), k = 3;
  std::printf("order: %zu images by natural file-name order:", n);
  for (size_t i = 0; i < n; ++i) {
    if (i == k && n > 2 * k) {
      std::printf(" ...");
      i = n - k;
    }
    std::printf(" %s", fileName(images[i]).c_str());
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  Options opt;
  std::string err;
  if (!parseArgs(argc, argv, &opt, &err)) {
    if (!err.empty()) std::fprintf(stderr, "splam_lcd: %s\n", err.c_str());
    std::fprintf(err.empty() ? stdout : stderr, "%s", kUsage);
    return err.empty() ? 0 : 2;
  }
  Setup setup;
  std::vector<std::string> images;
  Status listed = listImageFiles(opt.image_dir, &images);
  if (!listed.ok()) err = listed.message();
  if (!err.empty() || !configure(opt, &setup, &err)) {
    std::fprintf(stderr, "splam_lcd: %s\n", err.c_str());
    return 2;
  }
  Totals totals;
  totals.images = static_cast<int>(images.size());
  printOrder(images);
  if (!setup.gt.empty() && (setup.gt.rows < totals.images || setup.gt.cols < totals.images)) {
    std::fprintf(stderr, "warning: ground truth is %dx%d for %d images: missing pixels = no loop\n",
                 setup.gt.rows, setup.gt.cols, totals.images);
  }
  Lcd lcd(opt, setup.lc, setup.fc, setup.rc);
  if (!setup.gt.empty()) lcd.setGroundTruth([&](int i, int j) { return groundTruth(setup.gt, i, j); });
  for (int i = 1; i <= totals.images; ++i) {
    Iteration it;
    if (!processImage(opt, setup, images[i - 1], i, &lcd, &totals, &it)) {
      ++totals.skipped;
      continue;
    }
    if (!opt.quiet) printLine(setup, fileName(images[i - 1]), it, totals.total_ms.back());
  }
  const LcdMetrics m = evaluateLoopClosures(
      totals.records, [&](int i, int j) { return groundTruth(setup.gt, i, j); }, totals.images);
  std::fflush(stderr);
  printSummary(opt, setup, totals, m, lcd);
  return 0;
}
