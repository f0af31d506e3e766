// Exact back end: chordal initialization + sparse Levenberg-Marquardt (Eigen SimplicialLDLT).
// Chordal relaxation (Carlone et al. 2015, 2D): rotations as unconstrained (cos, sin) vectors with
// linear constraints r_j = Rot(theta_ij) r_i, solved in least squares and projected back onto
// SO(2); then translations by linear least squares with the rotations fixed.
#include <Eigen/SparseCholesky>
#include <array>
#include <algorithm>
#include <cmath>

#include "optimization/backends.h"

namespace splam_mm {
namespace core {
namespace optimization {
namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Triplets = std::vector<Eigen::Triplet<double>>;

Eigen::Matrix2d rot(double a) {
  Eigen::Matrix2d r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return r;
}

// Variable index of each node (-1 for the root).
std::vector<int> variables(const Problem& p) {
  std::vector<int> var(p.poses.size(), -1);
  int k = 0;
  for (int i = 0; i < static_cast<int>(p.poses.size()); ++i) {
    if (i != p.root) var[i] = k++;
  }
  return var;
}

void addBlock(Triplets* t, int r0, int c0, const Eigen::Matrix2d& b) {
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) t->emplace_back(r0 + r, c0 + c, b(r, c));
}

// Solves sum over edges ||x_j - A_e x_i - u_e||^2_{W_e} for 2-vectors x (root fixed at x_root).
bool solveLinear2(const Problem& p, const std::vector<int>& var, const std::vector<Eigen::Matrix2d>& a,
                  const std::vector<Eigen::Vector2d>& u, const std::vector<Eigen::Matrix2d>& w,
                  const Eigen::Vector2d& x_root, std::vector<Eigen::Vector2d>* x) {
  const int n = static_cast<int>(p.poses.size()) - 1;
  Triplets t;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * n);
  for (size_t e = 0; e < p.edges.size(); ++e) {
    const int vi = var[p.edges[e].i], vj = var[p.edges[e].j];
    const Eigen::Matrix2d& A = a[e];
    const Eigen::Matrix2d& W = w[e];
    // residual = x_j - A x_i - u
    Eigen::Vector2d c = -u[e];
    if (vi < 0) c -= A * x_root;
    if (vj < 0) c += x_root;
    if (vj >= 0) {
      addBlock(&t, 2 * vj, 2 * vj, W);
      b.segment<2>(2 * vj) -= W * c;
    }
    if (vi >= 0) {
      addBlock(&t, 2 * vi, 2 * vi, A.transpose() * W * A);
      b.segment<2>(2 * vi) += A.transpose() * W * c;
    }
    if (vi >= 0 && vj >= 0) {
      addBlock(&t, 2 * vj, 2 * vi, -W * A);
      addBlock(&t, 2 * vi, 2 * vj, -A.transpose() * W);
    }
  }
  SpMat h(2 * n, 2 * n);
  h.setFromTriplets(t.begin(), t.end());
  Eigen::SimplicialLDLT<SpMat> solver(h);
  if (solver.info() != Eigen::Success) return false;
  const Eigen::VectorXd sol = solver.solve(b);
  if (solver.info() != Eigen::Success || !sol.allFinite()) return false;
  x->assign(p.poses.size(), x_root);
  for (size_t i = 0; i < p.poses.size(); ++i) {
    if (var[i] >= 0) (*x)[i] = sol.segment<2>(2 * var[i]);
  }
  return true;
}

bool chordalInitialization(const Problem& p, Objective objective, std::vector<Pose2D>* out) {
  const std::vector<int> var = variables(p);
  const size_t m = p.edges.size();
  std::vector<Eigen::Matrix2d> a(m), w(m);
  std::vector<Eigen::Vector2d> u(m, Eigen::Vector2d::Zero());
  for (size_t e = 0; e < m; ++e) {
    const Link& l = *p.edges[e].link;
    double tau, kappa;
    sesyncWeights(l.information, &tau, &kappa);
    a[e] = rot(l.transform.theta);  // (c, s) of R_i R_ij is Rot(theta_ij) applied to (c_i, s_i)
    w[e] = (objective == Objective::kIsotropic ? kappa : l.information(2, 2)) * Eigen::Matrix2d::Identity();
  }
  const Pose2D& root = p.poses[p.root];
  std::vector<Eigen::Vector2d> cs;
  if (!solveLinear2(p, var, a, u, w, Eigen::Vector2d(std::cos(root.theta), std::sin(root.theta)), &cs)) {
    return false;
  }
  std::vector<double> theta(p.poses.size());
  for (size_t i = 0; i < cs.size(); ++i) theta[i] = std::atan2(cs[i].y(), cs[i].x());
  theta[p.root] = root.theta;
  for (size_t e = 0; e < m; ++e) {
    const Link& l = *p.edges[e].link;
    const Eigen::Matrix2d ri = rot(theta[p.edges[e].i]);
    a[e] = Eigen::Matrix2d::Identity();
    u[e] = ri * l.transform.translation();
    double tau, kappa;
    sesyncWeights(l.information, &tau, &kappa);
    const Eigen::Matrix2d g = ri * rot(l.transform.theta);  // chi2: e_t = g^T (t_j - t_i - u)
    const Eigen::Matrix2d f = objective == Objective::kChi2NodeFrame ? ri : g;
    w[e] = objective == Objective::kIsotropic ? Eigen::Matrix2d(tau * Eigen::Matrix2d::Identity())
                                              : Eigen::Matrix2d(f * l.information.topLeftCorner<2, 2>() * f.transpose());
  }
  std::vector<Eigen::Vector2d> t;
  if (!solveLinear2(p, var, a, u, w, root.translation(), &t)) return false;
  out->resize(p.poses.size());
  for (size_t i = 0; i < t.size(); ++i) (*out)[i] = Pose2D(t[i].x(), t[i].y(), theta[i]);
  (*out)[p.root] = root;
  return true;
}

// Gauss-Newton system with a fixed sparsity pattern (lower triangle) filled in place.
class NormalEquations {
 public:
  NormalEquations(const Problem& p, const std::vector<int>& var) : p_(p), var_(var) {
    const int n = 3 * (static_cast<int>(p.poses.size()) - 1);
    Triplets t;
    for (int v = 0; v < n / 3; ++v) addPattern(&t, v, v);
    for (const auto& e : p.edges) {
      const int a = var[e.i], b = var[e.j];
      if (a >= 0 && b >= 0 && a != b) addPattern(&t, std::max(a, b), std::min(a, b));
    }
    h_.resize(n, n);
    h_.setFromTriplets(t.begin(), t.end());
    h_.makeCompressed();
    for (int k = 0; k < n; ++k) diag_.push_back(index(k, k));
    blocks_.resize(p.edges.size());
    for (size_t e = 0; e < p.edges.size(); ++e) {
      const int a = var[p.edges[e].i], b = var[p.edges[e].j];
      if (a < 0 || b < 0 || a == b) continue;
      const int hi = std::max(a, b), lo = std::min(a, b);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) blocks_[e][3 * r + c] = index(3 * hi + r, 3 * lo + c);
    }
    g_.resize(n);
  }

  /** Fills H = J^T W J and g = J^T W e at `poses`; returns the cost. */
  double build(const std::vector<Pose2D>& poses, Objective objective) {
    std::fill(h_.valuePtr(), h_.valuePtr() + h_.nonZeros(), 0.0);
    g_.setZero();
    double cost = 0.0;
    for (size_t k = 0; k < p_.edges.size(); ++k) {
      const auto& e = p_.edges[k];
      const EdgeLinearization lin = linearizeEdge(*e.link, poses[e.i], poses[e.j], objective);
      const double c = lin.cost();
      const bool robust = e.robust && p_.robust_phi > 0.0;
      cost += robust ? dcsCost(c, p_.robust_phi) : c;
      const double w = robust ? dcsWeight(c, p_.robust_phi) : 1.0;  // IRLS weight rho'(c)
      const int a = var_[e.i], b = var_[e.j];
      const Eigen::Matrix3d wi = w * lin.omega * lin.jacobian_i, wj = w * lin.omega * lin.jacobian_j;
      if (a >= 0) {
        addDiag(a, lin.jacobian_i.transpose() * wi);
        g_.segment<3>(3 * a) += wi.transpose() * lin.error;
      }
      if (b >= 0) {
        addDiag(b, lin.jacobian_j.transpose() * wj);
        g_.segment<3>(3 * b) += wj.transpose() * lin.error;
      }
      if (a >= 0 && b >= 0 && a != b) {
        const Eigen::Matrix3d off = a > b ? Eigen::Matrix3d(lin.jacobian_i.transpose() * wj)
                                          : Eigen::Matrix3d(lin.jacobian_j.transpose() * wi);
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) h_.valuePtr()[blocks_[k][3 * r + c]] += off(r, c);
      }
    }
    return cost;
  }

  SpMat& hessian() { return h_; }
  const Eigen::VectorXd& gradient() const { return g_; }
  const std::vector<int>& diagonal() const { return diag_; }

 private:
  static void addPattern(Triplets* t, int hi, int lo) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (hi != lo || r >= c) t->emplace_back(3 * hi + r, 3 * lo + c, 0.0);
  }
  int index(int row, int col) const {
    const int* inner = h_.innerIndexPtr();
    const int begin = h_.outerIndexPtr()[col], end = h_.outerIndexPtr()[col + 1];
    return static_cast<int>(std::lower_bound(inner + begin, inner + end, row) - inner);
  }
  void addDiag(int v, const Eigen::Matrix3d& m) {
    for (int c = 0; c < 3; ++c)
      for (int r = c; r < 3; ++r) h_.coeffRef(3 * v + r, 3 * v + c) += m(r, c);
  }

  const Problem& p_;
  const std::vector<int>& var_;
  SpMat h_;
  Eigen::VectorXd g_;
  std::vector<int> diag_;
  std::vector<std::array<int, 9>> blocks_;
};

std::vector<Pose2D> applyStep(const std::vector<Pose2D>& poses, const std::vector<int>& var,
                              const Eigen::VectorXd& dx) {
  std::vector<Pose2D> out = poses;
  for (size_t i = 0; i < poses.size(); ++i) {
    if (var[i] < 0) continue;
    const Eigen::Vector3d d = dx.segment<3>(3 * var[i]);
    out[i] = Pose2D(poses[i].x + d(0), poses[i].y + d(1), poses[i].theta + d(2));
  }
  return out;
}

double totalCost(const Problem& p, const std::vector<Pose2D>& poses, Objective objective) {
  double sum = 0.0;
  for (const auto& e : p.edges) {
    const double c = edgeCost(*e.link, poses[e.i], poses[e.j], objective);
    sum += e.robust && p.robust_phi > 0.0 ? dcsCost(c, p.robust_phi) : c;
  }
  return sum;
}

}  // namespace

Status runExact(const Problem& problem, const OptimizerConfig& config, BackendResult* result) {
  std::vector<Pose2D> poses = problem.poses;  // the robust stage starts from the given guess
  if (problem.robust_phi <= 0.0 && !chordalInitialization(problem, config.objective, &poses)) {
    return Status(StatusCode::kInternal, "chordal initialization failed (singular system)");
  }
  result->iterations = 0;
  if (problem.poses.size() < 2) {
    result->poses = poses;
    return Status::Ok();
  }
  const std::vector<int> var = variables(problem);
  NormalEquations ne(problem, var);
  Eigen::SimplicialLDLT<SpMat, Eigen::Lower> solver;
  solver.analyzePattern(ne.hessian());
  double lambda = 1e-6;
  for (int it = 0; it < config.iterations; ++it) {
    result->iterations = it + 1;
    const double cost = ne.build(poses, config.objective);
    const std::vector<double> diag0 = [&] {
      std::vector<double> d;
      for (int k : ne.diagonal()) d.push_back(ne.hessian().valuePtr()[k]);
      return d;
    }();
    bool improved = false;
    double new_cost = cost;
    while (lambda < 1e12) {
      for (size_t k = 0; k < diag0.size(); ++k) {
        ne.hessian().valuePtr()[ne.diagonal()[k]] = diag0[k] + lambda * std::max(diag0[k], 1e-9);
      }
      solver.factorize(ne.hessian());
      if (solver.info() == Eigen::Success) {
        const Eigen::VectorXd dx = solver.solve(-ne.gradient());
        if (dx.allFinite()) {
          std::vector<Pose2D> cand = applyStep(poses, var, dx);
          new_cost = totalCost(problem, cand, config.objective);
          if (new_cost <= cost) {
            poses.swap(cand);
            improved = true;
            lambda = std::max(lambda / 10.0, 1e-12);
            break;
          }
        }
      }
      lambda *= 10.0;
    }
    if (!improved || cost - new_cost <= config.epsilon * std::max(cost, 1e-12)) break;
  }
  result->poses = poses;
  return Status::Ok();
}

}  // namespace optimization
}  // namespace core
}  // namespace splam_mm
