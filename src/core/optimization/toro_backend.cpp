// TORO-style back end: tree parameterization + SGD (Grisetti, Stachniss, Grzonka, Burgard 2007),
// the 2D variant: each node's parameter is its pose minus its parent's pose (global differences),
// so a node's pose is the sum of the parameters from the root down to it. A constraint's residual
// r = X_i * Z_ij - X_j (global frame) is weighted by the information rotated into the global frame
// consistently with the objective (by theta_i for chi2_node_frame, TORO's own convention; by
// theta_i + theta_ij for chi2, the g2o convention), and distributed along its tree path in
// proportion to the inverse preconditioner M^-1 (diagonal of sum J^T Omega J over the paths), with
// learning rate 1/(gamma * iteration) and the total correction clamped to the residual per global
// axis, as TORO does (default), or also along the principal directions of the rotated information
// (`toro_principal_clamp`, see clampedStep).
//
// Option `toro_constant_step` (off by default): TORO scales each constraint's step by
// |path| / sum(M^-1) along its path, a per-constraint weight, so its fixed point minimizes a
// reweighted objective (intel_sesync_1728: chi2 stalls near 55-58 for any iteration count,
// optimum 44.4). With the option that factor is one constant per dimension (its mean over the
// constraints), so every node's stationary point is sum_e J_e^T Omega_e r_e = 0, the optimum of the
// true objective (up to the rotation-translation coupling the parameterization ignores). Measured:
// Intel 58.2 -> 47.8 at 100 iterations, but City10000 997 -> 3.1e5 and the 1,000-node local map
// 790 -> 2336: the constant over-steps short-path constraints, hence off by default.
//
// Refinement (`toro_refine_iterations`, 50, after `toro_iterations` passes of TORO's step): passes
// of plain preconditioned SGD (Olson et al. 2006): node u moves by (c / k) M_u^-1 W r for each
// constraint on its path, k counting the refinement passes from `toro_first_iteration`, c =
// `toro_refine_rate`, same clamp. Its
// fixed point is the true objective's. Started at manhattan_sesync's optimum (chi2_node_frame
// 3533.5), 100 passes of this step (c = 0.3-1, k = 101..200) end at 3534-3536, where 25 passes of
// TORO's own step at iterations 101-125 end at 1.33e5: its strong loop links have information ~1e6
// against gamma ~20, so TORO's step for them stays clamped at the full correction for ~1e5
// iterations and every pass projects onto them again. From a poor start the plain step is too
// slow (chained odometry, c = 10: 8.6e6 after 200 passes), hence after TORO's passes, which bring
// in the map's shape (the engine's warm start, warmStartToroConfig: 50 + 50 from pass 1, c = 6).
// Figures: docs/evaluation.md, "Pose-graph optimizer".
//
// Initial guess (`toro_init`): the given poses, the BFS tree composition, or the chordal relaxation
// of the exact back end (headings only with translations composed along the tree, or headings and
// least-squares translations). TORO's step from pass 1 undoes a chordal start, so the defaults run
// it with `toro_iterations` 0 (refinement passes only) from pass 100 at c = 2.
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include <Eigen/Eigenvalues>

#include "optimization/backends.h"

namespace splam_mm {
namespace core {
namespace optimization {
namespace {

struct Tree {
  std::vector<int> parent;  // -1 for the root
  std::vector<int> level;
  std::vector<int> order;   // BFS order (parents before children)
  std::vector<int> parent_edge;
};

Tree buildTree(const Problem& p) {
  const int n = static_cast<int>(p.poses.size());
  std::vector<std::vector<std::pair<int, int>>> adj(n);  // (other, edge)
  for (size_t e = 0; e < p.edges.size(); ++e) {
    adj[p.edges[e].i].push_back({p.edges[e].j, static_cast<int>(e)});
    adj[p.edges[e].j].push_back({p.edges[e].i, static_cast<int>(e)});
  }
  Tree t;
  t.parent.assign(n, -2);
  t.level.assign(n, 0);
  t.parent_edge.assign(n, -1);
  std::deque<int> queue{p.root};
  t.parent[p.root] = -1;
  while (!queue.empty()) {
    const int u = queue.front();
    queue.pop_front();
    t.order.push_back(u);
    for (const auto& ve : adj[u]) {
      if (t.parent[ve.first] != -2) continue;
      t.parent[ve.first] = u;
      t.parent_edge[ve.first] = ve.second;
      t.level[ve.first] = t.level[u] + 1;
      queue.push_back(ve.first);
    }
  }
  return t;
}

using Vec3 = Eigen::Vector3d;

Vec3 vec(const Pose2D& p) { return Vec3(p.x, p.y, p.theta); }

struct EdgePath {
  int edge = 0;
  std::vector<int> side_i, side_j;  // from the end node up to (excluding) the top
  int top = 0;
  int length() const { return static_cast<int>(side_i.size() + side_j.size()); }
};

EdgePath pathOf(const Tree& t, const Problem& p, int e) {
  EdgePath path;
  path.edge = e;
  int a = p.edges[e].i, b = p.edges[e].j;
  while (t.level[a] > t.level[b]) { path.side_i.push_back(a); a = t.parent[a]; }
  while (t.level[b] > t.level[a]) { path.side_j.push_back(b); b = t.parent[b]; }
  while (a != b) {
    path.side_i.push_back(a);
    path.side_j.push_back(b);
    a = t.parent[a];
    b = t.parent[b];
  }
  path.top = a;
  return path;
}

// Information in the global frame, rotated by the heading the objective expresses it in.
// Isotropic translation information without cross terms is rotation invariant: returned as is
// (exactly diagonal, so clampedStep takes TORO's per-axis clamp).
Eigen::Matrix3d globalInformation(const Link& link, double theta_i, Objective objective) {
  const Eigen::Matrix3d& o = link.information;
  if (o(0, 0) == o(1, 1) && o(0, 1) == 0.0 && o(0, 2) == 0.0 && o(1, 2) == 0.0) return o;
  const double theta = objective == Objective::kChi2 ? theta_i + link.transform.theta : theta_i;
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  r.topLeftCorner<2, 2>() << std::cos(theta), -std::sin(theta), std::sin(theta), std::cos(theta);
  return r * link.information * r.transpose();
}

// Pose of every node = its initial pose + the parameter changes of its ancestors (and itself).
// Changing a node's parameter shifts its whole subtree, a contiguous range of the DFS order:
// a Fenwick tree gives exact poses (no stale subtrees) in O(log n) per update and query.
class SubtreeShifts {
 public:
  explicit SubtreeShifts(int n) : tree_(n + 1, Vec3::Zero()) {}
  void addRange(int first, int last, const Vec3& d) {  // DFS positions, inclusive
    add(first, d);
    add(last + 1, -d);
  }
  Vec3 at(int pos) const {
    Vec3 s = Vec3::Zero();
    for (int i = pos + 1; i > 0; i -= i & -i) s += tree_[i];
    return s;
  }

 private:
  void add(int pos, const Vec3& d) {
    for (int i = pos + 1; i < static_cast<int>(tree_.size()); i += i & -i) tree_[i] += d;
  }
  std::vector<Vec3> tree_;
};

// Total correction of a constraint along its path: beta = diag(rate) W r, "a fraction of the
// residual never above 1". TORO clamps each global axis: |beta_k| <= |r_k|. That is right when W is
// diagonal, but a rotated anisotropic W (information ~1e6 along one direction, ~40 across, as on
// manhattan_sesync) has off-diagonal terms: its strong direction clamps both axes, so the weak
// direction is corrected fully too (the constraint overrides its neighbours where it should yield),
// and a component can even change sign. Here the clamp is on the eigenvalues of the symmetric
// S = D^1/2 W D^1/2 (D = diag(rate)): beta = D^1/2 min(S, 1) D^-1/2 r, i.e. at most the full
// correction along each principal direction. For a diagonal W this is exactly TORO's clamp.
// That bound holds in the scaled coordinates only: a component can still exceed its residual (a
// heading step driven by a translation residual through y-theta coupled ICP information), and on
// the real aces local map (correlations ~0.6) TORO's step diverged from the spanning tree (chi2
// 389 after 50 passes, 34,953 after 100, exact 197.7); so the result is also capped per axis,
// TORO's rule (then 352, 311). Used only with `toro_principal_clamp`; by default TORO's clamp.
Vec3 clampedStep(const Eigen::Matrix3d& w, const Vec3& rate, const Vec3& r, bool principal) {
  const bool diagonal = w(0, 1) == 0.0 && w(0, 2) == 0.0 && w(1, 2) == 0.0;
  if (diagonal) {  // TORO's own clamp, per axis
    Vec3 beta;
    for (int k = 0; k < 3; ++k) beta(k) = std::min(rate(k) * w(k, k), 1.0) * r(k);
    return beta;
  }
  if (!principal) {  // TORO's clamp of the full step, per global axis
    Vec3 beta = rate.cwiseProduct(w * r);
    for (int k = 0; k < 3; ++k) {
      if (std::abs(beta(k)) > std::abs(r(k))) beta(k) = r(k);
    }
    return beta;
  }
  const Vec3 sq = rate.cwiseSqrt();
  const Eigen::Matrix3d s = sq.asDiagonal() * w * sq.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(s);
  const Vec3 f = es.eigenvalues().cwiseMax(0.0).cwiseMin(1.0);
  const Vec3 y = es.eigenvectors().transpose() * sq.cwiseInverse().cwiseProduct(r);
  Vec3 beta = sq.cwiseProduct(es.eigenvectors() * f.cwiseProduct(y));
  for (int k = 0; k < 3; ++k) {
    if (std::abs(beta(k)) > std::abs(r(k))) beta(k) = r(k);
  }
  return beta;
}

class Toro {
 public:
  Toro(const Problem& p, const std::vector<Pose2D>& init, const OptimizerConfig& config)
      : p_(p), objective_(config.objective), constant_step_(config.toro_constant_step),
        refine_rate_(config.toro_refine_rate),
        recompute_(config.toro_recompute_preconditioner), principal_(config.toro_principal_clamp),
        tree_(buildTree(p)), shifts_(init.size()) {
    const int n = static_cast<int>(init.size());
    base_.resize(n);
    for (int i = 0; i < n; ++i) base_[i] = vec(init[i]);
    numberSubtrees();
    for (size_t e = 0; e < p.edges.size(); ++e) paths_.push_back(pathOf(tree_, p, static_cast<int>(e)));
    std::stable_sort(paths_.begin(), paths_.end(),
                     [](const EdgePath& a, const EdgePath& b) { return a.length() < b.length(); });
    computePreconditioner();
  }

  void iterate(int iteration) {
    if (recompute_ && iteration > 1) computePreconditioner();
    for (const EdgePath& path : paths_) {
      if (path.length() == 0) continue;
      const Problem::Edge& e = p_.edges[path.edge];
      const Vec3 vi = pose(e.i), vj = pose(e.j);
      const Pose2D xi(vi(0), vi(1), vi(2));
      const Pose2D pred = xi * e.link->transform;
      const Vec3 r(pred.x - vj(0), pred.y - vj(1), normalizeAngle(pred.theta - vj(2)));
      Eigen::Matrix3d w = globalInformation(*e.link, xi.theta, objective_);
      if (e.robust && p_.robust_phi > 0.0) {  // DCS: scale by rho'(chi2) at the current poses
        w *= dcsWeight(edgeCost(*e.link, xi, Pose2D(vj(0), vj(1), vj(2)), objective_), p_.robust_phi);
      }
      const Vec3 tw = inverseSum(path);
      Vec3 rate;  // beta = diag(rate) W r, clamped: TORO's 2 |path| / (gamma * iteration), or c tw / k
      for (int k = 0; k < 3; ++k) {
        const double factor = constant_step_ ? scale_(k) * tw(k) : path.length();  // TORO: |path|
        rate(k) = refine_pass_ > 0 ? refine_rate_ * tw(k) / refine_pass_  // node u: (c/k) M_u^-1 W r
                                   : 2.0 * factor / (gamma_(k) * iteration);
      }
      const Vec3 beta = clampedStep(w, rate, r, principal_);  // node u takes the share M_u^-1 / tw
      for (int u : path.side_i) shift(u, -beta.cwiseQuotient(m_[u].cwiseProduct(tw)));
      for (int u : path.side_j) shift(u, beta.cwiseQuotient(m_[u].cwiseProduct(tw)));
    }
  }

  /** Switches to the refinement step (plain preconditioned SGD); `pass` counts from 1. */
  void refinePass(int pass) {
    if (refine_pass_ == 0 && !recompute_) computePreconditioner();  // M at the settled headings
    refine_pass_ = pass;
  }

  std::vector<Pose2D> poses() const {
    std::vector<Pose2D> out(base_.size());
    for (size_t i = 0; i < base_.size(); ++i) {
      const Vec3 v = pose(static_cast<int>(i));
      out[i] = Pose2D(v(0), v(1), v(2));
    }
    return out;
  }

 private:
  Vec3 pose(int u) const { return base_[u] + shifts_.at(first_[u]); }
  void shift(int u, const Vec3& d) { shifts_.addRange(first_[u], last_[u], d); }
  Vec3 inverseSum(const EdgePath& path) const {
    Vec3 tw = Vec3::Zero();
    for (int u : path.side_i) tw += m_[u].cwiseInverse();
    for (int u : path.side_j) tw += m_[u].cwiseInverse();
    return tw;
  }

  // DFS numbering: the subtree of u is [first_[u], last_[u]].
  void numberSubtrees() {
    const int n = static_cast<int>(base_.size());
    std::vector<std::vector<int>> children(n);
    for (int u : tree_.order) {
      if (tree_.parent[u] >= 0) children[tree_.parent[u]].push_back(u);
    }
    first_.assign(n, 0);
    last_.assign(n, 0);
    int counter = 0;
    std::vector<std::pair<int, size_t>> stack{{p_.root, 0}};
    first_[p_.root] = counter++;
    while (!stack.empty()) {
      auto& top = stack.back();
      if (top.second < children[top.first].size()) {
        const int c = children[top.first][top.second++];
        first_[c] = counter++;
        stack.push_back({c, 0});
      } else {
        last_[top.first] = counter - 1;
        stack.pop_back();
      }
    }
  }

  // M_u = sum of the (diagonal, rotated) information of the constraints whose path contains u.
  // With each constraint marking +w at its two ends and -2w at the top of its path, M_u is the
  // sum of the marks in u's subtree: O(nodes + constraints), cheap enough for every iteration.
  // The rotation uses the current heading of node i (TORO recomputes M every iteration).
  void computePreconditioner() {
    const double inf = std::numeric_limits<double>::max();
    gamma_ = Vec3(inf, inf, inf);
    m_.assign(base_.size(), Vec3::Zero());
    for (const EdgePath& path : paths_) {
      if (path.length() == 0) continue;
      const Problem::Edge& e = p_.edges[path.edge];
      const Vec3 w = globalInformation(*e.link, pose(e.i)(2), objective_).diagonal();
      m_[e.i] += w;
      m_[e.j] += w;
      m_[path.top] -= 2.0 * w;
      gamma_ = gamma_.cwiseMin(w);
    }
    for (auto it = tree_.order.rbegin(); it != tree_.order.rend(); ++it) {  // children before parents
      if (tree_.parent[*it] >= 0) m_[tree_.parent[*it]] += m_[*it];
    }
    for (auto& m : m_) m = m.cwiseMax(Vec3::Constant(1e-12));
    for (int k = 0; k < 3; ++k) {
      if (gamma_(k) == inf || gamma_(k) <= 0.0) gamma_(k) = 1e-12;
    }
    // TORO's per-constraint |path| / tw, replaced by its mean (see the header).
    Vec3 sum = Vec3::Zero();
    int count = 0;
    for (const EdgePath& path : paths_) {
      if (path.length() == 0 || !constant_step_) continue;
      sum += Vec3::Constant(path.length()).cwiseQuotient(inverseSum(path));
      ++count;
    }
    scale_ = count > 0 ? Vec3(sum / count) : Vec3::Ones();
  }

  const Problem& p_;
  const Objective objective_;
  const bool constant_step_;
  const double refine_rate_;
  int refine_pass_ = 0;  // > 0: refinement pass number
  const bool recompute_;
  const bool principal_;
  Tree tree_;
  SubtreeShifts shifts_;
  std::vector<Vec3> base_, m_;
  std::vector<int> first_, last_;
  Vec3 gamma_, scale_;
  std::vector<EdgePath> paths_;
};

}  // namespace

std::vector<Pose2D> spanningTreePoses(const Problem& problem) {
  const Tree t = buildTree(problem);
  std::vector<Pose2D> out = problem.poses;
  for (int u : t.order) {
    const int par = t.parent[u];
    if (par < 0) continue;
    const Problem::Edge& e = problem.edges[t.parent_edge[u]];
    out[u] = e.i == par ? out[par] * e.link->transform : out[par] * e.link->transform.inverse();
  }
  return out;
}

// Translations composed along the BFS tree with the headings of `poses` held (chordal_rotations):
// child = parent + R(theta_parent) t for a link parent -> child, parent - R(theta_child) t for
// child -> parent; the headings are not composed, so the drift of chained odometry headings stays out.
std::vector<Pose2D> treeTranslations(const Problem& problem, std::vector<Pose2D> poses) {
  const Tree t = buildTree(problem);
  for (int u : t.order) {
    const int par = t.parent[u];
    if (par < 0) continue;
    const Problem::Edge& e = problem.edges[t.parent_edge[u]];
    const Pose2D& ref = e.i == par ? poses[par] : poses[u];
    const Pose2D step = Pose2D(0.0, 0.0, ref.theta) * Pose2D(e.link->transform.x, e.link->transform.y, 0.0);
    const double sign = e.i == par ? 1.0 : -1.0;
    poses[u].x = poses[par].x + sign * step.x;
    poses[u].y = poses[par].y + sign * step.y;
  }
  return poses;
}

Status initialPoses(const Problem& problem, const OptimizerConfig& config, std::vector<Pose2D>* init) {
  switch (config.toro_init) {
    case TreeInitialization::kGiven: *init = problem.poses; return Status::Ok();
    case TreeInitialization::kSpanningTree: *init = spanningTreePoses(problem); return Status::Ok();
    case TreeInitialization::kChordalRotations:
    case TreeInitialization::kChordal: break;
  }
  const bool translations = config.toro_init == TreeInitialization::kChordal;
  if (!chordalInitialization(problem, config.objective, translations, init)) {
    return Status(StatusCode::kInternal, "toro: chordal initialization failed (singular system)");
  }
  if (!translations) *init = treeTranslations(problem, *init);
  return Status::Ok();
}

Status runToro(const Problem& problem, const OptimizerConfig& config, BackendResult* result) {
  std::vector<Pose2D> init = problem.poses;  // the robust stage starts from the given guess
  if (problem.robust_phi <= 0.0) {
    const Status st = initialPoses(problem, config, &init);
    if (!st.ok()) return st;
  }
  Toro toro(problem, init, config);
  const int first = config.toro_first_iteration;
  for (int it = first; it < first + config.toro_iterations; ++it) toro.iterate(it);
  for (int k = first; k < first + config.toro_refine_iterations; ++k) {
    toro.refinePass(k);
    toro.iterate(config.toro_iterations + k);
  }
  result->poses = toro.poses();
  result->iterations = config.toro_iterations + config.toro_refine_iterations;
  return Status::Ok();
}

}  // namespace optimization
}  // namespace core
}  // namespace splam_mm
