#include "splam_mm/core/vision/lcd_evaluation.h"

#include <algorithm>

namespace splam_mm {
namespace core {

LcdMetrics evaluateLoopClosures(const std::vector<LcdRecord>& records,
                                const std::function<bool(int, int)>& gt, int image_count) {
  LcdMetrics m;
  for (int i = 2; i <= image_count; ++i) {
    for (int j = 1; j < i; ++j) {
      if (gt(i, j)) {
        ++m.positives;
        break;
      }
    }
  }
  auto correct = [&](const LcdRecord& r) {
    return r.hypothesis_image > 0 && r.hypothesis_image < r.image &&
           gt(r.image, r.hypothesis_image);
  };
  std::vector<const LcdRecord*> sweep;
  for (const auto& r : records) {
    if (r.accepted) {
      ++m.accepted;
      (correct(r) ? m.true_positives : m.false_positives)++;
    }
    if (r.verified && r.hypothesis_image > 0) sweep.push_back(&r);
  }
  if (m.accepted > 0) m.precision = static_cast<double>(m.true_positives) / m.accepted;
  if (m.positives > 0) m.recall = static_cast<double>(m.true_positives) / m.positives;
  std::sort(sweep.begin(), sweep.end(),
            [](const LcdRecord* a, const LcdRecord* b) { return a->value > b->value; });
  int tp = 0;
  for (size_t k = 0; k < sweep.size();) {
    const double threshold = sweep[k]->value;
    bool false_positive = false;
    for (; k < sweep.size() && sweep[k]->value == threshold; ++k) {
      if (correct(*sweep[k]))
        ++tp;
      else
        false_positive = true;
    }
    if (false_positive) break;  // lower thresholds keep this false positive
    if (m.positives > 0) {
      const double recall = static_cast<double>(tp) / m.positives;
      if (recall > m.recall_at_100_precision) {
        m.recall_at_100_precision = recall;
        m.threshold_at_100_precision = threshold;
      }
    }
  }
  return m;
}

LcdStageLosses countStageLosses(const std::vector<LcdRecord>& records,
                                const std::function<bool(int, int)>& gt, double threshold) {
  LcdStageLosses l;
  for (const auto& r : records) {
    const bool right = r.hypothesis_image > 0 && r.hypothesis_image < r.image &&
                       gt(r.image, r.hypothesis_image);
    if (r.hypothesis_image > 0 && !right && r.value >= threshold) {
      ++l.false_reaching_h;
      if (r.verified) ++l.false_accepted;
    }
    bool positive = false;
    for (int j = 1; j < r.image && !positive; ++j) positive = gt(r.image, j);
    if (!positive) continue;
    ++l.positives;
    if (!r.loop_in_wm)
      ++l.not_in_wm;
    else if (r.hypothesis_image <= 0)
      ++l.no_hypothesis;
    else if (!right)
      ++l.wrong_hypothesis;
    else if (r.value < threshold)
      ++l.below_threshold;
    else if (!r.verified)
      ++l.rejected;
    else
      ++l.accepted;
  }
  return l;
}

}  // namespace core
}  // namespace splam_mm
