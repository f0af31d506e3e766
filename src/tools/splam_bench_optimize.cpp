// Optimizer benchmark (issue 4). Run from anywhere; reads ../shared/data/pose_graphs in place.
//   splam_bench_optimize [--quick] [--only files|local|loops] [--repeat N] [--epsilon E (exact back end)]
//                        [--file-iterations N (toro passes with TORO's step in 1, default config's)]
//                        [--toro-recompute-preconditioner]
//                        [--toro-refine-rate C (their rate c, default OptimizerConfig's)]
//                        [--local-iterations N --local-refine R (toro passes in 2, default config's)]
//                        [--toro-init given|tree|chordal_rotations|chordal (every toro run, default config's)]
//                        [--toro-first-iteration N (every toro run, default config's)]
// 1) intel_sesync_1728, manhattan_sesync_3500, city10000 from their own initial guess (chained
//    odometry where there is none): each back end / objective (toro with the default configuration,
//    then from the file's guess "(w)" the engine's warm start, warmStartToroConfig(), and "(t)" 100
//    passes of TORO's step alone), final
//    chi2 (g2o), chi2_node_frame, SE-Sync cost, median (and min) wall time and median process CPU time over --repeat N runs
//    (default 1; CPU time is the steadier figure on a shared machine); against best known chi2
//    (44.419, 3533.8, 512.06: minima of the node-frame chi2) and SE-Sync f* (52.35, 6432, 638.6).
// 2) A 1,000-node local map with 200 loop links (synthetic, seeded): median / p99 time per back end.
// 3) ring / ringCity with 100 random false loop closures (seeded): ATE clean, corrupted without and
//    with the safety check.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "cli_usage.h"
#include "splam_mm/core/optimization/graph_optimizer.h"
#include "splam_mm/core/optimization/pose_graph_io.h"
#include "../../test/unit/optimization/grid_walk.h"  // test::gridWalk, test::walkGraph (header-only)

using namespace splam_mm::core;

namespace {

const std::string kDir = std::string(SPLAM_DATA_DIR) + "/pose_graphs/";
double g_epsilon = OptimizerConfig().epsilon;
bool g_recompute = false;  // --toro-recompute-preconditioner: M rebuilt before every toro pass
int g_file_iterations = OptimizerConfig().toro_iterations;  // --file-iterations: toro passes on the files
double g_refine_rate = OptimizerConfig().toro_refine_rate;  // --toro-refine-rate
int g_local_iterations = OptimizerConfig().toro_iterations;  // --local-iterations
int g_local_refine = OptimizerConfig().toro_refine_iterations;  // --local-refine
TreeInitialization g_init = OptimizerConfig().toro_init;  // --toro-init
int g_first = OptimizerConfig().toro_first_iteration;  // --toro-first-iteration

double pct(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

OptimizerConfig cfg(OptimizerBackend b, Objective o, double reject = 0.0) {
  OptimizerConfig c;
  c.backend = b;
  c.objective = o;
  c.max_link_chi2 = reject;
  c.epsilon = g_epsilon;
  c.toro_recompute_preconditioner = g_recompute;
  c.toro_init = g_init;
  c.toro_first_iteration = g_first;
  return c;
}

void benchFiles(int repeats) {
  struct File { const char* name; double chi2_best, fstar; };
  const File files[] = {{"intel_sesync_1728.g2o", 44.419, 52.35}, {"manhattan_sesync_3500.g2o", 3533.8, 6432},
                        {"city10000.g2o", 512.06, 638.6}};
  std::printf("== published benchmarks (root = newest node), toro init %s, first pass %d ==\n", treeInitializationName(g_init), g_first);
  for (const File& f : files) {
    PoseGraph2D g;
    const Status st = readPoseGraph(kDir + f.name, GraphFormat::kAuto, &g);
    if (!st.ok()) { std::printf("%s\n", st.toString().c_str()); continue; }
    std::printf("%s: %zu poses %zu edges, best chi2 %.3f, f* %.4g\n", f.name, g.poses.size(), g.links.size(),
                f.chi2_best, f.fstar);
    const std::pair<OptimizerBackend, Objective> runs[] = {{OptimizerBackend::kToro, Objective::kChi2},
        {OptimizerBackend::kToro, Objective::kChi2NodeFrame},
        {OptimizerBackend::kExact, Objective::kChi2}, {OptimizerBackend::kExact, Objective::kChi2NodeFrame},
        {OptimizerBackend::kExact, Objective::kIsotropic}};
    for (int k = 0; k < 7; ++k) {
      const auto& run = runs[k < 5 ? k : 1];
      OptimizationResult r;
      OptimizerConfig c = cfg(run.first, run.second);
      if (run.first == OptimizerBackend::kToro) c.toro_iterations = g_file_iterations;
      c.toro_refine_rate = g_refine_rate;
      if (k >= 5) {  // from the file's guess: "(w)" the engine's warm start, "(t)" 100 passes of TORO's step alone
        const OptimizerConfig w = warmStartToroConfig();
        c.toro_init = w.toro_init;
        c.toro_first_iteration = w.toro_first_iteration;
        c.toro_refine_rate = w.toro_refine_rate;
        c.toro_iterations = k == 5 ? w.toro_iterations : 100;
        c.toro_refine_iterations = k == 5 ? w.toro_refine_iterations : 0;
      }
      std::vector<double> ms, cpu;
      for (int rep = 0; rep < repeats; ++rep) {
        const std::clock_t c0 = std::clock();
        if (!GraphOptimizer(c).optimize(g, g.poses.rbegin()->first, &r).ok()) break;
        cpu.push_back(1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
        ms.push_back(r.time_ms);
      }
      if (static_cast<int>(ms.size()) < repeats) continue;
      const PoseGraph2D out{r.poses, g.links};
      const double cn = chi2NodeFrame(out), cs = sesyncCost(out);
      std::printf("  %-5s%s %-15s it %3d time %8.1f ms (min %7.1f, cpu %7.1f) | chi2 %12.4f chi2_node_frame %12.4f (%+.3f%% vs best) | "
                  "sesync %10.4f (%+.3f%% vs f*)\n", backendName(run.first), k == 5 ? "(w)" : k == 6 ? "(t)" : "   ", objectiveName(run.second), r.iterations,
                  pct(ms, 0.5), pct(ms, 0.0), pct(cpu, 0.5), chi2(out), cn, 100 * (cn - f.chi2_best) / f.chi2_best, cs, 100 * (cs - f.fstar) / f.fstar);
    }
  }
}

// A robot driving a 1,000-node random walk on a 20 x 20 m grid, revisiting places: 200 loop links
// between nodes within 1 m of each other, odometry with 1 cm / 0.5 deg noise.
void benchLocalMap(int repeats) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  const std::vector<Pose2D> truth = test::gridWalk(&rng, 1000, 9);
  const Eigen::Matrix3d info = Eigen::Vector3d(1e4, 1e4, 1.3e4).asDiagonal();
  auto noisy = [&](int a, int b) {
    return truth[a].inverse() * truth[b] * Pose2D(0.01 * n(rng), 0.01 * n(rng), 0.009 * n(rng));
  };
  const PoseGraph2D g = test::walkGraph(truth, &rng, info, noisy, Pose2D(), 200);
  const int loops = static_cast<int>(g.links.size() - (truth.size() - 1));
  std::printf("== local map: %zu nodes, %d loop links (target <= 20 ms); toro %d + %d refinement passes, init %s, first pass %d ==\n",
              g.poses.size(), loops, g_local_iterations, g_local_refine, treeInitializationName(g_init), g_first);
  for (OptimizerBackend b : {OptimizerBackend::kToro, OptimizerBackend::kExact}) {
    std::vector<double> ms, cpu;
    OptimizationResult r;
    OptimizerConfig c = cfg(b, Objective::kChi2, 50.0);
    if (b == OptimizerBackend::kToro) {
      c.toro_iterations = g_local_iterations;
      c.toro_refine_iterations = g_local_refine;
      c.toro_refine_rate = g_refine_rate;
    }
    for (int k = 0; k < repeats; ++k) {
      const std::clock_t c0 = std::clock();
      GraphOptimizer(c).optimize(g, 1000, &r);
      cpu.push_back(1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
      ms.push_back(r.time_ms);
    }
    std::map<NodeId, Pose2D> t;
    for (int i = 0; i < 1000; ++i) t[i + 1] = truth[i];
    std::printf("  %-5s median %.2f ms p99 %.2f ms (cpu median %.2f ms) | chi2 %.2f | ATE %.4f m (odometry %.4f m) | rejected %zu\n",
                backendName(b), pct(ms, 0.5), pct(ms, 0.99), pct(cpu, 0.5), r.final_chi2, absoluteTrajectoryError(r.poses, t),
                absoluteTrajectoryError(g.poses, t), r.rejected.size());
  }
}

void benchFalseLoops(const std::string& name) {
  PoseGraph2D g, truth;
  if (!readPoseGraph(kDir + name + "/originalDataset/" + name + ".g2o", GraphFormat::kAuto, &g).ok() ||
      !readPoseGraph(kDir + name + "/groundTruth/poses.txt", GraphFormat::kPoseList, &truth).ok()) {
    std::printf("%s: cannot read\n", name.c_str());
    return;
  }
  PoseGraph2D bad = g;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(g.poses.size()) - 1);
  const Eigen::Matrix3d info = g.links.back().information;  // a loop closure's information
  for (int k = 0; k < 100; ++k) {
    int a = pick(rng), b = pick(rng);
    if (std::abs(a - b) < 2) { --k; continue; }
    bad.links.emplace_back(a, b, LinkType::kLoopClosure, Pose2D(0.5, 0.0, 0.0), info);
  }
  std::printf("== %s: %zu poses, %zu edges + 100 false loop closures ==\n", name.c_str(), g.poses.size(), g.links.size());
  for (OptimizerBackend b : {OptimizerBackend::kToro, OptimizerBackend::kExact}) {
    OptimizationResult clean, off, on;
    const NodeId root = g.poses.rbegin()->first;
    GraphOptimizer(cfg(b, Objective::kChi2)).optimize(g, root, &clean);
    GraphOptimizer(cfg(b, Objective::kChi2)).optimize(bad, root, &off);
    GraphOptimizer(cfg(b, Objective::kChi2, 50.0)).optimize(bad, root, &on);
    const double ac = absoluteTrajectoryError(clean.poses, truth.poses);
    const double aon = absoluteTrajectoryError(on.poses, truth.poses);
    size_t false_rejected = 0;
    for (const auto& r : on.rejected) false_rejected += r.link.transform.x == 0.5 && r.link.transform.y == 0.0 ? 1 : 0;
    std::printf("  %-5s ATE clean %.4f m | false loops, no check %.4f m | with check %.4f m (%.2fx clean; %zu rejected, "
                "%zu of them false; %d runs, %d it, %.0f ms; chi2 %.1f dof %zu)\n", backendName(b), ac,
                absoluteTrajectoryError(off.poses, truth.poses), aon, aon / ac, on.rejected.size(), false_rejected,
                on.runs, on.iterations, on.time_ms, on.final_chi2, 3 * (on.kept_links.size() - on.optimized.size() + 1));
  }
}

}  // namespace

const char kUsage[] =
    "usage: splam_bench_optimize [--quick] [--only files|local|loops] [--repeat N] [--epsilon E]\n"
    "                            [--file-iterations N] [--toro-recompute-preconditioner] [--toro-refine-rate C]\n"
    "                            [--local-iterations N] [--local-refine R]\n"
    "                            [--toro-init given|tree|chordal_rotations|chordal] [--toro-first-iteration N]\n"
    "  optimizer back ends on the pose graphs of " SPLAM_DATA_DIR "/pose_graphs, a synthetic local map\n"
    "  and false loop closures (see the header of src/tools/splam_bench_optimize.cpp)\n";

int main(int argc, char** argv) {
  using splam_mm::tools::usageError;
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  bool quick = false;
  int repeats = 1;
  std::string only;  // files | local | loops
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") quick = true;
    else if (a == "--only" && i + 1 < argc) only = argv[++i];
    else if (a == "--epsilon" && i + 1 < argc) g_epsilon = std::atof(argv[++i]);
    else if (a == "--repeat" && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
    else if (a == "--file-iterations" && i + 1 < argc) g_file_iterations = std::max(0, std::atoi(argv[++i]));
    else if (a == "--toro-recompute-preconditioner") g_recompute = true;
    else if (a == "--toro-refine-rate" && i + 1 < argc) g_refine_rate = std::atof(argv[++i]);
    else if (a == "--local-iterations" && i + 1 < argc) g_local_iterations = std::max(0, std::atoi(argv[++i]));
    else if (a == "--local-refine" && i + 1 < argc) g_local_refine = std::max(0, std::atoi(argv[++i]));
    else if (a == "--toro-first-iteration" && i + 1 < argc) g_first = std::max(1, std::atoi(argv[++i]));
    else if (a == "--toro-init" && i + 1 < argc) {
      if (!parseTreeInitialization(argv[++i], &g_init)) {
        return usageError("splam_bench_optimize", "--toro-init needs given, tree, chordal_rotations or chordal", kUsage);
      }
    } else {
      return usageError("splam_bench_optimize", "unknown option or missing value: " + a, kUsage);
    }
  }
  if (!only.empty() && only != "files" && only != "local" && only != "loops") {
    return usageError("splam_bench_optimize", "--only needs files, local or loops", kUsage);
  }
  if (only.empty() || only == "files") benchFiles(repeats);
  if (only.empty() || only == "local") benchLocalMap(quick ? 3 : 21);
  if (only.empty() || only == "loops") {
    benchFalseLoops("ring");
    benchFalseLoops("ringCity");
  }
  return 0;
}
