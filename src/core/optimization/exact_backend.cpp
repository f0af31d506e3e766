// Exact back end: chordal initialization + sparse Levenberg-Marquardt (CHOLMOD, else Eigen SimplicialLDLT).
// Chordal relaxation (Carlone et al. 2015, 2D): rotations as unconstrained (cos, sin) vectors with
// linear constraints r_j = Rot(theta_ij) r_i, solved in least squares and projected back onto
// SO(2); then translations by linear least squares with the rotations fixed.
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#if SPLAM_HAVE_CHOLMOD
#include <Eigen/CholmodSupport>
#endif
#include <algorithm>
#include <cmath>

#include "optimization/backends.h"
#include "optimization/block_sparse.h"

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

// Variable index of each node (-1 for the root), in a fill-reducing order: AMD on the node graph
// (one vertex per pose, not per scalar), so the 2x2 (chordal) and 3x3 (LM) block systems are
// assembled already permuted and factorized with the natural ordering; one ordering serves all
// three systems instead of an AMD run on each scalar system.
std::vector<int> variables(const Problem& p) {
  const int n = static_cast<int>(p.poses.size());
  std::vector<int> compact(n, -1);
  int k = 0;
  for (int i = 0; i < n; ++i) {
    if (i != p.root) compact[i] = k++;
  }
  if (k == 0) return compact;
  Triplets t;
  for (int v = 0; v < k; ++v) t.emplace_back(v, v, 1.0);
  for (const auto& e : p.edges) {
    const int a = compact[e.i], b = compact[e.j];
    if (a < 0 || b < 0 || a == b) continue;
    t.emplace_back(a, b, 1.0);
    t.emplace_back(b, a, 1.0);
  }
  SpMat pattern(k, k);
  pattern.setFromTriplets(t.begin(), t.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> perm;
  Eigen::AMDOrdering<int>()(pattern, perm);  // perm.indices()(new) = old
  std::vector<int> position(k);
  for (int v = 0; v < k; ++v) position[perm.indices()(v)] = v;
  std::vector<int> var(n, -1);
  for (int i = 0; i < n; ++i) {
    if (compact[i] >= 0) var[i] = position[compact[i]];
  }
  return var;
}

// The sparse Cholesky factorization of the chordal and LM systems (positive definite: the root is
// fixed, LM adds its damping). With CHOLMOD (SuiteSparse), its supernodal LL^T in its own fill-
// reducing order (dense BLAS kernels on the supernodes; on lt16's final 28,193-node, 173,088-link
// graph, a 6-iteration LM solve 23 s with OpenBLAS against 317 s with Eigen); else Eigen's simplicial
// LDL^T, in the order of variables() without a permutation of its own.
template <int UpLo>
using SimplicialFactorization = Eigen::SimplicialLDLT<SpMat, UpLo, Eigen::NaturalOrdering<int>>;
#if SPLAM_HAVE_CHOLMOD
// CHOLMOD for the large systems only: below kCholmodMinRows its setup costs more than it saves
// (splam_bench_planning, 1,002 nodes: 17.2 ms CPU against 5.2 ms with the simplicial LDL^T; the
// local map's safety check solves small systems many times an iteration). Its LL^T needs a
// numerically positive definite matrix; when it fails (a chordal system near singular: seen once in
// the long-term run lt17, at 2,000 nodes), the simplicial LDL^T takes over for that factorization.
constexpr int kCholmodMinRows = 3 * 3000;
template <int UpLo>
class Factorization {
 public:
  Factorization() { cholmod_.cholmod().print = 0; }  // failures are handled here, not printed
  void analyzePattern(const SpMat& m) {
    use_cholmod_ = m.rows() >= kCholmodMinRows;
    if (use_cholmod_) cholmod_.analyzePattern(m);
    else simplicial_.analyzePattern(m);
    simplicial_analyzed_ = !use_cholmod_;
  }
  void factorize(const SpMat& m) {
    fallback_ = !use_cholmod_;
    if (use_cholmod_) {
      cholmod_.factorize(m);
      fallback_ = cholmod_.info() != Eigen::Success;
      if (!fallback_) return;
    }
    if (!simplicial_analyzed_) simplicial_.analyzePattern(m);
    simplicial_analyzed_ = true;
    simplicial_.factorize(m);
  }
  Eigen::ComputationInfo info() const { return fallback_ ? simplicial_.info() : cholmod_.info(); }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const {
    return fallback_ ? Eigen::VectorXd(simplicial_.solve(b)) : Eigen::VectorXd(cholmod_.solve(b));
  }

 private:
  Eigen::CholmodSupernodalLLT<SpMat, UpLo> cholmod_;
  SimplicialFactorization<UpLo> simplicial_;
  bool use_cholmod_ = false, fallback_ = false, simplicial_analyzed_ = false;
};
#else
template <int UpLo>
using Factorization = SimplicialFactorization<UpLo>;
#endif

std::vector<std::pair<int, int>> variablePairs(const Problem& p, const std::vector<int>& var) {
  std::vector<std::pair<int, int>> pairs;
  for (const auto& e : p.edges) pairs.push_back({var[e.i], var[e.j]});
  return pairs;
}

// Solves sum over edges ||x_j - A_e x_i - u_e||^2_{W_e} for 2-vectors x (root fixed at x_root);
// the pattern and its symbolic factorization serve both chordal solves.
class LinearSolver2 {
 public:
  LinearSolver2(const Problem& p, const std::vector<int>& var)
      : p_(p), var_(var), h_(static_cast<int>(p.poses.size()) - 1, variablePairs(p, var)) {
    solver_.analyzePattern(h_.matrix());
  }

  bool solve(const std::vector<Eigen::Matrix2d>& a, const std::vector<Eigen::Vector2d>& u,
             const std::vector<Eigen::Matrix2d>& w, const Eigen::Vector2d& x_root, std::vector<Eigen::Vector2d>* x) {
    h_.setZero();
    Eigen::VectorXd b = Eigen::VectorXd::Zero(h_.size());
    for (size_t e = 0; e < p_.edges.size(); ++e) {
      const int vi = var_[p_.edges[e].i], vj = var_[p_.edges[e].j];
      const Eigen::Matrix2d& A = a[e];
      const Eigen::Matrix2d& W = w[e];
      Eigen::Vector2d c = -u[e];  // residual = x_j - A x_i - u
      if (vi < 0) c -= A * x_root;
      if (vj < 0) c += x_root;
      if (vj >= 0) {
        h_.addDiagonal(vj, W);
        b.segment<2>(2 * vj) -= W * c;
      }
      if (vi >= 0) {
        h_.addDiagonal(vi, A.transpose() * W * A);
        b.segment<2>(2 * vi) += A.transpose() * W * c;
      }
      if (vi >= 0 && vj >= 0 && vi != vj) {
        if (vj > vi) h_.addOffDiagonal(e, vi, -W * A);  // block (j, i)
        else h_.addOffDiagonal(e, vj, -A.transpose() * W);  // block (i, j)
      }
    }
    solver_.factorize(h_.matrix());
    if (solver_.info() != Eigen::Success) return false;
    const Eigen::VectorXd sol = solver_.solve(b);
    if (solver_.info() != Eigen::Success || !sol.allFinite()) return false;
    x->assign(p_.poses.size(), x_root);
    for (size_t i = 0; i < p_.poses.size(); ++i) {
      if (var_[i] >= 0) (*x)[i] = sol.segment<2>(2 * var_[i]);
    }
    return true;
  }

 private:
  const Problem& p_;
  const std::vector<int>& var_;
  BlockSparseLower<2> h_;
  Factorization<Eigen::Lower> solver_;
};

}  // namespace

bool chordalInitialization(const Problem& p, const std::vector<int>& var, Objective objective,
                           bool translations, std::vector<Pose2D>* out) {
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
  LinearSolver2 linear(p, var);
  std::vector<Eigen::Vector2d> cs;
  if (!linear.solve(a, u, w, Eigen::Vector2d(std::cos(root.theta), std::sin(root.theta)), &cs)) {
    return false;
  }
  std::vector<double> theta(p.poses.size());
  for (size_t i = 0; i < cs.size(); ++i) theta[i] = std::atan2(cs[i].y(), cs[i].x());
  theta[p.root] = root.theta;
  if (!translations) {
    *out = p.poses;
    for (size_t i = 0; i < theta.size(); ++i) (*out)[i].theta = theta[i];
    return true;
  }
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
  if (!linear.solve(a, u, w, root.translation(), &t)) return false;
  out->resize(p.poses.size());
  for (size_t i = 0; i < t.size(); ++i) (*out)[i] = Pose2D(t[i].x(), t[i].y(), theta[i]);
  (*out)[p.root] = root;
  return true;
}

bool chordalInitialization(const Problem& p, Objective objective, bool translations, std::vector<Pose2D>* out) {
  if (p.poses.size() < 2) {
    *out = p.poses;
    return true;
  }
  return chordalInitialization(p, variables(p), objective, translations, out);
}

namespace {

// Gauss-Newton system with a fixed sparsity pattern (lower triangle) filled in place.
class NormalEquations {
 public:
  NormalEquations(const Problem& p, const std::vector<int>& var)
      : p_(p), var_(var), h_(static_cast<int>(p.poses.size()) - 1, variablePairs(p, var)) {
    for (int k = 0; k < h_.size(); ++k) diag_.push_back(h_.diagonalIndex(k));
    g_.resize(h_.size());
  }

  /** Fills H = J^T W J and g = J^T W e at `poses`; returns the cost. */
  double build(const std::vector<Pose2D>& poses, Objective objective) {
    h_.setZero();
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
        h_.addDiagonal(a, lin.jacobian_i.transpose() * wi);
        g_.segment<3>(3 * a) += wi.transpose() * lin.error;
      }
      if (b >= 0) {
        h_.addDiagonal(b, lin.jacobian_j.transpose() * wj);
        g_.segment<3>(3 * b) += wj.transpose() * lin.error;
      }
      if (a >= 0 && b >= 0 && a != b) {  // block (max, min): J_max^T W J_min
        if (a > b) h_.addOffDiagonal(k, b, lin.jacobian_i.transpose() * wj);
        else h_.addOffDiagonal(k, a, lin.jacobian_j.transpose() * wi);
      }
    }
    return cost;
  }

  SpMat& hessian() { return h_.matrix(); }
  const Eigen::VectorXd& gradient() const { return g_; }
  const std::vector<int>& diagonal() const { return diag_; }

 private:
  const Problem& p_;
  const std::vector<int>& var_;
  BlockSparseLower<3> h_;
  Eigen::VectorXd g_;
  std::vector<int> diag_;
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
  const std::vector<int> var = variables(problem);
  if (problem.robust_phi <= 0.0 && !config.exact_from_given &&
      !chordalInitialization(problem, var, config.objective, true, &poses)) {
    return Status(StatusCode::kInternal, "chordal initialization failed (singular system)");
  }
  result->iterations = 0;
  if (problem.poses.size() < 2) {
    result->poses = poses;
    return Status::Ok();
  }
  NormalEquations ne(problem, var);
  Factorization<Eigen::Lower> solver;
  solver.analyzePattern(ne.hessian());
  double lambda = 1e-6;
  for (int it = 0; it < config.iterations; ++it) {
    if (config.interrupt && config.interrupt->load()) return Status(StatusCode::kInternal, "interrupted");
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
