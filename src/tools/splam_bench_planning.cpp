// Planning benchmark (issue 7).
//   splam_bench_planning [--quick] [--background | --heap [--fixed] | --db FILE]
// 1) TPP (TopologicalPlanner::plan, index building included) against global-graph size, up to the
//    paper's 24,002 nodes: a synthetic multi-session map (seeded) of laps around a 40 m x 20 m
//    corridor loop, one node every 0.5 m, laps alternating direction, every node linked to its
//    predecessor (neighbor) and to the nodes at the same place in the 4 previous laps (loop closure
//    or proximity, 1 in 14 skipped): ~4.6 links per node, 110,923 at 24,002 nodes. Start: the newest
//    node; goal: the far side of the first lap. Median and max of 5 runs (the paper: 2.4 s at 24,002
//    nodes; target <= 50 ms).
// 2) The global map behind a planning request (Engine::globalMap, what the TPP waits for before it
//    plans) on the same maps: assembling it from stored map poses, and a full optimization.
// 3) A* (planGridPath) on a 400 x 400 costmap (0.05 m, seeded random boxes, inflated), corner to
//    corner; buildCostmap time; DWA command time on that costmap.
// 4) --background (only this): the Slam nodelet's background global-map optimization (issue 16) on
//    the same maps, with link measurements noisy (1 cm, 0.002 rad) and the LTM nodes' stored map
//    poses drifting (a heading random walk of 0.0005 rad per node: what a local map leaves behind
//    without the LTM loop closures), stored in a SqliteStore; the newest 300 nodes are the local map
//    at their true poses. Times the snapshot (what the thread and get_map hold the engine lock for:
//    SqliteStore::loadGraph + assembleGlobalPoses, as Engine::globalMapSnapshot without Memory's
//    merge of its RAM nodes), the exact optimization of a snapshot 100 nodes older (the thread's,
//    outside the lock) and the combination get_map serves; ATE of the assembled and served maps.
// 5) --heap (only this): the memory that optimization leaves resident. One thread of its own, as the
//    Slam nodelet's, takes the snapshot and optimizes it at 2k, 6k, 10k (--quick: 2k, 4k) nodes, keeping
//    each result; RSS and malloc's heap (in use / held) after each round, and after one releaseFreeHeap at
//    the end. glibc's default thresholds, or with --fixed fixMallocThresholds() first (as the engine).
// 6) --db FILE (only this): TPP on a real database's global map (read-only; e.g. the long-term run's
//    long_term.db): every node with a stored map pose, from the newest node to each labeled waypoint,
//    5 runs each: wall and thread CPU ms, so a figure measured in the nodelet on a loaded machine can
//    be told apart from the search's own cost.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "cli_usage.h"
#include "process_memory.h"
#include "splam_mm/core/common/heap.h"
#include "splam_mm/core/geometry/trajectory.h"
#include "splam_mm/core/memory/sqlite_store.h"
#include "splam_mm/core/optimization/global_map.h"
#include "splam_mm/core/optimization/global_guess.h"
#include "splam_mm/core/optimization/graph_optimizer.h"
#include "splam_mm/core/planning/dwa.h"
#include "splam_mm/core/planning/grid_planner.h"
#include "splam_mm/core/planning/topological_planner.h"

using namespace splam_mm::core;

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
// CPU time of this thread (ms): steadier than wall time on a shared machine.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

// Pose at arc length s (m) around the 40 x 20 m rectangle, counterclockwise, facing forward.
Pose2D loopPose(double s) {
  const double w = 40.0, h = 20.0, per = 2 * (w + h);
  s = std::fmod(s, per);
  if (s < w) return Pose2D(s, 0, 0);
  if (s < w + h) return Pose2D(w, s - w, M_PI / 2);
  if (s < 2 * w + h) return Pose2D(w - (s - w - h), h, M_PI);
  return Pose2D(0, h - (s - 2 * w - h), -M_PI / 2);
}

void buildMap(int nodes, GraphSnapshot* graph, std::map<NodeId, Pose2D>* poses) {
  const int per_lap = 240, laps_per_session = 10;
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (int i = 0; i < nodes; ++i) {
    const int lap = i / per_lap, k = i % per_lap;
    const bool ccw = lap % 2 == 0;
    Pose2D p = loopPose(0.5 * (ccw ? k : per_lap - k));
    if (!ccw) p.theta = normalizeAngle(p.theta + M_PI);
    p.x += noise(rng);
    p.y += noise(rng);
    GraphNode n;
    n.id = i + 1;
    n.map_id = lap / laps_per_session;
    n.pose = p;
    graph->nodes[n.id] = n;
    (*poses)[n.id] = p;
    if (i > 0) graph->links.emplace_back(i, i + 1, LinkType::kNeighbor, (*poses)[i].inverse() * p);
    for (int back = 1; back <= 4; ++back) {
      // The node at the same place `back` laps earlier (laps alternate direction).
      const int prev_lap = lap - back;
      if (prev_lap < 0 || (i + back) % 14 == 0) continue;
      const int prev_k = (prev_lap % 2 == lap % 2) ? k : (per_lap - k) % per_lap;
      const NodeId other = static_cast<NodeId>(prev_lap) * per_lap + prev_k + 1;
      graph->links.emplace_back(i + 1, other, back == 1 ? LinkType::kProximity : LinkType::kLoopClosure,
                                p.inverse() * (*poses)[other]);
    }
  }
}

void benchTpp(bool quick) {
  std::printf("TPP (5 runs): nodes links | path: nodes reverse cost expanded | wall ms: median min max | "
              "CPU ms: median, index only\n");
  std::vector<int> sizes = {1002, 6002, 12002, 24002};
  if (quick) sizes = {1002, 6002};
  for (int n : sizes) {
    GraphSnapshot graph;
    std::map<NodeId, Pose2D> poses;
    buildMap(n, &graph, &poses);
    TopologicalPlanner planner;
    std::vector<double> times, cpu;
    TopologicalPath path;
    for (int run = 0; run < 5; ++run) {
      const double c0 = threadCpuMs();
      const auto t0 = Clock::now();
      const Status st = planner.plan(graph, poses, n, {120, ""}, &path);
      times.push_back(msSince(t0));
      cpu.push_back(threadCpuMs() - c0);
      if (!st.ok()) std::printf("  failed: %s\n", st.message().c_str());
    }
    std::vector<double> build;  // goal = start: the index is built, no search
    for (int run = 0; run < 5; ++run) {
      TopologicalPath none;
      const double c0 = threadCpuMs();
      planner.plan(graph, poses, n, {n, ""}, &none);
      build.push_back(threadCpuMs() - c0);
    }
    for (auto* v : {&times, &cpu, &build}) std::sort(v->begin(), v->end());
    std::printf("  %6d %7zu | %4zu %3zu %6.2f %7zu | %7.2f %7.2f %7.2f | %7.2f %7.2f\n", n, graph.links.size(),
                path.ids.size(), path.reverse_links, path.cost, path.expanded_states, times[2], times[0], times[4],
                cpu[2], build[2]);
  }
}

// Engine::globalMap on the synthetic maps: the newest 300 nodes are the local map (current poses),
// the others are in LTM with their stored map poses. Assembling the guess (what is served above
// global_map/optimize_max_nodes), then each back end's full optimization (served below it).
void benchGlobalMap(bool quick) {
  std::printf("Global map as Engine::globalMap (300 local-map nodes, the rest LTM with stored map poses; 3 runs): "
              "nodes | stage | wall ms median max | CPU ms median\n");
  std::vector<int> sizes = {1002, 6002, 24002};
  if (quick) sizes = {1002};
  for (int n : sizes) {
    GraphSnapshot graph;
    std::map<NodeId, Pose2D> truth, known;
    buildMap(n, &graph, &truth);
    for (auto& kv : graph.nodes) {
      if (kv.first > n - 300) {
        known[kv.first] = truth.at(kv.first);
      } else {
        kv.second.has_map_pose = true;
        kv.second.map_pose = truth.at(kv.first);
      }
    }
    std::map<NodeId, Pose2D> guess;
    auto run = [&](const char* stage, const std::function<void()>& f) {
      std::vector<double> wall, cpu;
      for (int r = 0; r < 3; ++r) {
        const double c0 = threadCpuMs();
        const auto t0 = Clock::now();
        f();
        wall.push_back(msSince(t0));
        cpu.push_back(threadCpuMs() - c0);
      }
      std::sort(wall.begin(), wall.end());
      std::sort(cpu.begin(), cpu.end());
      std::printf("  %6d | %-22s | %8.1f %8.1f | %8.1f\n", n, stage, wall[1], wall[2], cpu[1]);
    };
    run("assemble (served)", [&] { guess = assembleGlobalPoses(graph, known); });
    PoseGraph2D g = PoseGraph2D::fromSnapshot(graph);
    for (auto& kv : g.poses) kv.second = guess.at(kv.first);
    for (OptimizerBackend backend : {OptimizerBackend::kExact, OptimizerBackend::kToro}) {
      OptimizerConfig cfg = warmStartToroConfig();  // the engine's, as Engine::globalMap
      cfg.backend = backend;
      cfg.toro_init = TreeInitialization::kGiven;
      cfg.max_link_chi2 = 0.0;
      OptimizationResult r;
      const bool exact = backend == OptimizerBackend::kExact;
      if (!exact && n > 6002) {
        std::printf("  %6d | %-22s | (skipped: ~32 s CPU per run at 24,002 nodes, measured once)\n", n, "+ toro optimization");
        continue;
      }
      run(exact ? "+ exact optimization" : "+ toro optimization", [&] { GraphOptimizer(cfg).optimize(g, n, &r); });
    }
  }
}

// The synthetic map of buildMap with noisy links and drifting stored map poses, written to `store`.
Status storeDriftingMap(int n, LongTermStore* store, GraphSnapshot* graph, std::map<NodeId, Pose2D>* truth) {
  buildMap(n, graph, truth);
  std::mt19937 rng(11);
  std::normal_distribution<double> pos(0.0, 0.01), rot(0.0, 0.002), walk(0.0, 0.0005);
  for (Link& l : graph->links) l.transform = l.transform * Pose2D(pos(rng), pos(rng), rot(rng));
  std::vector<Node> nodes(graph->nodes.size());
  WriteBatch batch;
  Pose2D drifted = truth->begin()->second;
  size_t k = 0;
  for (const auto& kv : graph->nodes) {
    if (kv.first > 1) {
      drifted = drifted * truth->at(kv.first - 1).inverse() * truth->at(kv.first) * Pose2D(0, 0, walk(rng));
    }
    Node& node = nodes[k++];
    node.id = kv.first;
    node.map_id = kv.second.map_id + 1;
    node.pose = kv.second.pose;
    node.stamp = static_cast<double>(kv.first);
    if (batch.new_maps.empty() || batch.new_maps.back().first != node.map_id) {
      batch.new_maps.emplace_back(node.map_id, node.stamp);
    }
    batch.new_nodes.push_back(&node);
    if (kv.first <= n - 300) batch.map_poses.emplace_back(kv.first, drifted);
  }
  batch.added_links = graph->links;
  return store->commit(batch);
}

// Engine::globalMapSnapshot's work on a graph loaded from the store: the local map is the nodes
// in (newest - 300, newest] at their true poses.
GlobalMapSnapshot snapshotOf(GraphSnapshot graph, NodeId newest, const std::map<NodeId, Pose2D>& truth) {
  GlobalMapSnapshot snap;
  for (auto it = graph.nodes.upper_bound(newest); it != graph.nodes.end();) it = graph.nodes.erase(it);
  graph.links.erase(std::remove_if(graph.links.begin(), graph.links.end(),
                                   [newest](const Link& l) { return l.from > newest || l.to > newest; }),
                    graph.links.end());
  for (auto& kv : graph.nodes) {
    if (kv.first > newest - 300) snap.current[kv.first] = truth.at(kv.first);
  }
  snap.assembled = assembleGlobalPoses(graph, snap.current);
  snap.graph = std::move(graph);
  return snap;
}

double ateOf(const std::map<NodeId, Pose2D>& poses, const std::map<NodeId, Pose2D>& truth) {
  std::vector<Pose2D> est, ref;
  for (const auto& kv : poses) est.push_back(kv.second), ref.push_back(truth.at(kv.first));
  return absoluteTrajectoryError(est, ref);
}

/** storeDriftingMap on a new database at `db` (an earlier one is removed first). */
Status freshDriftingMap(const std::string& db, int n, std::unique_ptr<SqliteStore>* store, GraphSnapshot* built,
                        std::map<NodeId, Pose2D>* truth) {
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db + suffix).c_str());
  Status s;
  *store = SqliteStore::open(db, SqliteStoreOptions(), &s);
  if (*store) s = storeDriftingMap(n, store->get(), built, truth);
  return s;
}

void benchBackground(bool quick) {
  std::printf("Background global-map optimization (issue 16; drifting stored map poses, noisy links): nodes | "
              "snapshot wall ms median max (3 runs; loadGraph's median) | exact optimization of the "
              "snapshot 100 nodes older: wall s, CPU s | combine ms | ATE m: assembled, served\n");
  std::vector<int> sizes = {2002, 10002, 24002};
  if (quick) sizes = {2002};
  for (int n : sizes) {
    const std::string db = "/tmp/splam_bench_background_" + std::to_string(::getpid()) + ".db";
    GraphSnapshot built;
    std::map<NodeId, Pose2D> truth;
    std::unique_ptr<SqliteStore> store;
    Status s = freshDriftingMap(db, n, &store, &built, &truth);
    if (!s.ok()) {
      std::printf("  %6d | failed: %s\n", n, s.toString().c_str());
      continue;
    }
    std::vector<double> snap_ms, load_ms;
    GlobalMapSnapshot now;
    for (int r = 0; r < 3; ++r) {
      const auto t0 = Clock::now();
      GraphSnapshot loaded;
      s = store->loadGraph(&loaded);
      load_ms.push_back(msSince(t0));
      now = snapshotOf(std::move(loaded), n, truth);
      snap_ms.push_back(msSince(t0));
    }
    std::sort(snap_ms.begin(), snap_ms.end());
    std::sort(load_ms.begin(), load_ms.end());
    const GlobalMapSnapshot older = snapshotOf(now.graph, n - 100, truth);
    std::map<NodeId, Pose2D> cache;
    const double c0 = threadCpuMs();
    const auto t0 = Clock::now();
    s = optimizeGlobalMap(older, warmStartToroConfig(), OptimizerBackend::kExact, &cache);
    const double opt_s = msSince(t0) / 1e3, opt_cpu = (threadCpuMs() - c0) / 1e3;
    const auto t1 = Clock::now();
    const std::map<NodeId, Pose2D> served = combineGlobalMap(cache, now);
    const double combine_ms = msSince(t1);
    std::printf("  %6d | %7.1f %7.1f (loadGraph %6.1f) | %6.2f %6.2f%s | %6.1f | %6.3f %6.3f\n", n, snap_ms[1],
                snap_ms[2], load_ms[1], opt_s, opt_cpu,
                s.ok() ? "" : (" (" + s.message() + ")").c_str(), combine_ms, ateOf(now.assembled, truth),
                ateOf(served, truth));
    store.reset();
    for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db + suffix).c_str());
  }
}

void benchHeap(bool quick, bool fixed) {
  if (fixed && !fixMallocThresholds()) std::printf("fixMallocThresholds: not supported here\n");
  std::printf("Memory left by the background global-map optimization (issue 16): nodes | RSS MiB after the "
              "round, heap in use / held MiB (no release between rounds; malloc "
              "thresholds %s)\n", fixed ? "fixed" : "glibc's defaults");
  std::vector<int> sizes = {2002, 6002, 10002};
  if (quick) sizes = {2002, 4002};
  std::map<NodeId, Pose2D> cache;  // the kept result, as the nodelet's GlobalCache
  for (int n : sizes) {
    const std::string db = "/tmp/splam_bench_heap_" + std::to_string(::getpid()) + ".db";
    GraphSnapshot built;
    std::map<NodeId, Pose2D> truth;
    std::unique_ptr<SqliteStore> store;
    Status s = freshDriftingMap(db, n, &store, &built, &truth);
    built = GraphSnapshot();
    std::thread worker([&] {
      GraphSnapshot loaded;
      if (s.ok()) s = store->loadGraph(&loaded);
      const GlobalMapSnapshot snap = snapshotOf(std::move(loaded), n, truth);
      std::map<NodeId, Pose2D> poses;
      if (s.ok()) s = optimizeGlobalMap(snap, warmStartToroConfig(), OptimizerBackend::kExact, &poses);
      cache = std::move(poses);
    });
    worker.join();
    store.reset();
    for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db + suffix).c_str());
    const splam_mm::tools::ProcessMemory a = splam_mm::tools::processMemory();
    std::printf("  %6d%s | %6.1f, %6.1f / %6.1f\n", n, s.ok() ? "" : " (failed)", a.rss_kb / 1024.0,
                a.heap_in_use / 1048576.0, a.heap_held / 1048576.0);
  }
  releaseFreeHeap();
  const splam_mm::tools::ProcessMemory b = splam_mm::tools::processMemory();
  std::printf("  after releaseFreeHeap | %6.1f, %6.1f / %6.1f\n", b.rss_kb / 1024.0, b.heap_in_use / 1048576.0,
              b.heap_held / 1048576.0);
}

int benchDatabase(const std::string& db) {
  SqliteStoreOptions ro;
  ro.read_only = true;
  Status s;
  std::unique_ptr<SqliteStore> store = SqliteStore::open(db, ro, &s);
  GraphSnapshot graph;
  if (store) s = store->loadGraph(&graph);
  if (!store || !s.ok()) {
    std::fprintf(stderr, "splam_bench_planning: %s: %s\n", db.c_str(), s.toString().c_str());
    return 1;
  }
  std::map<NodeId, Pose2D> poses;
  std::map<std::string, NodeId> labels;  // the newest node of each label, as resolveGoal
  for (const auto& kv : graph.nodes) {
    if (kv.second.has_map_pose) poses[kv.first] = kv.second.map_pose;
    if (!kv.second.label.empty()) labels[kv.second.label] = kv.first;
  }
  if (poses.empty() || labels.empty()) {
    std::fprintf(stderr, "splam_bench_planning: %s: no node with a stored map pose, or no label\n", db.c_str());
    return 1;
  }
  const NodeId start = poses.rbegin()->first;
  std::printf("TPP on %s: %zu nodes (%zu with a map pose), %zu links; from node %lld (5 runs each)\n", db.c_str(),
              graph.nodes.size(), poses.size(), graph.links.size(), static_cast<long long>(start));
  std::printf("  goal: path nodes, expanded | wall ms: median max | CPU ms: median max\n");
  TopologicalPlanner planner;
  for (const auto& kv : labels) {
    std::vector<double> wall, cpu;
    TopologicalPath path;
    for (int run = 0; run < 5; ++run) {
      const double c0 = threadCpuMs();
      const auto t0 = Clock::now();
      s = planner.plan(graph, poses, start, {kNoNode, kv.first}, &path);
      wall.push_back(msSince(t0));
      cpu.push_back(threadCpuMs() - c0);
    }
    std::sort(wall.begin(), wall.end());
    std::sort(cpu.begin(), cpu.end());
    if (!s.ok()) std::printf("  %s: %s\n", kv.first.c_str(), s.message().c_str());
    else std::printf("  %s: %zu, %zu | %.2f %.2f | %.2f %.2f\n", kv.first.c_str(), path.ids.size(),
                     path.expanded_states, wall[2], wall[4], cpu[2], cpu[4]);
  }
  return 0;
}

void benchGrid() {
  OccupancyGrid g;
  g.resolution = 0.05;
  g.width = g.height = 400;
  g.cells.assign(400 * 400, OccupancyGrid::kFree);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pos(20, 360), size(4, 30);
  for (int b = 0; b < 60; ++b) {
    const int c0 = pos(rng), r0 = pos(rng), w = size(rng), h = size(rng);
    for (int r = r0; r < r0 + h; ++r)
      for (int c = c0; c < c0 + w; ++c) g.cells[static_cast<size_t>(r) * 400 + c] = OccupancyGrid::kOccupied;
  }
  for (int i = 0; i < 400; ++i) {  // walls
    g.cells[i] = g.cells[399 * 400 + i] = g.cells[i * 400] = g.cells[i * 400 + 399] = OccupancyGrid::kOccupied;
  }
  GridPlannerConfig config;
  Costmap m;
  std::vector<double> build, astar, dwa;
  GridPath path;
  Status st;
  for (int run = 0; run < 5; ++run) {
    auto t0 = Clock::now();
    buildCostmap(g, config.costmap, &m);
    build.push_back(msSince(t0));
    t0 = Clock::now();
    st = planGridPath(m, Pose2D(0.5, 0.5, 0), Pose2D(19.5, 19.5, 0), config, &path);
    astar.push_back(msSince(t0));
    DwaConfig dc;
    DwaCommand cmd;
    t0 = Clock::now();
    computeDwaCommand(m, path.poses[10], 0.3, 0.0, selectLookahead(path.poses, path.poses[10], 1.0), dc, &cmd);
    dwa.push_back(msSince(t0));
  }
  for (auto* v : {&build, &astar, &dwa}) std::sort(v->begin(), v->end());
  std::printf("Grid 400x400 (0.05 m, 60 boxes): A* %s, %zu cells, cost %.2f m\n", st.ok() ? "ok" : st.message().c_str(),
              path.cells.size(), path.cost);
  std::printf("  buildCostmap median %.2f ms max %.2f | A* median %.2f ms max %.2f | DWA (7x21 samples, 2 s) "
              "median %.3f ms max %.3f\n", build[2], build[4], astar[2], astar[4], dwa[2], dwa[4]);
}

}  // namespace

const char kUsage[] =
    "usage: splam_bench_planning [--quick] [--background | --heap [--fixed] | --db FILE]\n"
    "  TPP planning and global map time against global graph size (synthetic, seeded), A* and DWA on a\n"
    "  400 x 400 costmap; --quick stops at smaller maps; --background: only the background global-map\n"
    "  optimization (snapshot, optimization, combination, ATE) at 2k, 10k and 24k nodes; --db: TPP on a\n"
    "  database's global map (read-only), newest node to each labeled waypoint, wall and CPU\n";

int main(int argc, char** argv) {
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  bool quick = false, background = false, heap = false, fixed = false;
  std::string db;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) quick = true;
    else if (std::strcmp(argv[i], "--background") == 0) background = true;
    else if (std::strcmp(argv[i], "--heap") == 0) heap = true;
    else if (std::strcmp(argv[i], "--fixed") == 0) fixed = true;
    else if (std::strcmp(argv[i], "--db") == 0 && i + 1 < argc) db = argv[++i];
    else return splam_mm::tools::usageError("splam_bench_planning", std::string("unknown option ") + argv[i], kUsage);
  }
  if (!db.empty()) return benchDatabase(db);
  if (heap) {
    benchHeap(quick, fixed);
    return 0;
  }
  if (background) {
    benchBackground(quick);
    return 0;
  }
  benchTpp(quick);
  benchGlobalMap(quick);
  benchGrid();
  return 0;
}
