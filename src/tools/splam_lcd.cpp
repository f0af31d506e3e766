// splam_lcd: runs the appearance-based loop closure detector (with STM/WM/LTM memory management)
// over a directory of images in natural file-name order (2.jpg before 10.jpg, listImageFiles) and,
// with a ground-truth image, measures it.
//
//   splam_lcd IMAGE_DIR [--gt GT_IMAGE] [--json] [options]   (--help lists them)
//
// Ground truth: pixel (row i, column j) non-zero when image i (1-based, in that order, corrupt
// files included in the count) closes a loop with earlier image j. Node id = image index.
// Memory: S STM nodes; WM nodes are hypotheses; after an iteration whose detection time (all but
// feature extraction) exceeds T, WM nodes move to LTM (kept here in RAM) by Heuristic 1; the
// LTM neighbors of the highest hypothesis are retrieved (at most M per iteration).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_usage.h"
#include "splam_mm/core/memory/policies.h"
#include "splam_mm/core/vision/features.h"
#include "splam_mm/core/vision/image_files.h"
#include "splam_mm/core/vision/lcd_evaluation.h"
#include "splam_mm/core/vision/loop_closure.h"
#include "splam_mm/core/vision/registration.h"
#include "splam_lcd_options.h"

using namespace splam_mm::core;
using splam_lcd::Options;
using splam_lcd::parseArgs;
using splam_lcd::kUsage;

namespace {


/** The depth file of an image: same stem in the depth folder (any image extension). */
std::string depthFor(const std::map<std::string, std::string>& by_stem, const std::string& image) {
  auto it = by_stem.find(fileStem(image));
  return it == by_stem.end() ? std::string() : it->second;
}

double msSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

struct Iteration {
  LcdRecord record;
  LoopClosureResult result;
  int words = 0, inliers = 0;
  size_t wm = 0;
  double lcd_ms = 0.0;
  std::vector<std::string> warnings;
};

/** The detector with a small self-contained memory (STM, WM, LTM in RAM). */
class Lcd {
 public:
  Lcd(const Options& o, const LoopClosureConfig& lc, const FeatureConfig& fc,
      const RegistrationConfig& rc)
      : opt_(o), detector_(lc), extractor_(fc), reg_(rc) {}

  Iteration process(NodeId id, const ImageU8& image, const DepthImage* depth,
                    const CameraModel* camera) {
    Iteration it;
    it.record.image = static_cast<int>(id);
    FeatureResult f;
    extractor_.extract(image, depth, camera, &f);
    it.warnings = f.warnings;
    const auto t = std::chrono::steady_clock::now();
    std::vector<WordDescriptor> fresh;
    Status s = detector_.addNode(id, &f.words, &fresh);
    if (!s.ok()) it.warnings.push_back(s.message());
    for (auto& w : fresh) store_words_[w.first] = std::move(w.second);
    words_[id] = std::move(f.words);
    it.words = static_cast<int>(words_[id].size());
    weight_[id] = 0;
    if (previous_ != kNoNode) {
      if (similarityRatio(words_[id], words_[previous_]) >= opt_.similarity) ++weight_[previous_];
      link(id, previous_);
    }
    s = detector_.detect(id, &it.result);
    if (!s.ok()) it.warnings.push_back(s.message());
    for (const auto& w : it.result.warnings) it.warnings.push_back(w);
    verifyAndAccept(id, &it);
    stm_.push_back(id);
    while (static_cast<int>(stm_.size()) > opt_.stm_size) {
      const NodeId oldest = stm_.front();
      stm_.pop_front();
      detector_.enterWorkingMemory(oldest, linksOf(oldest));
      wm_.insert(oldest);
    }
    const std::vector<NodeId> retrieved = retrieve(it.result.highest_id);
    it.lcd_ms = msSince(t);
    transfer(it.lcd_ms / 1000.0, retrieved, it.result.highest_id);
    it.wm = wm_.size();
    previous_ = id;
    return it;
  }

  size_t vocabularySize() const { return detector_.vocabulary().wordCount(); }
  size_t ltmSize() const { return ltm_.size(); }

 private:
  void link(NodeId a, NodeId b) {
    links_[a].insert(b);
    links_[b].insert(a);
  }
  std::vector<NodeId> linksOf(NodeId id) const {
    auto it = links_.find(id);
    return it == links_.end() ? std::vector<NodeId>()
                              : std::vector<NodeId>(it->second.begin(), it->second.end());
  }
  int withPoints(NodeId id) const {
    int n = 0;
    for (const auto& w : words_.at(id)) n += w.has_point;
    return n;
  }

  void verifyAndAccept(NodeId id, Iteration* it) {
    const NodeId best = it->result.highest_id;
    if (best == kNoNode) return;
    it->record.hypothesis_image = static_cast<int>(best);
    it->record.value = it->result.highest_value;
    RegistrationResult r;
    std::string mode = opt_.verify;
    if (mode == "auto") {
      mode = withPoints(id) >= reg_.min_inliers && withPoints(best) >= reg_.min_inliers
                 ? "3d"
                 : "epipolar";
    }
    if (mode == "none") {
      r.accepted = true;
    } else if (mode == "3d") {
      registerWords3d(words_[id], words_[best], reg_, &r);
    } else {
      verifyEpipolar(words_[id], words_[best], reg_, &r);
    }
    it->inliers = r.inliers;
    it->record.verified = r.accepted;
    it->record.accepted = it->result.proposed && r.accepted;
    if (!it->record.accepted) return;
    transferLoopClosureWeight(&weight_[id], &weight_[best]);
    link(id, best);
    detector_.addLink(id, best);
  }

  std::vector<NodeId> retrieve(NodeId hypothesis) {
    auto in_ltm = [this](NodeId n) { return ltm_.count(n) > 0; };
    auto neighbors = [this](NodeId n) { return linksOf(n); };
    const std::vector<NodeId> ids = selectNodesToRetrieve(
        {}, hypothesis, static_cast<size_t>(opt_.max_retrieved), in_ltm, neighbors);
    for (NodeId n : ids) {
      std::vector<WordDescriptor> loaded;
      for (WordId w : detector_.vocabulary().missingWords(words_[n])) {
        auto sw = store_words_.find(w);
        if (sw != store_words_.end()) loaded.emplace_back(w, sw->second);
      }
      detector_.vocabulary().restoreWords(loaded);
      detector_.addRetrievedNode(n, words_[n], linksOf(n));
      ltm_.erase(n);
      wm_.insert(n);
    }
    return ids;
  }

  void transfer(double seconds, const std::vector<NodeId>& retrieved, NodeId hypothesis) {
    const size_t count = transferCount(wm_.size(), seconds, opt_.time_limit, retrieved.size());
    if (count == 0) return;
    std::set<NodeId> keep(retrieved.begin(), retrieved.end());
    keep.insert(hypothesis);
    for (NodeId s : stm_) {
      for (NodeId n : linksOf(s)) keep.insert(n);  // never nodes linked to STM
    }
    std::vector<TransferCandidate> candidates;
    for (NodeId n : wm_) candidates.push_back({n, weight_[n]});
    for (NodeId n : selectNodesToTransfer(candidates, keep, count)) {
      detector_.removeNode(n);
      wm_.erase(n);
      ltm_.insert(n);
    }
  }

  Options opt_;
  LoopClosureDetector detector_;
  FeatureExtractor extractor_;
  RegistrationConfig reg_;
  std::deque<NodeId> stm_;
  std::set<NodeId> wm_, ltm_;
  std::map<NodeId, std::vector<VisualWord>> words_;
  std::map<NodeId, int32_t> weight_;
  std::map<NodeId, std::set<NodeId>> links_;
  std::unordered_map<WordId, std::vector<uint8_t>> store_words_;  // the LTM word table
  NodeId previous_ = kNoNode;
};

struct Setup {
  LoopClosureConfig lc;
  FeatureConfig fc;
  RegistrationConfig rc;
  CameraModel camera;
  bool use_depth = false;
  std::map<std::string, std::string> depth_by_stem;
  cv::Mat gt;  // CV_8U, non-zero = loop
};

/** The ground-truth image as CV_8U, non-zero = loop (any channel). */
bool loadGroundTruth(const std::string& path, cv::Mat* gt, std::string* err) {
  cv::Mat g = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (g.empty()) {
    *err = "cannot read ground truth image " + path;
    return false;
  }
  if (g.channels() > 1) {
    std::vector<cv::Mat> ch;
    cv::split(g, ch);
    cv::Mat any = ch[0] != 0;
    for (size_t i = 1; i < ch.size() && i < 3; ++i) any |= ch[i] != 0;
    g = any;
  } else {
    g = g != 0;
  }
  *gt = g;
  return true;
}

bool configure(const Options& o, Setup* s, std::string* err) {
  Status st = parseDetectorType(o.detector, &s->fc.detector);
  if (!st.ok()) {
    *err = st.message();
    return false;
  }
  s->fc.max_features = o.max_features;
  s->lc.threshold = o.threshold;
  s->lc.vocabulary.kind = descriptorKindOf(s->fc.detector);
  const Status fi = parseFloatIndexType(o.float_index, &s->lc.vocabulary.float_index);
  if (!fi.ok()) {
    *err = fi.message();
    return false;
  }
  s->rc.min_inliers = o.min_inliers;
  s->rc.epipolar_min_inliers = o.epipolar_min_inliers;
  for (Status v : {s->fc.validate(), s->lc.validate(), s->rc.validate()}) {
    if (!v.ok()) {
      *err = v.message();
      return false;
    }
  }
  if (!o.depth_dir.empty()) {
    if (o.intrinsics.empty()) {
      std::fprintf(stderr, "warning: --depth-dir without --intrinsics: depth ignored\n");
    } else if (!(st = parseIntrinsics(o.intrinsics, &s->camera)).ok()) {
      *err = st.message();
      return false;
    } else {
      std::vector<std::string> depths;
      st = listImageFiles(o.depth_dir, &depths);
      if (!st.ok()) {
        *err = st.message();
        return false;
      }
      for (const auto& p : depths) s->depth_by_stem[fileStem(p)] = p;
      s->use_depth = true;
      if (s->depth_by_stem.empty())
        std::fprintf(stderr, "warning: no depth image in %s\n", o.depth_dir.c_str());
    }
  }
  return o.gt.empty() || loadGroundTruth(o.gt, &s->gt, err);
}

std::string jsonNumber(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", std::isfinite(v) ? v : 0.0);
  return b;
}

struct Totals {
  int images = 0, skipped = 0;
  std::vector<LcdRecord> records;
  std::vector<double> total_ms, lcd_ms;
  size_t wm_max = 0;
};

bool groundTruth(const cv::Mat& gt, int i, int j) {
  return !gt.empty() && i >= 1 && j >= 1 && i <= gt.rows && j <= gt.cols &&
         gt.at<uint8_t>(i - 1, j - 1) != 0;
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
  for (const auto& w : it.warnings) std::printf("     warning: %s\n", w.c_str());
  std::fflush(stdout);
}

/** Reads image i (and its depth) and runs one iteration; false when the file is skipped. */
bool processImage(const Options& opt, const Setup& setup, const std::string& path, int i, Lcd* lcd,
                  Totals* totals) {
  const auto t0 = std::chrono::steady_clock::now();
  ImageU8 image;
  Status s = readImageFile(path, &image);
  if (!s.ok()) {
    std::fprintf(stderr, "skipping %s: %s\n", path.c_str(), s.message().c_str());
    return false;
  }
  DepthImage depth;
  const DepthImage* dp = nullptr;
  CameraModel cam = setup.camera;
  if (setup.use_depth) {
    const std::string dpath = depthFor(setup.depth_by_stem, path);
    Status ds = dpath.empty() ? Status(StatusCode::kNotFound, "no depth image")
                              : readDepthFile(dpath, opt.depth_scale, &depth);
    if (ds.ok())
      dp = &depth;
    else
      std::fprintf(stderr, "warning: %s: depth: %s\n", path.c_str(), ds.message().c_str());
    cam.width = image.width;
    cam.height = image.height;
  }
  if (dp == nullptr) limitImageSize(&image, opt.max_size);
  const Iteration it = lcd->process(i, image, dp, dp ? &cam : nullptr);
  totals->total_ms.push_back(msSince(t0));
  totals->lcd_ms.push_back(it.lcd_ms);
  totals->wm_max = std::max(totals->wm_max, it.wm);
  totals->records.push_back(it.record);
  if (!opt.quiet) printLine(setup, fileName(path), it, totals->total_ms.back());
  return true;
}

double maxOf(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

void printSummary(const Options& opt, const Setup& setup, const Totals& t, const LcdMetrics& m,
                  const Lcd& lcd) {
  const double med = median(t.total_ms), mx = maxOf(t.total_ms);
  std::printf("images: %d (%d skipped)\n", t.images, t.skipped);
  std::printf("accepted: %d (true positives %d, false positives %d, ground-truth loops %d%s)\n",
              m.accepted, m.true_positives, m.false_positives, m.positives,
              setup.gt.empty() ? ", no ground truth" : "");
  std::printf("precision %.4f, recall %.4f, recall at 100%% precision %.4f (threshold %.4f)\n",
              m.precision, m.recall, m.recall_at_100_precision, m.threshold_at_100_precision);
  std::printf(
      "time per image: median %.1f ms, max %.1f ms (detection only: median %.1f, max "
      "%.1f)\n",
      med, mx, median(t.lcd_ms), maxOf(t.lcd_ms));
  std::printf("WM size: max %zu; LTM %zu nodes; vocabulary %zu words\n", t.wm_max, lcd.ltmSize(),
              lcd.vocabularySize());
  if (!opt.json) return;
  std::printf(
      "{\"images\": %d, \"skipped\": %d, \"accepted\": %d, \"true_positives\": %d, "
      "\"false_positives\": %d, \"ground_truth_loops\": %d, \"has_ground_truth\": %s, "
      "\"precision\": %s, \"recall\": %s, \"recall_at_100_precision\": %s, "
      "\"threshold_at_100_precision\": %s, \"threshold\": %s, \"time_ms_median\": %s, "
      "\"time_ms_max\": %s, \"detection_ms_median\": %s, \"detection_ms_max\": %s, "
      "\"wm_size_max\": %zu, \"ltm_size\": %zu, \"vocabulary_size\": %zu}\n",
      t.images, t.skipped, m.accepted, m.true_positives, m.false_positives, m.positives,
      setup.gt.empty() ? "false" : "true", jsonNumber(m.precision).c_str(),
      jsonNumber(m.recall).c_str(), jsonNumber(m.recall_at_100_precision).c_str(),
      jsonNumber(m.threshold_at_100_precision).c_str(), jsonNumber(opt.threshold).c_str(),
      jsonNumber(med).c_str(), jsonNumber(mx).c_str(), jsonNumber(median(t.lcd_ms)).c_str(),
      jsonNumber(maxOf(t.lcd_ms)).c_str(), t.wm_max, lcd.ltmSize(), lcd.vocabularySize());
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
  for (int i = 1; i <= totals.images; ++i) {
    if (!processImage(opt, setup, images[i - 1], i, &lcd, &totals)) ++totals.skipped;
  }
  const LcdMetrics m = evaluateLoopClosures(
      totals.records, [&](int i, int j) { return groundTruth(setup.gt, i, j); }, totals.images);
  std::fflush(stderr);
  printSummary(opt, setup, totals, m, lcd);
  return 0;
}
