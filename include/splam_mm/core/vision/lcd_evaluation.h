// Evaluation of a loop closure detector on an image sequence against a ground-truth matrix
// (gt(i, j) true when image i closes a loop with earlier image j, 1-based), as splam_lcd reports
// it.
#pragma once

#include <functional>
#include <vector>

namespace splam_mm {
namespace core {

struct LcdRecord {
  int image = 0;             // 1-based index of the query image
  int hypothesis_image = 0;  // image of the highest hypothesis, 0 when none
  double value = 0.0;        // its posterior
  bool verified = false;     // passed geometric verification
  bool accepted = false;     // accepted at the detector's threshold (value >= H and verified)
  /** A ground-truth match of this image was among the hypotheses (WM) when it was detected;
   *  false when memory management had moved every one to LTM (or none had entered WM yet). */
  bool loop_in_wm = true;
};

struct LcdMetrics {
  int positives = 0;  // images with at least one ground-truth loop to an earlier image
  int accepted = 0, true_positives = 0, false_positives = 0;
  /** Of the accepted closures; 1 when none was accepted (no false positive). */
  double precision = 1.0;
  double recall = 0.0;
  /** Best recall over the threshold sweep (every recorded value of a verified hypothesis) with
   *  no false positive, and the threshold giving it (0 when the recall is 0). */
  double recall_at_100_precision = 0.0;
  double threshold_at_100_precision = 0.0;
};

/** Where the images with a ground-truth loop are lost, stage by stage at threshold H: each
 *  positive image counts in exactly one of the first six fields; the last two count the images
 *  whose highest hypothesis is wrong but reached H (what verification must catch). */
struct LcdStageLosses {
  int positives = 0;
  int not_in_wm = 0;             // every match in LTM or not yet a hypothesis (memory)
  int no_hypothesis = 0;         // no highest hypothesis (no words, empty WM)
  int wrong_hypothesis = 0;      // highest hypothesis is not a match (likelihood / posterior)
  int below_threshold = 0;       // right hypothesis, value < H
  int rejected = 0;              // right hypothesis >= H, refused by geometric verification
  int accepted = 0;              // true positives among the positive images
  int false_reaching_h = 0;      // wrong hypothesis with value >= H (any image)
  int false_accepted = 0;        // of those, passed verification (false positives)
};

LcdStageLosses countStageLosses(const std::vector<LcdRecord>& records,
                                const std::function<bool(int, int)>& gt, double threshold);

LcdMetrics evaluateLoopClosures(const std::vector<LcdRecord>& records,
                                const std::function<bool(int, int)>& gt, int image_count);

}  // namespace core
}  // namespace splam_mm
