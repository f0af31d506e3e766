// Internal interface of the optimizer back ends: a dense-indexed problem of one connected component.
#pragma once

#include <vector>

#include "splam_mm/core/optimization/graph_optimizer.h"

namespace splam_mm {
namespace core {
namespace optimization {

struct Problem {
  std::vector<NodeId> ids;     // index -> node id
  std::vector<Pose2D> poses;   // initial guess, by index
  int root = 0;                // index of the fixed node
  struct Edge {
    int i = 0, j = 0;          // indices of link.from / link.to
    const Link* link = nullptr;
    bool robust = false;       // under the DCS kernel (robust stage of the safety check)
  };
  std::vector<Edge> edges;
  /** DCS Phi (> 0: robust edges use the kernel and the back end starts from `poses`). */
  double robust_phi = 0.0;
};

/** Dynamic Covariance Scaling (Agarwal et al. 2013) as a kernel on a link's chi2 c:
 *  s = min(1, 2 Phi / (Phi + c)); weight s^2 = rho'(c); rho(c) = c for c <= Phi, else
 *  Phi (3c - Phi) / (Phi + c) (bounded by 3 Phi: an outlier's pull vanishes). */
inline double dcsWeight(double c, double phi) {
  if (c <= phi) return 1.0;
  const double s = 2.0 * phi / (phi + c);
  return s * s;
}
inline double dcsCost(double c, double phi) { return c <= phi ? c : phi * (3.0 * c - phi) / (phi + c); }

struct BackendResult {
  std::vector<Pose2D> poses;
  int iterations = 0;
};

Status runToro(const Problem& problem, const OptimizerConfig& config, BackendResult* result);
Status runExact(const Problem& problem, const OptimizerConfig& config, BackendResult* result);

/** Poses composed along the BFS spanning tree from the root (root keeps its pose). */
std::vector<Pose2D> spanningTreePoses(const Problem& problem);

/** Chordal relaxation (Carlone et al. 2015, 2D; exact_backend.cpp): headings from the relaxed
 *  rotation constraints r_j = Rot(theta_ij) r_i projected onto SO(2); with `translations`, the
 *  translations by linear least squares given those headings, else the input translations are
 *  kept. The root keeps its pose. False when a linear system is singular. `var` = the variable
 *  order of the exact back end; the overload without it computes one. */
bool chordalInitialization(const Problem& p, const std::vector<int>& var, Objective objective,
                           bool translations, std::vector<Pose2D>* out);
bool chordalInitialization(const Problem& p, Objective objective, bool translations, std::vector<Pose2D>* out);

}  // namespace optimization
}  // namespace core
}  // namespace splam_mm
