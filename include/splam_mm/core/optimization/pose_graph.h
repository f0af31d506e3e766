// PoseGraph2D and its error terms: the plain data the optimizers work on.
//
// Two objectives over the poses X_i = (t_i, theta_i), each with analytic Jacobians for an additive
// update of (x, y, theta) of each pose (the g2o VertexSE2 convention):
//  - chi2 (g2o): e_ij = toVector(Z_ij^-1 * X_i^-1 * X_j), cost = sum e^T Omega e.
//  - chi2_node_frame: the same with the translation error in node i's frame instead of the
//    measurement's, e_t = R_i^T (t_j - t_i) - t_ij (Ceres' pose_graph_2d residual); differs from
//    chi2 only for anisotropic translation information. The best known minima quoted for the
//    SE-Sync benchmark files (issue 4) are minima of this one.
//  - isotropic (SE-Sync): cost = sum kappa ||R_j - R_i R_ij||_F^2 + tau ||t_j - t_i - R_i t_ij||^2,
//    kappa = Omega(2,2), tau = 2 / trace(Omega_tt^-1) (SE-Sync's reading of g2o information);
//    written as e = [sqrt(tau) (R_i^T (t_j - t_i) - t_ij); sqrt(8 kappa) sin(d/2)] with
//    d = theta_j - theta_i - theta_ij (||R(a) - R(b)||_F^2 = 8 sin^2((a - b) / 2)), Omega = I.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/memory/graph.h"
#include "splam_mm/core/memory/link.h"

namespace splam_mm {
namespace core {

struct PoseGraph2D {
  std::map<NodeId, Pose2D> poses;
  /** Each constraint once; Link::transform is the measurement Z_ij (pose of `to` in `from`). */
  std::vector<Link> links;

  static PoseGraph2D fromSnapshot(const GraphSnapshot& snapshot);
};

enum class Objective { kChi2, kChi2NodeFrame, kIsotropic };
const char* objectiveName(Objective objective);
/** "chi2", "chi2_node_frame" or "isotropic"; false otherwise. */
bool parseObjective(const std::string& name, Objective* objective);

/** Residual, Jacobians w.r.t. (x, y, theta) of X_i and X_j, and the weight of one link. */
struct EdgeLinearization {
  Eigen::Vector3d error = Eigen::Vector3d::Zero();
  Eigen::Matrix3d jacobian_i = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d jacobian_j = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d omega = Eigen::Matrix3d::Identity();
  double cost() const { return error.dot(omega * error); }
};

EdgeLinearization linearizeEdge(const Link& link, const Pose2D& xi, const Pose2D& xj, Objective objective);
/** Only the error and weight (no Jacobians). */
double edgeCost(const Link& link, const Pose2D& xi, const Pose2D& xj, Objective objective);
/** SE-Sync's tau (translation) and kappa (rotation) weights of a link. */
void sesyncWeights(const Eigen::Matrix3d& information, double* tau, double* kappa);

/** Sum of edge costs over the links whose two ends have poses (others are skipped). */
double totalCost(const PoseGraph2D& graph, Objective objective);
inline double chi2(const PoseGraph2D& g) { return totalCost(g, Objective::kChi2); }
inline double sesyncCost(const PoseGraph2D& g) { return totalCost(g, Objective::kIsotropic); }
inline double chi2NodeFrame(const PoseGraph2D& g) { return totalCost(g, Objective::kChi2NodeFrame); }

/** A usable constraint: distinct ends, finite transform, symmetric positive-definite information.
 *  Unlike Link::isValid, id 0 is allowed (pose-graph files number vertices from 0). */
bool isValidConstraint(const Link& link, std::string* why = nullptr);

/** Every link a valid constraint and every pose finite; the first problem found otherwise
 *  (kInvalidArgument naming the link). Links to ids without a pose are allowed (dangling). */
Status validateGraph(const PoseGraph2D& graph);

/** Absolute trajectory error: RMSE (m) of positions after the least-squares SE(2) alignment of the
 *  estimate onto the truth, over the ids present in both. */
double absoluteTrajectoryError(const std::map<NodeId, Pose2D>& estimate, const std::map<NodeId, Pose2D>& truth,
                               size_t* matched = nullptr);

}  // namespace core
}  // namespace splam_mm
