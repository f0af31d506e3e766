// splam_optimize: optimizes a 2D pose graph file with either back end (issue 4).
//   splam_optimize INPUT [--backend toro|exact] [--objective chi2|isotropic|chi2_node_frame] [--output OUT.g2o]
//                  [--gt GROUND_TRUTH] [--json]
//   extra: [--format auto|g2o|toro|isam] [--iterations N (toro: TORO passes; exact: LM)] [--root ID] [--toro-init given|tree|chordal_rotations|chordal]
//          [--toro-refine N] [--toro-refine-rate C] [--toro-first-iteration N]
//          [--reject-chi2 X (loop-closure safety threshold, default 0 = off)]
//          [--exact-from-given (exact: LM from the input poses, no chordal initialization, as the
//          warm-started global map does)]
//          [--trust-through ID (links between nodes up to ID are trusted by the safety check, their
//          baseline chi2 at the input poses, as the warm-started global map trusts an earlier result)]
// INPUT: g2o (VERTEX_SE2/EDGE_SE2), TORO (VERTEX2/EDGE2), iSAM text (EDGE2/ODOMETRY, square-root
// information); without vertices the initial guess is the chained odometry. The root (fixed node)
// defaults to the newest (largest) id, as in the SLAM engine. Prints iterations, time, final g2o
// chi2, SE-Sync's isotropic cost and, with --gt (any of the formats above or "id x y theta" lines),
// the absolute trajectory error after SE(2) alignment. With --json the last line is one JSON object.
// Bad input (an id outside [0, INT64_MAX], a non-number, |translation| > 1e6 m, |angle| > 1e3 rad, an
// information entry beyond 1e15 or not positive definite: pose_graph_io.h) is refused naming the
// line; an optimized graph with a non-finite cost is refused too.
// Exit status: 0 on success, 1 on bad input (message on stderr), 2 on bad usage.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "cli_usage.h"
#include "splam_mm/core/optimization/graph_optimizer.h"
#include "splam_mm/core/optimization/pose_graph_io.h"

using namespace splam_mm::core;

namespace {

const char kUsage[] =
    "usage: splam_optimize INPUT [--backend toro|exact] [--objective chi2|isotropic|chi2_node_frame]\n"
    "       [--output OUT.g2o] [--gt GROUND_TRUTH] [--json] [--format auto|g2o|toro|isam|poses]\n"
    "       [--iterations N] [--root ID] [--toro-init given|tree|chordal_rotations|chordal] [--toro-refine N]\n"
    "       [--toro-refine-rate C] [--toro-first-iteration N] [--toro-principal-clamp | --toro-axis-clamp]\n"
    "       [--reject-chi2 X] [--exact-from-given] [--trust-through ID]\n"
    "  optimizes a 2D pose graph file (g2o, TORO, iSAM); exit status 0 done, 1 bad input, 2 bad usage\n";

int usage(const char* msg) { return splam_mm::tools::usageError("splam_optimize", msg, kUsage); }

bool parseFormat(const std::string& s, GraphFormat* f) {
  if (s == "auto") *f = GraphFormat::kAuto;
  else if (s == "g2o") *f = GraphFormat::kG2o;
  else if (s == "toro") *f = GraphFormat::kToro;
  else if (s == "isam") *f = GraphFormat::kIsam;
  else if (s == "poses") *f = GraphFormat::kPoseList;
  else return false;
  return true;
}

struct Args {
  std::string input, output, gt;
  bool json = false;
  GraphFormat format = GraphFormat::kAuto;
  OptimizerConfig config;
  long long root = -1;
  long long trust_through = -1;
};

/** The --toro-* options into *config: 2 (usage printed) on a bad value, else 0; *handled false
 *  when s is none of them. `value` reads the option's value (false when missing). */
int parseToroOption(const std::string& s, const std::function<bool(std::string*)>& value, OptimizerConfig* config,
                    bool* handled) {
  *handled = true;
  std::string v;
  if (s == "--toro-first-iteration") {
    if (!value(&v) || (config->toro_first_iteration = std::atoi(v.c_str())) < 1) {
      return usage("--toro-first-iteration needs N >= 1");
    }
  } else if (s == "--toro-init") {
    if (!value(&v) || !parseTreeInitialization(v, &config->toro_init)) {
      return usage("--toro-init needs given, tree, chordal_rotations or chordal");
    }
  } else if (s == "--toro-refine") {
    if (!value(&v) || (config->toro_refine_iterations = std::atoi(v.c_str())) < 0) {
      return usage("--toro-refine needs N >= 0");
    }
  } else if (s == "--toro-refine-rate") {
    if (!value(&v) || !((config->toro_refine_rate = std::atof(v.c_str())) > 0.0)) {
      return usage("--toro-refine-rate needs C > 0");
    }
  } else if (s == "--toro-axis-clamp") {
    config->toro_principal_clamp = false;
  } else if (s == "--toro-principal-clamp") {
    config->toro_principal_clamp = true;
  } else {
    *handled = false;
  }
  return 0;
}

/** After the options: INPUT given, --iterations to the chosen back end, a valid pairing. */
int finishArgs(int iterations, Args* a) {
  if (a->input.empty()) return usage("missing INPUT");
  if (iterations >= 0) {
    (a->config.backend == OptimizerBackend::kToro ? a->config.toro_iterations : a->config.iterations) = iterations;
  }
  if (a->config.backend == OptimizerBackend::kToro && a->config.objective == Objective::kIsotropic) {
    return usage("--objective isotropic needs --backend exact");
  }
  return 0;
}

int parseArgs(int argc, char** argv, Args* a) {
  a->config.max_link_chi2 = 0.0;
  int iterations = -1;  // --iterations: the chosen back end's (TORO passes or LM iterations)
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) return false;
      *out = argv[++i];
      return true;
    };
    std::string v;
    bool toro = false;
    if (const int rc = parseToroOption(s, value, &a->config, &toro)) return rc;
    if (toro) continue;
    if (s == "--json") {
      a->json = true;
    } else if (s == "--backend") {
      if (!value(&v) || !parseBackend(v, &a->config.backend)) return usage("--backend needs toro or exact");
    } else if (s == "--objective") {
      if (!value(&v) || !parseObjective(v, &a->config.objective)) {
        return usage("--objective needs chi2, chi2_node_frame or isotropic");
      }
    } else if (s == "--output") {
      if (!value(&a->output)) return usage("--output needs a file");
    } else if (s == "--gt") {
      if (!value(&a->gt)) return usage("--gt needs a file");
    } else if (s == "--format") {
      if (!value(&v) || !parseFormat(v, &a->format)) return usage("--format needs auto|g2o|toro|isam|poses");
    } else if (s == "--iterations") {
      if (!value(&v) || (iterations = std::atoi(v.c_str())) < 0) return usage("--iterations needs N >= 0");
    } else if (s == "--root") {
      if (!value(&v)) return usage("--root needs an id");
      a->root = std::atoll(v.c_str());
    } else if (s == "--exact-from-given") {
      a->config.exact_from_given = true;
    } else if (s == "--trust-through") {
      if (!value(&v) || (a->trust_through = std::atoll(v.c_str())) < 0) return usage("--trust-through needs an id >= 0");
    } else if (s == "--reject-chi2") {
      if (!value(&v)) return usage("--reject-chi2 needs a value");
      a->config.max_link_chi2 = std::atof(v.c_str());
    } else if (!s.empty() && s[0] == '-') {
      return usage(("unknown option " + s).c_str());
    } else if (a->input.empty()) {
      a->input = s;
    } else {
      return usage("more than one INPUT");
    }
  }
  return finishArgs(iterations, a);
}

/** Prints the failed status (after `what`) on stderr; returns the exit status 1. */
int fail(const std::string& what, const Status& st) {
  std::fprintf(stderr, "splam_optimize: %s%s\n", what.c_str(), st.toString().c_str());
  return 1;
}

/** Reads INPUT (1 with a message when it cannot, or has no poses) and prints its summary. */
int readInput(const Args& a, PoseGraph2D* graph) {
  GraphReadInfo info;
  const Status st = readPoseGraph(a.input, a.format, graph, &info);
  if (!st.ok()) return fail("", st);
  if (graph->poses.empty()) {
    std::fprintf(stderr, "splam_optimize: %s has no poses\n", a.input.c_str());
    return 1;
  }
  std::printf("input %s (%s%s): %zu poses, %zu edges; initial chi2 %.6g, sesync cost %.6g\n", a.input.c_str(),
              graphFormatName(info.format), info.chained ? ", poses chained from the edges" : "", graph->poses.size(),
              graph->links.size(), chi2(*graph), sesyncCost(*graph));
  return 0;
}

/** The final costs of an optimized graph (all edges). */
struct Costs {
  double chi2 = 0, sesync = 0, node_frame = 0;
};

/** --gt: the ATE after SE(2) alignment (printed; NAN without --gt). Returns 1 when unreadable. */
int groundTruthError(const Args& a, const OptimizationResult& r, double* ate) {
  *ate = NAN;
  if (a.gt.empty()) return 0;
  PoseGraph2D truth;
  const Status st = readPoseGraph(a.gt, GraphFormat::kAuto, &truth);
  if (!st.ok()) return fail("ground truth: ", st);
  size_t matched = 0;
  *ate = absoluteTrajectoryError(r.poses, truth.poses, &matched);
  std::printf("ATE %.6f m over %zu poses (ground truth %s)\n", *ate, matched, a.gt.c_str());
  return 0;
}

void printJson(const Args& a, const PoseGraph2D& graph, const OptimizationResult& r, const Costs& c, double ate) {
  std::printf("{\"input\": \"%s\", \"poses\": %zu, \"edges\": %zu, \"backend\": \"%s\", \"objective\": \"%s\", "
              "\"iterations\": %d, \"time_ms\": %.3f, \"chi2\": %.9g, \"sesync_cost\": %.9g, \"chi2_node_frame\": %.9g, \"rejected\": %zu",
              a.input.c_str(), graph.poses.size(), graph.links.size(), backendName(a.config.backend),
              objectiveName(a.config.objective), r.iterations, r.time_ms, c.chi2, c.sesync, c.node_frame,
              r.rejected.size());
  if (!a.gt.empty()) std::printf(", \"ate_m\": %.9g", ate);
  std::printf("}\n");
}

/** --trust-through: per link NaN, or for one between nodes up to the id its chi2 at the input poses. */
std::vector<double> trustedLinks(const PoseGraph2D& graph, long long through, size_t* count) {
  std::vector<double> trusted(graph.links.size(), NAN);
  *count = 0;
  for (size_t i = 0; i < graph.links.size(); ++i) {
    const Link& l = graph.links[i];
    auto a = graph.poses.find(l.from), b = graph.poses.find(l.to);
    if (l.from > through || l.to > through || a == graph.poses.end() || b == graph.poses.end()) continue;
    trusted[i] = edgeCost(l, a->second, b->second, Objective::kChi2);
    ++*count;
  }
  return trusted;
}

}  // namespace

int main(int argc, char** argv) {
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  Args a;
  if (const int rc = parseArgs(argc, argv, &a)) return rc;
  PoseGraph2D graph;
  if (const int rc = readInput(a, &graph)) return rc;
  const NodeId root = a.root >= 0 ? static_cast<NodeId>(a.root) : graph.poses.rbegin()->first;
  OptimizationResult r;
  size_t trusted_count = 0;
  const std::vector<double> trusted =
      a.trust_through >= 0 ? trustedLinks(graph, a.trust_through, &trusted_count) : std::vector<double>();
  if (a.trust_through >= 0) std::printf("trusted %zu of %zu links (both ends <= %lld)\n", trusted_count, graph.links.size(), a.trust_through);
  Status st = GraphOptimizer(a.config).optimize(graph, root, &r, a.trust_through >= 0 ? &trusted : nullptr);
  if (!st.ok()) return fail("", st);
  PoseGraph2D out{r.poses, graph.links};
  const Costs c{chi2(out), sesyncCost(out), chi2NodeFrame(out)};
  if (!std::isfinite(c.chi2) || !std::isfinite(c.sesync) || !std::isfinite(c.node_frame)) {
    std::fprintf(stderr, "splam_optimize: the optimized graph has a non-finite cost (chi2 %g, sesync %g)\n",
                 c.chi2, c.sesync);
    return 1;
  }
  std::printf("backend %s objective %s root %lld: %d iterations, %.1f ms, %zu of %zu poses optimized, %zu links rejected"
              " (%d solves)\n",
              backendName(a.config.backend), objectiveName(a.config.objective), static_cast<long long>(root),
              r.iterations, r.time_ms, r.optimized.size(), graph.poses.size(), r.rejected.size(), r.runs);
  std::printf("final chi2 %.6f sesync_cost %.6f chi2_node_frame %.6f (all edges)\n", c.chi2, c.sesync, c.node_frame);
  double ate = NAN;
  if (const int rc = groundTruthError(a, r, &ate)) return rc;
  if (!a.output.empty() && !(st = writeG2o(a.output, out)).ok()) return fail("", st);
  if (a.json) printJson(a, graph, r, c, ate);
  return 0;
}
