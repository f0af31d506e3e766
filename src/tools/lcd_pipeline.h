// The image-folder loop closure pipeline of splam_lcd and splam_bench_lcd --images (header-only,
// included once per tool): a detector with a small self-contained memory (STM, WM, LTM in RAM),
// the ground truth, and one iteration per image with the time of each stage.
//
// Ground truth: pixel (row i, column j) non-zero when image i (1-based, in natural file-name order,
// corrupt files included in the count) closes a loop with earlier image j. Node id = image index.
// Memory: S STM nodes; WM nodes are hypotheses; after an iteration whose detection time (all but
// feature extraction) exceeds T, WM nodes move to LTM (kept here in RAM) by Heuristic 1; the
// LTM neighbors of the highest hypothesis are retrieved (at most M per iteration).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "splam_mm/core/memory/policies.h"
#include "splam_mm/core/vision/features.h"
#include "splam_mm/core/vision/image_files.h"
#include "splam_mm/core/vision/lcd_evaluation.h"
#include "splam_mm/core/vision/loop_closure.h"
#include "splam_mm/core/vision/registration.h"
#include "splam_lcd_options.h"

namespace splam_lcd {

using namespace splam_mm::core;

/** The depth file of an image: same stem in the depth folder (any image extension). */
inline std::string depthFor(const std::map<std::string, std::string>& by_stem,
                            const std::string& image) {
  auto it = by_stem.find(fileStem(image));
  return it == by_stem.end() ? std::string() : it->second;
}

inline double msSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

inline double maxOf(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

/** Wall time of each stage of one image (ms). */
struct StageTimes {
  double read = 0, extract = 0, quantize = 0, likelihood = 0, posterior = 0, verify = 0,
         memory = 0;
};

struct Iteration {
  LcdRecord record;
  LoopClosureResult result;
  int words = 0, inliers = 0;
  size_t wm = 0;
  double lcd_ms = 0.0;  // all but reading and feature extraction (what T bounds)
  StageTimes ms;
  std::string refused;  // why verification refused the highest hypothesis (empty otherwise)
  std::vector<std::string> warnings;
};

/** The detector with a small self-contained memory (STM, WM, LTM in RAM). */
class Lcd {
 public:
  Lcd(const Options& o, const LoopClosureConfig& lc, const FeatureConfig& fc,
      const RegistrationConfig& rc)
      : opt_(o), detector_(lc), extractor_(fc), reg_(rc) {}

  /** Ground truth (image i, earlier image j) for Iteration::record.loop_in_wm; none: true. */
  void setGroundTruth(std::function<bool(int, int)> gt) { gt_ = std::move(gt); }

  Iteration process(NodeId id, const ImageU8& image, const DepthImage* depth,
                    const CameraModel* camera) {
    Iteration it;
    it.record.image = static_cast<int>(id);
    auto t = std::chrono::steady_clock::now();
    FeatureResult f;
    extractor_.extract(image, depth, camera, &f);
    it.warnings = f.warnings;
    it.ms.extract = msSince(t);
    const auto t_lcd = t = std::chrono::steady_clock::now();
    addNode(id, &f, &it);
    it.ms.quantize = msSince(t);
    it.record.loop_in_wm = !gt_ || loopInWm(id);
    Status s = detector_.detect(id, &it.result);
    if (!s.ok()) it.warnings.push_back(s.message());
    for (const auto& w : it.result.warnings) it.warnings.push_back(w);
    it.ms.likelihood = it.result.likelihood_ms;
    it.ms.posterior = it.result.posterior_ms;
    t = std::chrono::steady_clock::now();
    verifyAndAccept(id, &it);
    it.ms.verify = msSince(t);
    t = std::chrono::steady_clock::now();
    stm_.push_back(id);
    while (static_cast<int>(stm_.size()) > opt_.stm_size) {
      const NodeId oldest = stm_.front();
      stm_.pop_front();
      detector_.enterWorkingMemory(oldest, linksOf(oldest));
      wm_.insert(oldest);
    }
    const std::vector<NodeId> retrieved = retrieve(it.result.highest_id);
    it.lcd_ms = msSince(t_lcd);
    transfer(it.lcd_ms / 1000.0, retrieved, it.result.highest_id);
    it.ms.memory = msSince(t);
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
  /** Quantizes the new node's words, links it to the previous node (weight rule). */
  void addNode(NodeId id, FeatureResult* f, Iteration* it) {
    std::vector<WordDescriptor> fresh;
    Status s = detector_.addNode(id, &f->words, &fresh);
    if (!s.ok()) it->warnings.push_back(s.message());
    for (auto& w : fresh) store_words_[w.first] = std::move(w.second);
    words_[id] = std::move(f->words);
    it->words = static_cast<int>(words_[id].size());
    weight_[id] = 0;
    if (previous_ != kNoNode) {
      if (similarityRatio(words_[id], words_[previous_]) >= opt_.similarity) ++weight_[previous_];
      link(id, previous_);
    }
  }
  /** A ground-truth match of `id` is a hypothesis (in WM) now. */
  bool loopInWm(NodeId id) const {
    for (NodeId n : wm_) {
      if (gt_(static_cast<int>(id), static_cast<int>(n))) return true;
    }
    return false;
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
    const bool both_3d = withPoints(id) >= reg_.min_inliers && withPoints(best) >= reg_.min_inliers;
    if (mode == "auto") mode = both_3d ? "3d" : "epipolar";
    if (mode == "none") {
      r.accepted = true;
    } else if (mode == "3d") {
      registerWords3d(words_[id], words_[best], reg_, &r);
      // auto: too few words with depth in common (far texture, out of the depth range): the
      // appearance check falls back to the epipolar one on every word (no metric transform here).
      if (!r.accepted && opt_.verify == "auto" && r.correspondences < reg_.min_inliers) {
        const std::string why = r.reason;
        r = RegistrationResult();
        verifyEpipolar(words_[id], words_[best], reg_, &r);
        if (!r.accepted) r.reason = why + "; epipolar: " + r.reason;
      }
    } else {
      verifyEpipolar(words_[id], words_[best], reg_, &r);
    }
    it->inliers = r.inliers;
    it->record.verified = r.accepted;
    if (!r.accepted) {
      it->refused = (r.reason.empty() ? "refused" : r.reason) + "; unique word pairs " +
                    std::to_string(uniqueWordCorrespondences(words_[id], words_[best], false).size()) +
                    ", words with a 3D point " + std::to_string(withPoints(id)) + " / " +
                    std::to_string(withPoints(best));
    }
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
  std::function<bool(int, int)> gt_;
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
  s->fc.mask_from_depth = o.mask_from_depth != 0;
  s->lc.vocabulary.background_rebuild = o.background_rebuild != 0;
  s->lc.threshold = o.threshold;
  s->lc.vocabulary.kind = descriptorKindOf(s->fc.detector);
  for (Status fi : {parseFloatIndexType(o.float_index, &s->lc.vocabulary.float_index),
                    parseBinaryIndexType(o.binary_index, &s->lc.vocabulary.binary_index)}) {
    if (!fi.ok()) {
      *err = fi.message();
      return false;
    }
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

struct Totals {
  int images = 0, skipped = 0;
  std::vector<LcdRecord> records;
  /** Per image: with file reading; extraction to decision (no reading); detection only (T's). */
  std::vector<double> total_ms, processing_ms, lcd_ms;
  std::vector<StageTimes> stages;
  size_t wm_max = 0;
};

bool groundTruth(const cv::Mat& gt, int i, int j) {
  return !gt.empty() && i >= 1 && j >= 1 && i <= gt.rows && j <= gt.cols &&
         gt.at<uint8_t>(i - 1, j - 1) != 0;
}

/** Reads image i (and its depth) and runs one iteration into `out`; false when the file is
 *  skipped. */
bool processImage(const Options& opt, const Setup& setup, const std::string& path, int i, Lcd* lcd,
                  Totals* totals, Iteration* out) {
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
  const double read_ms = msSince(t0);
  Iteration& it = *out;
  it = lcd->process(i, image, dp, dp ? &cam : nullptr);
  it.ms.read = read_ms;
  totals->total_ms.push_back(msSince(t0));
  totals->processing_ms.push_back(it.ms.extract + it.lcd_ms);
  totals->lcd_ms.push_back(it.lcd_ms);
  totals->stages.push_back(it.ms);
  totals->wm_max = std::max(totals->wm_max, it.wm);
  totals->records.push_back(it.record);
  return true;
}

}  // namespace splam_lcd
