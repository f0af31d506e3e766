// splam_export: inspects and exports an LTM database (read-only).
//
//   splam_export DB [--g2o OUT.g2o] [--grid PREFIX] [--octomap OUT.bt] [--json]
//
// Prints the database's summary (schema, nodes, links per type, maps, words, statistics); --g2o
// writes the optimized global graph (VERTEX_SE2 / EDGE_SE2), --grid the global occupancy grid in
// map_server format (PREFIX.pgm + PREFIX.yaml), --octomap an OctoMap of the nodes' depth data.
// All in the run's map frame: the global map is the one the live Slam nodelet serves on get_map
// when reopened on this database (Engine::globalMap from the stored map poses), so the grid agrees
// with waypoints and poses recorded during the run.
// The database is opened read-only and never changed: a cleanly closed one is read immutable (from a
// read-only folder, file or mount too; no -wal/-shm left behind), one with a writer attached through
// its WAL (SqliteStoreOptions::read_only). A file that is not splam_mm's is refused as such.
#include <cstdio>
#include <map>
#include <string>

#include "cli_usage.h"
#include "splam_mm/core/engine.h"
#include "splam_mm/core/memory/sqlite_store.h"
#include "splam_mm/core/optimization/pose_graph_io.h"
#include "splam_mm/core/vision/cloud_map.h"

using namespace splam_mm::core;

namespace {

int fail(const Status& s) {
  std::fprintf(stderr, "splam_export: %s\n", s.toString().c_str());
  return 1;
}

Status exportOctoMap(const Engine& engine, const GraphSnapshot& graph, const std::map<NodeId, Pose2D>& poses,
                     const std::string& path) {
  CloudMapConfig cfg;
  std::vector<std::vector<Eigen::Vector3f>> clouds;
  std::vector<PlacedCloud> placed;
  clouds.reserve(graph.nodes.size());
  for (const auto& kv : graph.nodes) {  // one node at a time: its data is dropped once it is a cloud
    std::vector<Node> nodes;
    Status s = engine.memory().loadFromLtm({kv.first}, true, &nodes);
    if (!s.ok()) return s;
    if (nodes.empty() || !poses.count(kv.first)) continue;
    clouds.emplace_back();
    if (!(s = cloudOfNode(nodes[0], cfg, &clouds.back())).ok()) return s;
    const Eigen::Vector3d cam = nodes[0].data.camera.local_transform.translation();
    placed.push_back({poses.at(kv.first), nullptr, cam.cast<float>()});
  }
  for (size_t i = 0; i < placed.size(); ++i) placed[i].cloud = &clouds[i];
  size_t occupied = 0;
  Status s = writeOctoMap(placed, cfg, path, &occupied);
  if (s.ok()) std::printf("octomap: %s, %zu occupied leaves at %.2f m\n", path.c_str(), occupied, cfg.octomap_resolution);
  return s;
}

}  // namespace

const char kUsage[] =
    "usage: splam_export DB [--g2o OUT.g2o] [--grid PREFIX] [--octomap OUT.bt] [--json]\n"
    "  summary of an LTM database (read only); --g2o the optimized graph, --grid PREFIX the occupancy\n"
    "  grid (PREFIX.pgm + PREFIX.yaml), --octomap the 3D map\n";

int main(int argc, char** argv) {
  using splam_mm::tools::usageError;
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  if (argc < 2) return usageError("splam_export", "missing DB", kUsage);
  if (argv[1][0] == '-') return usageError("splam_export", "the first argument is the DB, not " + std::string(argv[1]), kUsage);
  std::string db = argv[1], g2o, grid, octomap;
  bool json = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") json = true;
    else if (i + 1 < argc && a == "--g2o") g2o = argv[++i];
    else if (i + 1 < argc && a == "--grid") grid = argv[++i];
    else if (i + 1 < argc && a == "--octomap") octomap = argv[++i];
    else return usageError("splam_export", "unknown option or missing value: " + a, kUsage);
  }
  Status s;
  SqliteStoreOptions ro;
  ro.read_only = true;
  std::shared_ptr<SqliteStore> store(SqliteStore::open(db, ro, &s).release());
  if (!store) return fail(s);
  StoreSummary sum;
  if (!(s = store->summary(&sum)).ok()) return fail(s);
  GraphSnapshot stored;
  if (!(s = store->loadGraph(&stored)).ok()) return fail(s);
  std::map<int, int> per_type;
  for (const Link& l : stored.links) ++per_type[static_cast<int>(l.type)];
  std::printf("%s: schema %d, %lld nodes, %lld links, %d maps, %lld words, %lld iterations\n", db.c_str(),
              store->schemaVersion(), static_cast<long long>(sum.nodes), static_cast<long long>(sum.links),
              sum.last_map_id, static_cast<long long>(sum.words), static_cast<long long>(sum.last_iteration));
  for (const auto& kv : per_type) {
    std::printf("  %s links: %d\n", linkTypeName(static_cast<LinkType>(kv.first)), kv.second);
  }
  EngineConfig cfg;
  cfg.use_vision = false;
  Engine engine(cfg, store);  // read-only: it loads, optimizes and draws, and never commits
  if (!(s = engine.init(0.0)).ok()) return fail(s);
  GraphSnapshot graph;
  std::map<NodeId, Pose2D> poses;
  if ((!g2o.empty() || !octomap.empty()) && !(s = engine.globalMap(&graph, &poses)).ok()) return fail(s);
  if (!g2o.empty()) {
    PoseGraph2D pg = PoseGraph2D::fromSnapshot(graph);
    for (auto& kv : pg.poses) kv.second = poses.count(kv.first) ? poses.at(kv.first) : kv.second;
    if (!(s = writeG2o(g2o, pg)).ok()) return fail(s);
    std::printf("g2o: %s, %zu vertices, %zu edges (the newest node's map, map frame)\n", g2o.c_str(),
                pg.poses.size(), pg.links.size());
  }
  if (!grid.empty()) {
    OccupancyGrid g;
    if (!(s = engine.occupancyGrid(true, &g)).ok() || !(s = writeMapServerFiles(g, grid)).ok()) return fail(s);
    std::printf("grid: %s.pgm / .yaml, %d x %d cells at %.2f m\n", grid.c_str(), g.width, g.height, g.resolution);
  }
  if (!octomap.empty() && !(s = exportOctoMap(engine, graph, poses, octomap)).ok()) return fail(s);
  if (json) {
    std::printf("{\"nodes\": %lld, \"links\": %lld, \"maps\": %d, \"words\": %lld}\n",
                static_cast<long long>(sum.nodes), static_cast<long long>(sum.links), sum.last_map_id,
                static_cast<long long>(sum.words));
  }
  return 0;
}
