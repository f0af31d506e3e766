#include "splam_mm/core/optimization/pose_graph.h"

#include <Eigen/LU>
#include <cmath>

namespace splam_mm {
namespace core {

PoseGraph2D PoseGraph2D::fromSnapshot(const GraphSnapshot& snapshot) {
  PoseGraph2D g;
  for (const auto& kv : snapshot.nodes) g.poses[kv.first] = kv.second.pose;
  g.links = snapshot.links;
  return g;
}

const char* objectiveName(Objective objective) {
  switch (objective) {
    case Objective::kChi2: return "chi2";
    case Objective::kChi2NodeFrame: return "chi2_node_frame";
    case Objective::kIsotropic: return "isotropic";
  }
  return "unknown";
}

bool parseObjective(const std::string& name, Objective* objective) {
  for (Objective o : {Objective::kChi2, Objective::kChi2NodeFrame, Objective::kIsotropic}) {
    if (name == objectiveName(o)) {
      *objective = o;
      return true;
    }
  }
  return false;
}

void sesyncWeights(const Eigen::Matrix3d& information, double* tau, double* kappa) {
  const Eigen::Matrix2d tt = information.topLeftCorner<2, 2>();
  *tau = 2.0 / tt.inverse().trace();
  *kappa = information(2, 2);
}

namespace {

Eigen::Matrix2d rot(double a) {
  Eigen::Matrix2d r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return r;
}

// d(R(a)^T)/da
Eigen::Matrix2d drotT(double a) {
  Eigen::Matrix2d r;
  r << -std::sin(a), std::cos(a), -std::cos(a), -std::sin(a);
  return r;
}

}  // namespace

EdgeLinearization linearizeEdge(const Link& link, const Pose2D& xi, const Pose2D& xj, Objective objective) {
  EdgeLinearization out;
  const Pose2D& z = link.transform;
  const Eigen::Vector2d dt = xj.translation() - xi.translation();
  const Eigen::Matrix2d ri_t = rot(xi.theta).transpose();
  const double dtheta = normalizeAngle(xj.theta - xi.theta - z.theta);
  if (objective != Objective::kIsotropic) {
    const Eigen::Matrix2d rz_t =
        objective == Objective::kChi2 ? Eigen::Matrix2d(rot(z.theta).transpose()) : Eigen::Matrix2d::Identity();
    out.error.head<2>() = rz_t * (ri_t * dt - z.translation());
    out.error(2) = dtheta;
    out.jacobian_i.topLeftCorner<2, 2>() = -rz_t * ri_t;
    out.jacobian_i.block<2, 1>(0, 2) = rz_t * drotT(xi.theta) * dt;
    out.jacobian_j.topLeftCorner<2, 2>() = rz_t * ri_t;
    out.jacobian_i(2, 2) = -1.0;
    out.jacobian_j(2, 2) = 1.0;
    out.omega = link.information;
  } else {
    double tau, kappa;
    sesyncWeights(link.information, &tau, &kappa);
    const double st = std::sqrt(tau), sk = std::sqrt(8.0 * kappa);
    out.error.head<2>() = st * (ri_t * dt - z.translation());
    out.error(2) = sk * std::sin(0.5 * dtheta);
    out.jacobian_i.topLeftCorner<2, 2>() = -st * ri_t;
    out.jacobian_i.block<2, 1>(0, 2) = st * drotT(xi.theta) * dt;
    out.jacobian_j.topLeftCorner<2, 2>() = st * ri_t;
    const double dr = 0.5 * sk * std::cos(0.5 * dtheta);
    out.jacobian_i(2, 2) = -dr;
    out.jacobian_j(2, 2) = dr;
    out.omega = Eigen::Matrix3d::Identity();
  }
  return out;
}

double edgeCost(const Link& link, const Pose2D& xi, const Pose2D& xj, Objective objective) {
  const Eigen::Vector2d dt = xj.translation() - xi.translation();
  const Eigen::Vector2d local = rot(xi.theta).transpose() * dt - link.transform.translation();
  const double dtheta = normalizeAngle(xj.theta - xi.theta - link.transform.theta);
  if (objective != Objective::kIsotropic) {
    Eigen::Vector3d e;
    e.head<2>() = objective == Objective::kChi2 ? Eigen::Vector2d(rot(link.transform.theta).transpose() * local) : local;
    e(2) = dtheta;
    return e.dot(link.information * e);
  }
  double tau, kappa;
  sesyncWeights(link.information, &tau, &kappa);
  const double s = std::sin(0.5 * dtheta);
  return tau * local.squaredNorm() + 8.0 * kappa * s * s;
}

double totalCost(const PoseGraph2D& graph, Objective objective) {
  double sum = 0.0;
  for (const Link& l : graph.links) {
    auto a = graph.poses.find(l.from), b = graph.poses.find(l.to);
    if (a == graph.poses.end() || b == graph.poses.end()) continue;
    sum += edgeCost(l, a->second, b->second, objective);
  }
  return sum;
}

bool isValidConstraint(const Link& link, std::string* why) {
  if (link.from == link.to) {
    if (why) *why = "link from a node to itself";
    return false;
  }
  Link copy = link;  // Link::isValid reserves id 0 (kNoNode): check the rest with placeholder ids
  copy.from = 1;
  copy.to = 2;
  return copy.isValid(why);
}

Status validateGraph(const PoseGraph2D& graph) {
  for (const auto& kv : graph.poses) {
    if (!kv.second.isFinite()) {
      return Status(StatusCode::kInvalidArgument, "pose of node " + std::to_string(kv.first) + " is not finite");
    }
  }
  for (size_t i = 0; i < graph.links.size(); ++i) {
    const Link& l = graph.links[i];
    std::string why;
    if (!isValidConstraint(l, &why)) {
      return Status(StatusCode::kInvalidArgument, "link " + std::to_string(l.from) + " -> " +
                                                      std::to_string(l.to) + ": " + why);
    }
  }
  return Status::Ok();
}

double absoluteTrajectoryError(const std::map<NodeId, Pose2D>& estimate, const std::map<NodeId, Pose2D>& truth,
                               size_t* matched) {
  std::vector<Eigen::Vector2d> p, q;  // estimate, truth
  for (const auto& kv : estimate) {
    auto it = truth.find(kv.first);
    if (it == truth.end()) continue;
    p.push_back(kv.second.translation());
    q.push_back(it->second.translation());
  }
  if (matched) *matched = p.size();
  if (p.empty()) return 0.0;
  Eigen::Vector2d mp = Eigen::Vector2d::Zero(), mq = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < p.size(); ++i) {
    mp += p[i];
    mq += q[i];
  }
  mp /= p.size();
  mq /= q.size();
  // Rotation angle maximizing sum q'^T R p' (2D Horn / Umeyama without scale).
  double sxx = 0.0, sxy = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d a = p[i] - mp, b = q[i] - mq;
    sxx += a.dot(b);
    sxy += a.x() * b.y() - a.y() * b.x();
  }
  const Eigen::Matrix2d r = rot(std::atan2(sxy, sxx));
  double sum = 0.0;
  for (size_t i = 0; i < p.size(); ++i) sum += (r * (p[i] - mp) + mq - q[i]).squaredNorm();
  return std::sqrt(sum / p.size());
}

}  // namespace core
}  // namespace splam_mm
