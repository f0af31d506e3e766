// Link: an edge of the pose graph.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "splam_mm/core/geometry/pose2d.h"

namespace splam_mm {
namespace core {

using NodeId = int64_t;  // unique, increasing over the life of a database; 0 is "no node"
using MapId = int32_t;   // one per session
constexpr NodeId kNoNode = 0;

// The stored integer values are part of the LTM schema: append only, never renumber.
enum class LinkType : uint8_t {
  kNeighbor = 0,          // consecutive nodes (odometry, refined by ICP)
  kNeighborMerged = 1,    // created by graph reduction (DESIGN.md §5); never merged again
  kLoopClosure = 2,       // appearance loop closure, verified by visual registration
  kVisualProximity = 3,   // proximity detection through visual registration
  kProximity = 4,         // proximity detection through laser ICP
  kTemporary = 5,         // added by the topological planner, never stored in LTM
};
constexpr int kLinkTypeCount = 6;

const char* linkTypeName(LinkType type);
bool isNeighborLink(LinkType type);  // kNeighbor or kNeighborMerged
/** Loop closure or visual proximity: the links graph reduction merges through. */
bool isLoopLink(LinkType type);

struct Link {
  NodeId from = kNoNode;
  NodeId to = kNoNode;
  LinkType type = LinkType::kNeighbor;
  /** Pose of `to` in the frame of `from` (m, rad). */
  Pose2D transform;
  /** Information (inverse covariance) of `transform` for a right perturbation (x, y, theta). */
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();

  Link() = default;
  Link(NodeId from_in, NodeId to_in, LinkType type_in, const Pose2D& transform_in,
       const Eigen::Matrix3d& information_in = Eigen::Matrix3d::Identity());

  /** The same constraint seen from `to`: ids swapped, transform inverted, information moved by
   *  the SE(2) adjoint, so that inverse().inverse() equals the original. */
  Link inverse() const;
  /** Finite transform and a symmetric positive-definite information matrix. */
  bool isValid(std::string* why = nullptr) const;
};

/** A link's identity from one graph snapshot to the next: its ends, the smaller id first (a link
 *  can come back from LTM expressed from its other end: lt18 found the warm check's trusted and
 *  left-out sets missing such links), and its type. */
struct LinkKey {
  NodeId from = kNoNode, to = kNoNode;  // from <= to when made by of()
  LinkType type = LinkType::kNeighbor;
  static LinkKey of(const Link& l) {
    return l.from <= l.to ? LinkKey{l.from, l.to, l.type} : LinkKey{l.to, l.from, l.type};
  }
  bool operator<(const LinkKey& o) const {
    return from != o.from ? from < o.from : to != o.to ? to < o.to : static_cast<int>(type) < static_cast<int>(o.type);
  }
  bool operator==(const LinkKey& o) const { return from == o.from && to == o.to && type == o.type; }
};

/** Chains a (x -> y) and b (y -> z) into a link x -> z of `type`; covariances add to first order:
 *  Sigma = Ad(b)^-1 Sigma_a Ad(b)^-T + Sigma_b. */
Link composeLinks(const Link& a, const Link& b, LinkType type);

/** Two independent estimates a and b of the same constraint (same from/to) fused to first order
 *  around a: delta = (Omega_a + Omega_b)^-1 Omega_b log(a^-1 b), transform a * exp(delta),
 *  information Omega_a + Omega_b; a's ids and type. */
Link fuseLinks(const Link& a, const Link& b);

}  // namespace core
}  // namespace splam_mm
