#include "splam_mm/core/memory/link.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace splam_mm {
namespace core {

const char* linkTypeName(LinkType type) {
  switch (type) {
    case LinkType::kNeighbor: return "neighbor";
    case LinkType::kNeighborMerged: return "neighbor_merged";
    case LinkType::kLoopClosure: return "loop_closure";
    case LinkType::kVisualProximity: return "visual_proximity";
    case LinkType::kProximity: return "proximity";
    case LinkType::kTemporary: return "temporary";
  }
  return "unknown";
}

bool isNeighborLink(LinkType type) {
  return type == LinkType::kNeighbor || type == LinkType::kNeighborMerged;
}

bool isLoopLink(LinkType type) {
  return type == LinkType::kLoopClosure || type == LinkType::kVisualProximity;
}

Link::Link(NodeId from_in, NodeId to_in, LinkType type_in, const Pose2D& transform_in,
           const Eigen::Matrix3d& information_in)
    : from(from_in), to(to_in), type(type_in), transform(transform_in), information(information_in) {}

Link Link::inverse() const {
  // Covariance of the inverse: Ad * Sigma * Ad^T  =>  information: Ad^-T * Lambda * Ad^-1.
  const Eigen::Matrix3d ad_inv = transform.adjoint().inverse();
  Eigen::Matrix3d info = ad_inv.transpose() * information * ad_inv;
  info = 0.5 * (info + info.transpose());
  return Link(to, from, type, transform.inverse(), info);
}

bool Link::isValid(std::string* why) const {
  auto fail = [why](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (from == kNoNode || to == kNoNode || from == to) return fail("link needs two distinct node ids");
  if (!transform.isFinite()) return fail("link transform is not finite");
  if (!information.allFinite()) return fail("link information is not finite");
  if ((information - information.transpose()).cwiseAbs().maxCoeff() >
      1e-9 * (1.0 + information.cwiseAbs().maxCoeff())) {
    return fail("link information is not symmetric");
  }
  Eigen::LLT<Eigen::Matrix3d> llt(information);
  if (llt.info() != Eigen::Success) return fail("link information is not positive definite");
  return true;
}

Link composeLinks(const Link& a, const Link& b, LinkType type) {
  const Eigen::Matrix3d ad_inv = b.transform.adjoint().inverse();
  const Eigen::Matrix3d cov = ad_inv * a.information.inverse() * ad_inv.transpose() + b.information.inverse();
  Eigen::Matrix3d info = cov.inverse();
  info = 0.5 * (info + info.transpose());
  return Link(a.from, b.to, type, a.transform * b.transform, info);
}

Link fuseLinks(const Link& a, const Link& b) {
  const Pose2D d = a.transform.inverse() * b.transform;
  const Eigen::Vector3d v(d.x, d.y, d.theta);
  Eigen::Matrix3d info = a.information + b.information;
  info = 0.5 * (info + info.transpose());
  const Eigen::Vector3d delta = info.ldlt().solve(b.information * v);
  return Link(a.from, a.to, a.type, a.transform * Pose2D(delta.x(), delta.y(), delta.z()), info);
}

}  // namespace core
}  // namespace splam_mm
