#include "splam_mm/core/laser/proximity_detection.h"

#include <algorithm>
#include <cmath>
#include <deque>

namespace splam_mm {
namespace core {

Status ProximityConfig::validate() const {
  if (!(radius > 0.0)) return Status(StatusCode::kInvalidArgument, "proximity/radius must be > 0");
  if (!(close_radius > 0.0 && close_radius <= radius)) {
    return Status(StatusCode::kInvalidArgument, "proximity/close_radius must be in (0, proximity/radius]");
  }
  if (!(correlative_icp_initial_distance >= icp.max_correspondence_distance)) {
    return Status(StatusCode::kInvalidArgument,
                  "proximity/correlative/icp_initial_distance must be >= the ICP's max_correspondence_distance");
  }
  if (correlative_max_searches < 0) {
    return Status(StatusCode::kInvalidArgument, "proximity/correlative/max_searches must be >= 0");
  }
  if (!(verify_max_translation_constraint >= 0.0 && verify_max_translation_constraint <= 1.0)) {
    return Status(StatusCode::kInvalidArgument, "proximity/verify/max_translation_constraint must be in [0, 1]");
  }
  if (!(verify_window_translation > 0.0 && verify_window_translation <= 10.0) ||
      !(verify_window_rotation >= 0.0 && verify_window_rotation <= M_PI)) {
    return Status(StatusCode::kInvalidArgument,
                  "proximity/verify/window_translation must be in (0, 10] m and window_rotation in [0, pi] rad");
  }
  Status s = correlative.validate();
  return s.ok() ? icp.validate() : s;
}

namespace {

// Step 6: true if `r` is well constrained, or its pose is the unique correlative peak around it,
// or it stayed within the ambiguity radius of `start` (the pose its ICP started from).
bool verified(const LaserScan2D& merged, const LaserScan2D& scan, const Pose2D& start, const IcpResult& r,
              const ProximityConfig& config, int* ambiguous, std::string* why) {
  if (!(r.translation_constraint < config.verify_max_translation_constraint)) return true;
  const double correction = translationDistance(start, r.transform);
  if (correction <= config.correlative.ambiguity_radius) return true;
  CorrelativeConfig vc = config.correlative;
  vc.window_translation = config.verify_window_translation;
  vc.window_rotation = config.verify_window_rotation;
  CorrelativeResult c;
  const Status s = CorrelativeMatcher(vc).match(merged, scan, r.transform, &c);
  const double off = translationDistance(c.transform, r.transform);
  if (s.ok() && off <= vc.ambiguity_radius && c.ambiguity <= vc.max_ambiguity) return true;
  ++*ambiguous;
  *why = s.ok() ? "ambiguous ICP (translation constraint " + std::to_string(r.translation_constraint) + ", moved " +
                      std::to_string(correction) + " m, correlative peak " + std::to_string(off) +
                      " m from its pose, ambiguity " + std::to_string(c.ambiguity) + ")"
               : "ICP verification: " + s.message();
  return false;
}

// ICP of the new scan against the merged scans from the graph's guess and, depending on the
// correlative mode, from the correlative search's best pose. True when a registration is accepted.
bool registerGroup(const LaserScan2D& merged, const LaserScan2D& scan, const Pose2D& guess,
                   const ProximityConfig& config, int* searches, int* ambiguous, IcpResult* r, bool* correlative,
                   std::string* why) {
  *correlative = false;
  const int mode = *searches < config.correlative_max_searches ? config.correlative.mode : 0;
  if (mode != 2) {
    const Status st = Icp2D(config.icp).align(merged, scan, guess, r);
    if (st.ok() && r->accepted && verified(merged, scan, guess, *r, config, ambiguous, why)) return true;
    if (why->empty()) *why = st.ok() ? r->reason : st.message();
    if (mode == 0) return false;
  }
  CorrelativeResult c;
  ++*searches;
  const Status cs = CorrelativeMatcher(config.correlative).match(merged, scan, guess, &c);
  if (!cs.ok() || !c.matched) {
    *why += (why->empty() ? "" : "; ") + std::string("correlative: ") +
            (cs.ok() ? "no unique match (score " + std::to_string(c.score) + ", ambiguity " +
                          std::to_string(c.ambiguity) + ")"
                    : cs.message());
    return false;
  }
  IcpConfig refine = config.icp;
  refine.initial_correspondence_distance = config.correlative_icp_initial_distance;
  const Status st = Icp2D(refine).align(merged, scan, c.transform, r);
  if (!st.ok() || !r->accepted) {
    *why += (why->empty() ? "" : "; ") + std::string("ICP from the correlative pose: ") +
            (st.ok() ? r->reason : st.message());
    return false;
  }
  std::string unverified;
  if (!verified(merged, scan, c.transform, *r, config, ambiguous, &unverified)) {
    *why += (why->empty() ? "" : "; ") + std::string("from the correlative pose: ") + unverified;
    return false;
  }
  *correlative = true;
  return true;
}

}  // namespace

std::vector<ProximityGroup> proximityGroups(const ProximityInput& in, const ProximityConfig& config) {
  std::set<NodeId> candidates;
  for (const auto& kv : in.poses) {
    if (kv.first == in.new_id || in.stm.count(kv.first)) continue;
    if (translationDistance(kv.second, in.new_pose) <= config.radius) candidates.insert(kv.first);
  }
  std::map<NodeId, std::vector<NodeId>> adj;
  for (const Link& l : in.links) {
    if (!isNeighborLink(l.type) || !candidates.count(l.from) || !candidates.count(l.to)) continue;
    adj[l.from].push_back(l.to);
    adj[l.to].push_back(l.from);
  }
  std::vector<ProximityGroup> groups;
  std::set<NodeId> seen;
  for (NodeId start : candidates) {
    if (!seen.insert(start).second) continue;
    ProximityGroup g;
    std::deque<NodeId> queue{start};
    while (!queue.empty()) {
      const NodeId u = queue.front();
      queue.pop_front();
      g.nodes.push_back(u);
      for (NodeId v : adj[u]) {
        if (seen.insert(v).second) queue.push_back(v);
      }
    }
    std::sort(g.nodes.begin(), g.nodes.end());
    g.distance = 1e300;
    for (NodeId id : g.nodes) {
      const double d = translationDistance(in.poses.at(id), in.new_pose);
      if (d < g.distance) {
        g.distance = d;
        g.nearest = id;
      }
    }
    groups.push_back(g);
  }
  std::stable_sort(groups.begin(), groups.end(),
                   [](const ProximityGroup& a, const ProximityGroup& b) { return a.distance < b.distance; });
  return groups;
}

LaserScan2D mergeGroupScans(const std::vector<NodeId>& nodes, NodeId frame, const std::map<NodeId, Pose2D>& poses,
                            double close_radius, const ScanProvider& scans) {
  std::vector<NodeId> newest_first(nodes.rbegin(), nodes.rend());
  std::sort(newest_first.begin(), newest_first.end(), std::greater<NodeId>());
  std::vector<NodeId> kept;
  for (NodeId id : newest_first) {
    const bool near_kept = std::any_of(kept.begin(), kept.end(), [&](NodeId k) {
      return translationDistance(poses.at(k), poses.at(id)) <= close_radius;
    });
    if (!near_kept && scans && scans(id)) kept.push_back(id);
  }
  LaserScan2D merged;
  const Pose2D frame_inv = poses.at(frame).inverse();
  for (NodeId id : kept) {
    const LaserScan2D* s = scans(id);
    const Pose2D to_frame = frame_inv * poses.at(id);  // points are in the base frame
    for (const auto& p : s->points) merged.points.push_back(to_frame.transformPoint(p.cast<double>()).cast<float>());
    merged.max_range = std::max(merged.max_range, s->max_range);
  }
  return merged;
}

Status alignToLocalMap(const Icp2D& icp, const std::vector<NodeId>& nodes, NodeId frame,
                       const std::map<NodeId, Pose2D>& poses, const ScanProvider& scans, const LaserScan2D& scan,
                       const Pose2D& guess, IcpResult* result) {
  for (NodeId id : nodes) {
    if (!poses.count(id)) {
      return Status(StatusCode::kInvalidArgument, "local map: no pose for node " + std::to_string(id));
    }
  }
  if (!poses.count(frame)) return Status(StatusCode::kInvalidArgument, "local map: no pose for its frame node");
  const LaserScan2D map = mergeGroupScans(nodes, frame, poses, -1.0, scans);
  return icp.align(map, scan, guess, result);
}

Status detectProximity(const ProximityInput& in, const ProximityConfig& config, const ScanProvider& scans,
                       const VisualRegistration& visual, ProximityResult* result) {
  Status st = config.validate();
  if (!st.ok()) return st;
  if (in.new_id == kNoNode || !in.new_pose.isFinite()) {
    return Status(StatusCode::kInvalidArgument, "proximity detection needs the new node's id and a finite pose");
  }
  for (const auto& kv : in.poses) {
    if (!kv.second.isFinite()) {
      return Status(StatusCode::kInvalidArgument, "pose of node " + std::to_string(kv.first) + " is not finite");
    }
  }
  ProximityResult out;
  out.groups = proximityGroups(in, config);
  std::set<NodeId> linked;
  for (const Link& l : in.links) {
    const bool loop = isLoopLink(l.type) || l.type == LinkType::kProximity;
    if (loop && l.from == in.new_id) linked.insert(l.to);
    if (loop && l.to == in.new_id) linked.insert(l.from);
  }
  int searches = 0;
  for (const ProximityGroup& g : out.groups) {
    if (g.distance > config.close_radius) {
      ++out.too_far;
      continue;
    }
    if (std::any_of(g.nodes.begin(), g.nodes.end(), [&](NodeId id) { return linked.count(id) > 0; })) {
      ++out.already_linked;
      continue;
    }
    Link link;
    if (visual && visual(in.new_id, g.nearest, &link)) {
      link.from = in.new_id;
      link.to = g.nearest;
      link.type = LinkType::kVisualProximity;
      out.links.push_back(link);
      continue;
    }
    const LaserScan2D merged = mergeGroupScans(g.nodes, g.nearest, in.poses, config.close_radius, scans);
    const Pose2D guess = in.poses.at(g.nearest).inverse() * in.new_pose;
    IcpResult r;
    bool correlative = false;
    std::string why;
    if (!registerGroup(merged, in.new_scan, guess, config, &searches, &out.ambiguous, &r, &correlative, &why)) {
      ++out.icp_rejected;
      out.rejections.push_back("group of " + std::to_string(g.nearest) + ": " + why);
      continue;
    }
    out.correlative_links += correlative;
    out.links.push_back(Link(g.nearest, in.new_id, LinkType::kProximity, r.transform,
                             r.information)
                            .inverse());
  }
  *result = std::move(out);
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
