#include "splam_mm/core/laser/icp2d.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "laser/point_index.h"

namespace splam_mm {
namespace core {
namespace {

Status invalid(const std::string& m) { return Status(StatusCode::kInvalidArgument, m); }

// Coordinates beyond this (m) are a fault upstream (filterScan keeps scans within kMaxLaserRange of
// the laser, merged local maps add the radius R): their squared distances would overflow a float.
constexpr float kMaxCoordinate = 1e4f;

// The scan's points (already in its base frame, see LaserScan2D); false if any is not finite or
// absurdly far.
bool toBase(const LaserScan2D& scan, std::vector<Eigen::Vector2f>* out) {
  out->clear();
  out->reserve(scan.points.size());
  for (const auto& p : scan.points) {
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxCoordinate) return false;
    out->push_back(p);
  }
  return true;
}

// Unit normal of each reference point from the PCA of its nearest neighbours (zero if unknown).
std::vector<Eigen::Vector2d> computeNormals(const std::vector<Eigen::Vector2f>& pts,
                                            const PointIndex2D& index, int k) {
  std::vector<Eigen::Vector2d> normals(pts.size(), Eigen::Vector2d::Zero());
  for (size_t i = 0; i < pts.size(); ++i) {
    const std::vector<int> nn = index.knn(pts[i], k);
    if (nn.size() < 3) continue;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int j : nn) mean += pts[j].cast<double>();
    mean /= static_cast<double>(nn.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (int j : nn) {
      const Eigen::Vector2d d = pts[j].cast<double>() - mean;
      cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    const Eigen::Vector2d ev = es.eigenvalues();
    if (ev(1) <= 0.0 || ev(0) > 0.25 * ev(1)) continue;  // not line-like: point-to-point
    normals[i] = es.eigenvectors().col(0).normalized();
  }
  return normals;
}

struct Accumulated {
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  Eigen::Vector3d jte = Eigen::Vector3d::Zero();
  double sum_sq = 0.0;
  int matched = 0;
  int rows = 0;
};

// Linearizes point-to-line (point-to-point where no normal) residuals at T for a left
// perturbation (dx, dy, dtheta) in the reference frame.
Accumulated linearize(const std::vector<Eigen::Vector2f>& moving, const std::vector<Eigen::Vector2f>& ref,
                      const std::vector<Eigen::Vector2d>& normals, const PointIndex2D& index,
                      const Pose2D& T, double max_dist) {
  Accumulated acc;
  const float max_sq = static_cast<float>(max_dist * max_dist);
  for (const auto& pm : moving) {
    const Eigen::Vector2d q = T.transformPoint(pm.cast<double>());
    int idx = -1;
    float d2 = 0.f;
    if (!index.nearest(q.cast<float>(), &idx, &d2) || d2 > max_sq) continue;
    ++acc.matched;
    const Eigen::Vector2d r = ref[idx].cast<double>();
    const Eigen::Vector2d dq(-q.y(), q.x());  // d q / d theta
    const Eigen::Vector2d& n = normals[idx];
    if (n.squaredNorm() > 0.5) {
      const Eigen::Vector3d j(n.x(), n.y(), n.dot(dq));
      const double e = n.dot(q - r);
      acc.jtj += j * j.transpose();
      acc.jte += j * e;
      acc.sum_sq += e * e;
      acc.rows += 1;
    } else {
      Eigen::Matrix<double, 2, 3> j;
      j << 1, 0, dq.x(), 0, 1, dq.y();
      const Eigen::Vector2d e = q - r;
      acc.jtj += j.transpose() * j;
      acc.jte += j.transpose() * e;
      acc.sum_sq += e.squaredNorm();
      acc.rows += 2;
    }
  }
  return acc;
}

Eigen::Matrix3d informationOf(const Accumulated& acc, const Pose2D& T, double min_sigma) {
  const double dof = std::max(1, acc.rows - 3);
  const double sigma2 = std::max(acc.sum_sq / dof, min_sigma * min_sigma);
  const Eigen::Matrix3d left = acc.jtj / std::max(1, acc.matched) / sigma2;
  // Left perturbation d = Ad(T) * right perturbation eps: info_right = Ad^T info_left Ad.
  const Eigen::Matrix3d ad = T.adjoint();
  Eigen::Matrix3d info = ad.transpose() * left * ad;
  info = 0.5 * (info + info.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(info);
  Eigen::Vector3d ev = es.eigenvalues();
  const double floor = std::max(1e-4, 1e-9 * ev.maxCoeff());
  for (int i = 0; i < 3; ++i) ev(i) = std::max(ev(i), floor);
  return es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
}

// Smallest eigenvalue of the normal matrix's translation block over its trace (0 if empty). The
// block does not depend on the frame's origin (rotation held fixed), unlike the Schur complement.
double translationConstraint(const Accumulated& acc) {
  const Eigen::Matrix2d t = acc.jtj.topLeftCorner<2, 2>();
  const double trace = t.trace();
  if (!(trace > 0.0)) return 0.0;
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(t).eigenvalues()(0) / trace;
}

}  // namespace

Status IcpConfig::validate() const {
  if (!(correspondence_ratio >= 0.0 && correspondence_ratio <= 1.0)) {
    return invalid("icp/correspondence_ratio must be in [0, 1]");
  }
  if (!(max_correspondence_distance > 0.0)) return invalid("icp/max_correspondence_distance must be > 0");
  if (!(initial_correspondence_distance >= max_correspondence_distance)) {
    return invalid("icp/initial_correspondence_distance must be >= icp/max_correspondence_distance");
  }
  if (max_iterations < 1) return invalid("icp/iterations must be >= 1");
  if (!(epsilon > 0.0)) return invalid("icp/epsilon must be > 0");
  if (min_points < 3) return invalid("icp/min_points must be >= 3");
  if (!(max_translation >= 0.0) || !(max_rotation >= 0.0)) {
    return invalid("icp/max_translation and icp/max_rotation must be >= 0");
  }
  if (normal_neighbors < 3) return invalid("icp/normal_neighbors must be >= 3");
  if (!(min_sigma > 0.0)) return invalid("icp/min_sigma must be > 0");
  if (!(information_scale > 0.0 && std::isfinite(information_scale))) {
    return invalid("icp/information_scale must be finite and > 0");
  }
  return Status::Ok();
}

Status Icp2D::align(const LaserScan2D& reference, const LaserScan2D& moving, const Pose2D& guess,
                    IcpResult* result) const {
  const Status cs = config_.validate();
  if (!cs.ok()) return cs;
  if (!guess.isFinite()) return invalid("ICP guess is not finite");
  std::vector<Eigen::Vector2f> ref, mov;
  if (!toBase(reference, &ref)) return invalid("reference scan has NaN/Inf or farther than 10 km points");
  if (!toBase(moving, &mov)) return invalid("moving scan has NaN/Inf or farther than 10 km points");
  if (static_cast<int>(ref.size()) < config_.min_points || static_cast<int>(mov.size()) < config_.min_points) {
    return invalid("ICP needs at least " + std::to_string(config_.min_points) + " points per scan (got " +
                   std::to_string(ref.size()) + " and " + std::to_string(mov.size()) + ")");
  }
  const PointIndex2D index(ref);
  const std::vector<Eigen::Vector2d> normals = computeNormals(ref, index, config_.normal_neighbors);

  IcpResult out;
  Pose2D T = guess;
  Pose2D last = guess, before_last = guess;
  double dist = config_.initial_correspondence_distance;
  for (int it = 0; it < config_.max_iterations; ++it) {
    out.iterations = it + 1;
    const bool final_distance = dist <= config_.max_correspondence_distance * (1.0 + 1e-9);
    const Accumulated acc = linearize(mov, ref, normals, index, T, dist);
    if (acc.matched < 3) break;
    // Damping keeps degenerate directions (corridors) at the guess instead of sliding along them.
    const double damping = 1e-2 * acc.jtj.trace() / 3.0 + 1e-9;
    const Eigen::Matrix3d h = acc.jtj + damping * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d delta = -h.ldlt().solve(acc.jte);
    if (!delta.allFinite()) break;
    T = Pose2D(delta.x(), delta.y(), delta.z()) * T;
    // Converged on a small step, or on a 2-cycle between two correspondence sets (hard matching
    // distances make the objective piecewise): the pose two iterations ago is (nearly) the same.
    const bool small = delta.head<2>().norm() < config_.epsilon && std::abs(delta.z()) < config_.epsilon;
    const bool cycle = it >= 2 && translationDistance(T, before_last) < config_.epsilon &&
                       angleDistance(T, before_last) < config_.epsilon;
    before_last = last;
    last = T;
    if (final_distance && (small || cycle)) {
      out.converged = true;
      break;
    }
    dist = std::max(config_.max_correspondence_distance, dist * 0.7);
  }

  const Accumulated fin = linearize(mov, ref, normals, index, T, config_.max_correspondence_distance);
  out.correspondences = fin.matched;
  out.correspondence_ratio = static_cast<double>(fin.matched) / static_cast<double>(mov.size());
  out.rmse = fin.rows > 0 ? std::sqrt(fin.sum_sq / fin.rows) : 0.0;
  out.translation_constraint = translationConstraint(fin);
  out.transform = out.converged ? T : guess;
  out.information = config_.information_scale * informationOf(fin, T, config_.min_sigma);
  const Pose2D correction = guess.inverse() * T;
  if (!out.converged) {
    out.reason = "ICP did not converge in " + std::to_string(config_.max_iterations) + " iterations";
  } else if (out.correspondence_ratio < config_.correspondence_ratio) {
    out.reason = "correspondence ratio " + std::to_string(out.correspondence_ratio) + " < " +
                 std::to_string(config_.correspondence_ratio);
  } else if (config_.max_translation > 0.0 && correction.norm() > config_.max_translation) {
    out.reason = "ICP correction " + std::to_string(correction.norm()) + " m exceeds icp/max_translation";
  } else if (config_.max_rotation > 0.0 && std::abs(correction.theta) > config_.max_rotation) {
    out.reason = "ICP correction " + std::to_string(correction.theta) + " rad exceeds icp/max_rotation";
  } else if (!out.information.allFinite()) {
    out.reason = "ICP information is not finite";
  } else {
    out.accepted = true;
  }
  *result = out;
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
