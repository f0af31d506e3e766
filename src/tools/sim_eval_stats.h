// Evaluation statistics of splam_sim_eval (a tool, not the core): ground truth per node, why true
// revisits were lost or refused, both estimations on the same proposals, and the scoring of the
// run (true closures, true revisits closed). Header-only, used by src/tools/splam_sim_eval.cpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "splam_mm/core/engine.h"
#include "splam_mm/core/vision/registration.h"
#include "sample_stats.h"

namespace splam_mm {
namespace core {
namespace sim_eval {

struct Truth {
  Pose2D pose;
  int session = 0;
  double stamp = 0.0;  // s, simulated time of the node's frame
};

/** Why true revisits were refused: sums over the refused proposals whose hypothesis was a true
 *  revisit, of each node's words, words with 3D points and the pair's unique common words. */
struct RefusalStats {
  int count = 0;
  double words[2] = {0, 0}, points[2] = {0, 0}, common = 0, common3d = 0;
};

/** Where true revisits are lost: at each node that is a true revisit (see isRevisit), whether the
 *  highest hypothesis was a true place and its value (compared with H). */
struct RevisitStats {
  int revisits = 0, at_true_place = 0, proposed = 0, closed = 0;
  std::vector<double> values;  // highest_value when the highest hypothesis is a true place
};

/** Both estimations on the same proposals (highest hypothesis >= H): accepted, and of those true
 *  (planar transform within 0.5 m and 10 deg of the ground truth). */
struct EstimationStats {
  int proposals = 0, accepted[2] = {0, 0}, correct[2] = {0, 0};
};

/** Everything gathered while the sessions run. */
struct RunStats {
  std::map<NodeId, Truth> truth;
  std::map<NodeId, NodeId> closures;       // node -> matched node
  std::map<NodeId, Pose2D> closure_links;  // the accepted link's transform
  std::vector<double> times, feature_times, lc_times, words_per_node, points_per_node;
  std::map<std::string, std::vector<double>> stage_times;  // every EngineStatistics::time_ms key, ms
  size_t wm_max = 0, proximity = 0, retrieved = 0, transferred = 0;
  std::map<std::string, int> rejections;
  RefusalStats refusals;
  RevisitStats revisit_stats;
  EstimationStats estimation_stats;
  double best_value = 0.0;
};

/** The scores of a run: closures true to the ground truth, true revisits (and closed ones), and
 *  the final map's poses against the ground truth. */
struct Score {
  size_t revisits = 0, true_closures = 0, revisits_closed = 0;
  std::map<NodeId, Pose2D> poses;  // the final (global) map
  std::vector<Pose2D> est, gt;     // the map's nodes with a ground truth
  size_t sessions_in_map = 0;
};

using splam_mm::tools::quantile;  // sample_stats.h

/** Within `radius` and facing within 45 deg (the camera looks forward). */
inline bool samePlace(const Pose2D& a, const Pose2D& b, double radius) {
  return translationDistance(a, b) <= radius && angleDistance(a, b) <= M_PI / 4;
}

/** A planar transform within 0.5 m and 10 deg of the true one. */
inline bool agrees(const Pose2D& truth, const Pose2D& estimate) {
  const Pose2D err = truth.inverse() * estimate;
  return err.norm() <= 0.5 && std::abs(err.theta) <= 10.0 * M_PI / 180.0;
}

inline void describeRefusal(const Engine& engine, NodeId a, NodeId b, RefusalStats* st) {
  const Node* na = engine.memory().node(a);
  const Node* nb = engine.memory().node(b);
  if (!na || !nb) return;
  ++st->count;
  int k = 0;
  for (const Node* n : {na, nb}) {
    st->words[k] += n->words.size();
    for (const VisualWord& w : n->words) st->points[k] += w.has_point;
    ++k;
  }
  st->common += uniqueWordCorrespondences(na->words, nb->words, false).size();
  st->common3d += uniqueWordCorrespondences(na->words, nb->words, true).size();
}

inline void compareEstimations(const Engine& engine, NodeId old_id, NodeId new_id, const Pose2D& old_truth,
                               const Pose2D& new_truth, EstimationStats* st) {
  const Node* a = engine.memory().node(old_id);
  const Node* b = engine.memory().node(new_id);
  if (!a || !b) return;
  ++st->proposals;
  const Pose2D rel = old_truth.inverse() * new_truth;  // new in old's frame, as the link
  for (int k = 0; k < 2; ++k) {
    RegistrationConfig rc = engine.config().registration;
    rc.estimation = k == 0 ? EstimationType::k3d3d : EstimationType::kPnp;
    RegistrationResult r;
    if (!registerWords(a->words, b->words, &a->data.camera, &b->data.camera, rc, &r).ok() || !r.accepted) continue;
    ++st->accepted[k];
    st->correct[k] += agrees(rel, r.transform.toPose2D());
  }
}

/** A true revisit (for recall): an earlier node (another session, or 30+ nodes back) at the same
 *  place (samePlace(earlier, t)). */
inline bool isRevisit(const std::map<NodeId, Truth>& truth, NodeId id, const Truth& t, double radius) {
  for (const auto& e : truth) {
    if (e.first >= id) break;
    const bool far_in_graph = e.second.session != t.session || id - e.first > 30;
    if (far_in_graph && samePlace(e.second.pose, t.pose, radius)) return true;
  }
  return false;
}

/** Counts the true revisits and the closures whose transform agrees with the ground-truth relative
 *  pose (and the true revisits among them). The revisit test here compares (node, earlier). */
inline void scoreClosures(const RunStats& run, double radius, Score* score) {
  for (const auto& kv : run.truth) {
    bool revisit = false;
    for (const auto& earlier : run.truth) {
      if (earlier.first >= kv.first) break;
      const bool far_in_graph = earlier.second.session != kv.second.session || kv.first - earlier.first > 30;
      if (far_in_graph && samePlace(kv.second.pose, earlier.second.pose, radius)) { revisit = true; break; }
    }
    score->revisits += revisit;
    auto c = run.closures.find(kv.first);
    auto l = run.closure_links.find(kv.first);
    bool correct = false;
    if (c != run.closures.end() && l != run.closure_links.end() && run.truth.count(c->second)) {
      correct = agrees(kv.second.pose.inverse() * run.truth.at(c->second).pose, l->second);
    }
    if (correct) {
      ++score->true_closures;
      score->revisits_closed += revisit;
    }
  }
}

}  // namespace sim_eval
}  // namespace core
}  // namespace splam_mm
