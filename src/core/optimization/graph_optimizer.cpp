#include "splam_mm/core/optimization/graph_optimizer.h"

#include <cmath>

#include <algorithm>
#include <chrono>
#include <deque>

#include "optimization/backends.h"

namespace splam_mm {
namespace core {

const char* backendName(OptimizerBackend backend) {
  return backend == OptimizerBackend::kToro ? "toro" : "exact";
}

bool parseBackend(const std::string& name, OptimizerBackend* backend) {
  if (name == "toro") *backend = OptimizerBackend::kToro;
  else if (name == "exact") *backend = OptimizerBackend::kExact;
  else return false;
  return true;
}

const char* treeInitializationName(TreeInitialization init) {
  switch (init) {
    case TreeInitialization::kGiven: return "given";
    case TreeInitialization::kSpanningTree: return "tree";
    case TreeInitialization::kChordalRotations: return "chordal_rotations";
    case TreeInitialization::kChordal: return "chordal";
  }
  return "given";
}

bool parseTreeInitialization(const std::string& name, TreeInitialization* init) {
  for (TreeInitialization t : {TreeInitialization::kGiven, TreeInitialization::kSpanningTree,
                               TreeInitialization::kChordalRotations, TreeInitialization::kChordal}) {
    if (name == treeInitializationName(t)) {
      *init = t;
      return true;
    }
  }
  return false;
}

OptimizerConfig warmStartToroConfig() {
  OptimizerConfig c;
  c.toro_init = TreeInitialization::kGiven;
  c.toro_iterations = 50;
  c.toro_first_iteration = 1;
  c.toro_refine_rate = 6.0;
  return c;
}

Status OptimizerConfig::validate() const {
  auto bad = [](const std::string& m) { return Status(StatusCode::kInvalidArgument, m); };
  // Iteration counts are capped: 2e9 refinement passes ran away (> 60 s on 40 nodes) instead of
  // being refused.
  constexpr int kMaxIterations = 100000;
  if (toro_refine_iterations < 0 || toro_refine_iterations > kMaxIterations) {
    return bad("optimizer/toro_refine_iterations must be in [0, 100000]");
  }
  if (iterations < 1 || iterations > kMaxIterations) return bad("optimizer/iterations must be in [1, 100000]");
  if (toro_iterations < 0 || toro_iterations > kMaxIterations) {
    return bad("optimizer/toro_iterations must be in [0, 100000]");
  }
  if (backend == OptimizerBackend::kToro && toro_iterations + toro_refine_iterations < 1) {
    return bad("optimizer/toro_iterations + optimizer/toro_refine_iterations must be >= 1");
  }
  if (toro_first_iteration < 1) return bad("optimizer/toro_first_iteration must be >= 1");
  if (!(toro_refine_rate > 0.0 && std::isfinite(toro_refine_rate))) {
    return bad("optimizer/toro_refine_rate must be finite and > 0");
  }
  if (!std::isfinite(max_link_chi2)) return bad("optimizer/max_link_chi2 must be finite (0 disables)");
  if (!(epsilon >= 0.0)) return bad("optimizer/epsilon must be >= 0");
  if (!(max_link_chi2 >= 0.0)) return bad("optimizer/max_link_chi2 must be >= 0 (0 disables)");
  if (!(rejection_fraction > 0.0 && rejection_fraction <= 1.0)) {
    return bad("optimizer/rejection_fraction must be in (0, 1]");
  }
  if (max_rejection_rounds < 0) return bad("optimizer/max_rejection_rounds must be >= 0");
  if (!(robust_phi >= 0.0)) return bad("optimizer/robust_phi must be >= 0 (0 disables)");
  if (backend == OptimizerBackend::kToro && objective == Objective::kIsotropic) {
    return bad("optimizer/objective isotropic needs optimizer/backend exact");
  }
  return Status::Ok();
}

namespace {

bool isCheckedLink(LinkType t) {
  return t == LinkType::kLoopClosure || t == LinkType::kVisualProximity || t == LinkType::kProximity;
}

// What the safety check weighs: without `trusted`, every link's chi2 (the loop links are the
// candidates); with it, a trusted link (a finite baseline) is no candidate and weighs by how far
// its chi2 rose above its baseline.
struct CheckScope {
  const Link* base = nullptr;                  // graph.links.data()
  const std::vector<double>* trusted = nullptr;  // per graph.links index: NaN, or the baseline chi2
  double baseline(const Link* l) const { return trusted ? (*trusted)[static_cast<size_t>(l - base)] : NAN; }
  bool candidate(const Link* l) const { return isCheckedLink(l->type) && std::isnan(baseline(l)); }
  double excess(const Link* l, double chi2) const {
    const double b = baseline(l);
    return std::isnan(b) ? chi2 : chi2 - b;
  }
};

// The root's component over the active links (both ends with a pose).
optimization::Problem buildProblem(const PoseGraph2D& g, NodeId root, const std::vector<const Link*>& links) {
  std::map<NodeId, std::vector<const Link*>> adj;
  for (const Link* l : links) {
    adj[l->from].push_back(l);
    adj[l->to].push_back(l);
  }
  optimization::Problem p;
  std::map<NodeId, int> index{{root, 0}};
  std::deque<NodeId> queue{root};
  p.ids.push_back(root);
  while (!queue.empty()) {
    const NodeId u = queue.front();
    queue.pop_front();
    for (const Link* l : adj[u]) {
      const NodeId v = l->from == u ? l->to : l->from;
      if (index.emplace(v, static_cast<int>(p.ids.size())).second) {
        p.ids.push_back(v);
        queue.push_back(v);
      }
    }
  }
  for (NodeId id : p.ids) p.poses.push_back(g.poses.at(id));
  p.root = 0;
  for (const Link* l : links) {
    auto a = index.find(l->from);
    if (a == index.end()) continue;
    p.edges.push_back({a->second, index.at(l->to), l});
  }
  return p;
}

}  // namespace

namespace {

Status runBackend(const optimization::Problem& problem, const OptimizerConfig& config, optimization::BackendResult* br) {
  return config.backend == OptimizerBackend::kToro ? optimization::runToro(problem, config, br)
                                                   : optimization::runExact(problem, config, br);
}

// Robust stage of the safety check: loop links under the DCS kernel, sparse LM from the given
// poses whatever the back end (SGD steps scaled by tiny DCS weights, every loop link being far
// off at the start, never recover under a 1/iteration learning rate: measured ringCity ATE 8-15x
// the clean one with toro); loop links whose chi2 at its solution exceeds max_link_chi2 go.
Status robustStage(const PoseGraph2D& graph, NodeId root, const OptimizerConfig& config, const CheckScope& scope,
                   std::vector<const Link*>* active, OptimizationResult* out) {
  optimization::Problem problem = buildProblem(graph, root, *active);
  for (auto& e : problem.edges) e.robust = scope.candidate(e.link);
  problem.robust_phi = config.robust_phi;
  OptimizerConfig robust = config;
  robust.backend = OptimizerBackend::kExact;
  optimization::BackendResult br;
  const Status st = runBackend(problem, robust, &br);
  if (!st.ok()) return st;
  ++out->runs;
  for (const auto& e : problem.edges) {
    if (!e.robust) continue;
    const double c = edgeCost(*e.link, br.poses[e.i], br.poses[e.j], Objective::kChi2);
    if (c <= config.max_link_chi2) continue;
    out->rejected.push_back({*e.link, c});
    active->erase(std::find(active->begin(), active->end(), e.link));
  }
  return Status::Ok();
}

// The largest chi2 (or, for a trusted link, rise above its baseline) at the solution; 0 when no
// link of the problem is a candidate (nothing the check could reject).
double worstLinkExcess(const optimization::Problem& problem, const optimization::BackendResult& br,
                       const CheckScope& scope) {
  double worst = 0.0;
  bool any_candidate = false;
  for (const auto& e : problem.edges) {
    any_candidate |= scope.candidate(e.link);
    worst = std::max(worst, scope.excess(e.link, edgeCost(*e.link, br.poses[e.i], br.poses[e.j], Objective::kChi2)));
  }
  return any_candidate ? worst : 0.0;
}

// Per-link test of a solution: true when a link's chi2 exceeds max_link_chi2; then the loop links
// whose chi2 is at least rejection_fraction times the worst of them are removed from `active`.
bool rejectWorst(const optimization::Problem& problem, const optimization::BackendResult& br,
                 const OptimizerConfig& config, const CheckScope& scope, std::vector<const Link*>* active,
                 OptimizationResult* out) {
  double worst_any = 0.0, worst = 0.0;
  std::vector<std::pair<double, const Link*>> costs;
  for (const auto& e : problem.edges) {
    const double c = edgeCost(*e.link, br.poses[e.i], br.poses[e.j], Objective::kChi2);
    worst_any = std::max(worst_any, scope.excess(e.link, c));
    if (!scope.candidate(e.link)) continue;
    costs.push_back({c, e.link});
    worst = std::max(worst, c);
  }
  if (worst_any <= config.max_link_chi2 || costs.empty()) return false;
  for (const auto& c : costs) {
    if (c.first < config.rejection_fraction * worst) continue;
    out->rejected.push_back({*c.second, c.first});
    active->erase(std::find(active->begin(), active->end(), c.second));
  }
  return true;
}

// Triggered when the plain solution has a link beyond max_link_chi2: the robust stage, a run on
// the kept links, then (exact back end, or no robust stage) rounds of rejectWorst until no link
// exceeds the threshold. toro's SGD result is not converged enough for the per-link re-test
// (ring: chi2 748 vs 11 at the optimum; true loops would go), so it runs once after the robust stage.
Status safetyCheck(const PoseGraph2D& graph, NodeId root, const OptimizerConfig& config, const CheckScope& scope,
                   std::vector<const Link*>* active, optimization::Problem* problem,
                   optimization::BackendResult* br, OptimizationResult* out) {
  bool rerun = true;
  if (config.robust_phi > 0.0) {
    const Status st = robustStage(graph, root, config, scope, active, out);
    if (!st.ok()) return st;
    if (config.backend == OptimizerBackend::kToro && out->rejected.empty()) return Status::Ok();
  } else {
    rerun = rejectWorst(*problem, *br, config, scope, active, out);
  }
  const bool retest = config.backend == OptimizerBackend::kExact || config.robust_phi <= 0.0;
  for (int round = 0; rerun && round < config.max_rejection_rounds; ++round) {
    *problem = buildProblem(graph, root, *active);
    const Status st = runBackend(*problem, config, br);
    if (!st.ok()) return st;
    ++out->runs;
    rerun = retest && rejectWorst(*problem, *br, config, scope, active, out);
  }
  return Status::Ok();
}

}  // namespace

Status GraphOptimizer::optimize(const PoseGraph2D& graph, NodeId root, OptimizationResult* result,
                                const std::vector<double>* trusted) const {
  const auto t0 = std::chrono::steady_clock::now();
  Status st = config_.validate();
  if (!st.ok()) return st;
  if (!graph.poses.count(root)) {
    return Status(StatusCode::kInvalidArgument, "optimizer root " + std::to_string(root) + " is not in the graph");
  }
  st = validateGraph(graph);
  if (!st.ok()) return st;
  if (trusted && trusted->size() != graph.links.size()) {
    return Status(StatusCode::kInvalidArgument, "trusted has " + std::to_string(trusted->size()) + " flags for " +
                                                    std::to_string(graph.links.size()) + " links");
  }
  const CheckScope scope{graph.links.data(), trusted};
  OptimizationResult out;
  out.poses = graph.poses;
  std::vector<const Link*> active;
  for (const Link& l : graph.links) {
    if (graph.poses.count(l.from) && graph.poses.count(l.to)) active.push_back(&l);
    else ++out.ignored_links;
  }
  optimization::Problem problem = buildProblem(graph, root, active);
  for (const auto& e : problem.edges) {
    out.initial_chi2 += edgeCost(*e.link, problem.poses[e.i], problem.poses[e.j], Objective::kChi2);
  }
  optimization::BackendResult br;
  st = runBackend(problem, config_, &br);
  if (!st.ok()) return st;
  out.runs = 1;
  if (config_.max_link_chi2 > 0.0 && config_.max_rejection_rounds > 0 &&
      worstLinkExcess(problem, br, scope) > config_.max_link_chi2) {
    st = safetyCheck(graph, root, config_, scope, &active, &problem, &br, &out);
    if (!st.ok()) return st;
  }
  out.iterations = br.iterations;
  PoseGraph2D final_graph;
  for (size_t i = 0; i < problem.ids.size(); ++i) {
    out.poses[problem.ids[i]] = br.poses[i];
    out.optimized.insert(problem.ids[i]);
    final_graph.poses[problem.ids[i]] = br.poses[i];
  }
  for (const auto& e : problem.edges) {
    out.kept_links.push_back(*e.link);
    final_graph.links.push_back(*e.link);
  }
  out.final_chi2 = chi2(final_graph);
  out.final_sesync_cost = sesyncCost(final_graph);
  out.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  *result = std::move(out);
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
