// Engine: appearance loop closure (step 3), retrieval (step 4) and the vocabulary's bookkeeping.
#include <chrono>

#include <opencv2/imgcodecs.hpp>

#include "engine_vision.h"

namespace splam_mm {
namespace core {
namespace {


}  // namespace

bool encodeJpeg(const ImageU8& image, std::vector<uint8_t>* bytes) {
  if (!image.isConsistent()) return false;
  const int type = image.channels == 1 ? CV_8UC1 : image.channels == 3 ? CV_8UC3 : CV_8UC4;
  const cv::Mat m(image.height, image.width, type, const_cast<uint8_t*>(image.data.data()));
  try {
    return cv::imencode(".jpg", m, *bytes, {cv::IMWRITE_JPEG_QUALITY, 90});
  } catch (const cv::Exception&) {
    return false;
  }
}

bool Engine::verifyVisual(NodeId from, NodeId to, LinkType type, Link* link, std::string* why) const {
  const Node* a = memory_->node(from);
  const Node* b = memory_->node(to);
  if (!a || !b) return *why = "node not in memory", false;
  RegistrationResult rr;
  // PnP: each node's 3D points against the other's keypoints, seen by the other's camera.
  Status s = registerWords(a->words, b->words, &a->data.camera, &b->data.camera,
                           config_.registration, &rr);
  if (!s.ok() || !rr.accepted) {
    *why = "visual registration: " + (s.ok() ? rr.reason : s.message());
    return false;
  }
  *link = Link(from, to, type, rr.transform.toPose2D(), rr.information2d);
  const bool scans = config_.use_laser && !a->data.scan.empty() && !b->data.scan.empty();
  if (config_.refine_loop_closures && scans) {
    IcpResult ir;
    s = icp_.align(a->data.scan, b->data.scan, link->transform, &ir);
    if (!s.ok() || !ir.accepted) {
      *why = "ICP refinement: " + (s.ok() ? ir.reason : s.message());
      return false;
    }
    link->transform = ir.transform;
    link->information = ir.information;
  }
  std::string invalid;
  if (!link->isValid(&invalid)) return *why = invalid, false;
  return true;
}

void Engine::detectLoopClosure(NodeId id, EngineStatistics* st) {
  if (!vision_) return;
  const auto t = Clock::now();
  LoopClosureResult lc;
  Status s = vision_->detector.detect(id, &lc);
  if (!s.ok()) st->warnings.push_back("loop closure: " + s.message());
  st->highest_hypothesis = lc.highest_id;
  st->highest_value = lc.highest_value;
  if (lc.proposed && lc.highest_id != kNoNode && !memory_->hasLink(id, lc.highest_id)) {
    Link link;
    std::string why;
    if (verifyVisual(lc.highest_id, id, LinkType::kLoopClosure, &link, &why) &&
        memory_->addLink(link).ok()) {
      vision_->detector.addLink(link.from, link.to);
      st->loop_closure_id = lc.highest_id;
      int32_t w_new = memory_->node(id)->weight, w_old = memory_->node(lc.highest_id)->weight;
      transferLoopClosureWeight(&w_new, &w_old);
      memory_->setWeight(id, w_new);
      memory_->setWeight(lc.highest_id, w_old);
    } else {
      st->loop_rejection = why.empty() ? "link refused by the memory" : why;
    }
  }
  st->time_ms["loop_closure"] = msSince(t);
}

void Engine::restoreToWm(NodeId id) {
  guessPose(id);
  const Node* n = memory_->node(id);
  if (!vision_ || !n) return;
  std::vector<WordDescriptor> words;
  if (store_) store_->loadWords(vision_->detector.vocabulary().missingWords(n->words), &words);
  vision_->detector.vocabulary().restoreWords(words);
  vision_->detector.addRetrievedNode(id, n->words, linkedIds(*n));
}

void Engine::retrieve(NodeId id, EngineStatistics* st) {
  const auto t = Clock::now();
  std::vector<NodeId> nearby;
  const auto pose = poses_.find(id);
  if (config_.proximity_retrieval && config_.use_laser && pose != poses_.end()) {
    const Status s = memory_->ltmNodesNear(pose->second, config_.proximity.radius, &nearby);
    if (!s.ok()) st->warnings.push_back("proximity retrieval: " + s.message());
  }
  const RetrievalResult rr = memory_->retrieve(st->highest_hypothesis, nearby);
  if (!rr.status.ok()) st->warnings.push_back("retrieval: " + rr.status.message());
  for (NodeId id : rr.retrieved) restoreToWm(id);
  st->retrieved = static_cast<int>(rr.retrieved.size());
  st->time_ms["retrieval"] = msSince(t);
}

void Engine::onTransferred(const std::vector<NodeId>& ids) {
  for (NodeId id : ids) {
    if (vision_) vision_->detector.removeNode(id);
    poses_.erase(id);
  }
}

}  // namespace core
}  // namespace splam_mm
