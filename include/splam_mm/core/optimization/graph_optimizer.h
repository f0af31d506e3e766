// GraphOptimizer: 2D pose-graph optimization of the local map (DESIGN.md §1 step 6).
//
// Back ends (`optimizer/backend`):
//  - toro: tree parameterization + stochastic gradient descent (Grisetti et al. 2007, 2D variant:
//    incremental global differences along a BFS spanning tree, per-dimension preconditioner,
//    learning rate 1/(gamma * iteration), corrections clamped to the residual along the principal
//    directions of the information; objective chi2 or chi2_node_frame, TORO's own), then
//    refinement passes of plain preconditioned SGD (toro_backend.cpp). By default from the exact
//    back end's chordal initialization with refinement passes only (toro_init, toro_iterations 0);
//    the engine's local map uses the warm start of warmStartToroConfig() instead.
//  - exact: sparse Levenberg-Marquardt (CHOLMOD supernodal, else Eigen SimplicialLDLT; fixed sparsity pattern), started
//    from a global-quality initialization: chordal relaxation of the rotations, then linear
//    least squares for the translations (input poses are not used by it).
// The root (the newest node in the engine, so it is well defined across sessions and LTM
// transfers) is held fixed; only the root's connected component is optimized, every other pose is
// returned unchanged.
//
// Loop-closure safety: after optimization, if any link's cost e^T Omega e exceeds
// `optimizer/max_link_chi2` (a false loop closure spreads its error over the odometry around the
// loop, so its own cost alone is not enough), the loop_closure / visual_proximity / proximity
// links whose cost is at least rejection_fraction times the worst of them are removed and the
// graph is re-optimized from its initial guess, up to max_rejection_rounds times, until no link
// exceeds the threshold. Rejections are reported; neighbor links are never removed.
#pragma once

#include <atomic>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/optimization/pose_graph.h"

namespace splam_mm {
namespace core {

enum class OptimizerBackend { kToro, kExact };
const char* backendName(OptimizerBackend backend);
/** "toro" or "exact"; false otherwise. */
bool parseBackend(const std::string& name, OptimizerBackend* backend);

enum class TreeInitialization {
  kGiven,             // start from the given poses
  kSpanningTree,      // compose link transforms along the BFS tree from the root (TORO's initialization)
  kChordalRotations,  // headings of the chordal relaxation, translations composed along the BFS tree with them
  kChordal            // chordal relaxation: headings, then translations by linear least squares (exact's start)
};
/** "given", "tree", "chordal_rotations", "chordal". */
const char* treeInitializationName(TreeInitialization init);
/** Parses the names above; false otherwise. */
bool parseTreeInitialization(const std::string& name, TreeInitialization* init);

struct OptimizerConfig {
  /** `optimizer/backend`: toro | exact. */
  OptimizerBackend backend = OptimizerBackend::kToro;
  /** `optimizer/objective`: chi2 (g2o), chi2_node_frame or isotropic (SE-Sync, exact only). */
  Objective objective = Objective::kChi2;
  /** `optimizer/iterations`: maximum LM iterations of the exact back end and of the safety check's
   *  robust stage (>= 1; it converged in <= 13 on every benchmark graph). */
  int iterations = 50;
  /** `optimizer/toro_iterations`: passes of TORO's step (toro back end, >= 0), followed by
   *  toro_refine_iterations passes; together >= 1. 0 by default: from the chordal start TORO's
   *  large first steps undo it (Manhattan chi2_node_frame 3,566 -> 3,855 with 50 + 50, git history of README.md). */
  int toro_iterations = 0;
  /** `optimizer/epsilon`: exact back end stops when the relative cost decrease of an iteration is
   *  below this (1e-6: the further decrease is < 1e-6 of the cost on the issue-4 files, measured). */
  double epsilon = 1e-6;
  /** `optimizer/toro_init`: initial guess of the toro back end (given | tree | chordal_rotations |
   *  chordal). The chordal ones ignore the input poses but the root's (docs/evaluation.md, Pose-graph optimizer).
   *  chordal by default, the exact back end's start: from chained odometry TORO's passes alone stop
   *  far from the optimum on Manhattan (+101% with 50 + 50 passes, +50% with 200 + 200). */
  TreeInitialization toro_init = TreeInitialization::kChordal;
  /** `optimizer/toro_first_iteration`: where both learning-rate schedules start: TORO's passes
   *  are numbered k = first, first + 1, ... (rate 1 / (gamma k)), the refinement passes too
   *  (rate c / k). > 1: smaller steps from the start, for a start already close to the optimum
   *  (TORO's first passes clamp most constraints to the full correction). 100 by default, with
   *  toro_refine_rate 2, for the chordal start (Manhattan +0.9%, Intel +4.1%; first 10, rate 6: +9.1%, +4.8%). */
  int toro_first_iteration = 100;
  /** `optimizer/toro_constant_step`: one step factor per dimension instead of TORO's per-constraint
   *  |path| / sum(M^-1) (unbiased fixed point; better on Intel, worse on City10000). */
  bool toro_constant_step = false;
  /** `optimizer/toro_recompute_preconditioner`: rebuild the preconditioner M (information rotated
   *  by the current headings) before every SGD pass, as TORO does (Manhattan 2.99e5 -> 1.82e5 at 100
   *  passes; +5 ms CPU on the 1,000-node local map, measured); false: once, from the initial poses. */
  bool toro_recompute_preconditioner = false;
  /** `optimizer/toro_principal_clamp`: clamp a constraint's step along the principal directions of
   *  its rotated information, then per axis (true), or per global axis only, as TORO does (false,
   *  the default: on the CARMEN replays it gave lower ATE at half the iteration time, and the
   *  principal clamp is better on Manhattan-like graphs; git history of README.md). */
  bool toro_principal_clamp = false;
  /** `optimizer/toro_refine_iterations`: passes of plain preconditioned SGD (node step
   *  (c / k) M^-1 W r, k = first, first + 1, ...) after the toro_iterations passes (0: none).
   *  Its fixed point is the true objective's. 50 + 50 take the time 100 passes of TORO's step
   *  took, with better maps (local map chi2 790 -> 614.5, exact 583.6; git history of README.md). */
  int toro_refine_iterations = 50;
  /** `optimizer/toro_refine_rate`: c of the refinement passes (2 from the chordal start; 6, the
   *  warm start's, was a compromise at 100 + 200 passes from the given poses: Intel did best at 8,
   *  City10000 at 6, Manhattan at 4; git history of README.md). */
  double toro_refine_rate = 2.0;
  /** `optimizer/max_link_chi2`: loop-closure safety threshold on any link's e^T Omega e (0 disables). */
  double max_link_chi2 = 50.0;
  /** `optimizer/rejection_fraction`: per round, candidates above this fraction of the worst go. */
  double rejection_fraction = 0.5;
  /** `optimizer/robust_phi`: DCS Phi of the robust stage of the safety check (0 disables it). */
  double robust_phi = 10.0;
  /** `optimizer/max_rejection_rounds`: re-optimizations after rejections. */
  int max_rejection_rounds = 50;
  /** Not a parameter: a caller's flag (e.g. a thread being stopped). Once it is true, the exact
   *  back end returns an error ("interrupted") at its next iteration, whatever stage it is in. */
  const std::atomic<bool>* interrupt = nullptr;
  /** Not a parameter: the exact back end's LM starts from the given poses instead of a chordal
   *  initialization (set by optimizeGlobalMap for a warm start, whose guess is an earlier optimum:
   *  the chordal solve ignored it, and LM from there took more iterations). */
  bool exact_from_given = false;

  Status validate() const;
};

/** The engine's local-map optimizer (SlamConfig::optimizer): the toro back end warm-started from
 *  the local map's current poses (toro_init given, 50 passes of TORO's step from pass 1, then 50
 *  refinement passes at rate 6). The chordal start of the defaults above, made for graphs given
 *  with chained odometry, was measured on the CARMEN replays: ATE better on two runs of nine, worse
 *  on three (docs/evaluation.md, "Pose-graph optimizer"). */
OptimizerConfig warmStartToroConfig();

struct RejectedLink {
  Link link;
  double chi2 = 0.0;  // its e^T Omega e when rejected
};

struct OptimizationResult {
  /** Every input pose: optimized for the root's component, unchanged otherwise. */
  std::map<NodeId, Pose2D> poses;
  std::set<NodeId> optimized;   // the root's component
  std::vector<Link> kept_links; // links of the component that survived the safety check
  std::vector<RejectedLink> rejected;
  int iterations = 0;           // of the last run
  int runs = 0;                 // 1 + re-optimizations after rejections
  double time_ms = 0.0;
  double initial_chi2 = 0.0;    // component, input poses, all links
  double final_chi2 = 0.0;      // component, kept links
  double final_sesync_cost = 0.0;
  size_t ignored_links = 0;     // dangling links (an end not in the graph)
};

class GraphOptimizer {
 public:
  using Config = OptimizerConfig;
  explicit GraphOptimizer(const Config& config = Config()) : config_(config) {}

  /** Errors: invalid config, root not in the graph, a non-finite pose, a link with a non-finite
   *  transform or non-positive-definite information, `trusted` not one value per link (nothing is
   *  optimized then). `trusted` (optional, per graph.links index): NaN for a link checked as
   *  above; for a trusted one (e.g. kept by an earlier check: a warm-started global map's old
   *  links), its chi2 at a reference solution. A trusted link is never a candidate, and it
   *  triggers the check only when its chi2 rises above that baseline by more than max_link_chi2
   *  (the error a new false closure spreads along its cycle); with no candidate in the graph, no
   *  check. */
  Status optimize(const PoseGraph2D& graph, NodeId root, OptimizationResult* result,
                  const std::vector<double>* trusted = nullptr) const;

  const Config& config() const { return config_; }

 private:
  Config config_;
};

}  // namespace core
}  // namespace splam_mm
