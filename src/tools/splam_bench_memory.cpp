// Benchmark of the memory (issue "memory"): synthetic growth with realistic node sizes and T
// enforced, global-graph reads at the paper's 11-session size, retrieval of nodes with their data,
// database bytes per node and resident memory. Prints figures; asserts nothing.
//
//   splam_bench_memory [--nodes N] [--db PATH] [--cost-per-wm-node S] [--seed N] [--keep]
//
// The iteration time handed to the memory is a model of the loop-closure cost, linear in WM size
// (--cost-per-wm-node seconds per WM node, default 1e-4 s, so T = 0.2 s is reached at ~2000 WM
// nodes), plus the measured time of the memory's own work. Everything the memory does is measured.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_usage.h"
#include "splam_mm/core/memory/memory.h"
#include "splam_mm/core/memory/sqlite_store.h"
#include "output_database.h"
#include "process_memory.h"
#include "sample_stats.h"

using namespace splam_mm::core;
using Clock = std::chrono::steady_clock;

namespace {

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Figures {
  std::vector<double> v;
  void add(double x) { v.push_back(x); }
  double quantile(double q) const { return splam_mm::tools::quantile(v, q); }
  std::string summary() {
    char buf[128];
    std::snprintf(buf, sizeof(buf), "median %.3f ms  p99 %.3f ms  max %.3f ms  (n=%zu)",
                  quantile(0.5), quantile(0.99), quantile(1.0), v.size());
    return buf;
  }
};

long rssKb() { return splam_mm::tools::processMemory().rss_kb; }

long long fileBytes(const std::string& path) {
  struct stat st;
  long long total = 0;
  for (const char* suffix : {"", "-wal"}) {
    if (stat((path + suffix).c_str(), &st) == 0) total += st.st_size;
  }
  return total;
}

/** A pool of realistic encoded images: textured indoor-like colour frames and noisy depth. */
struct BlobPool {
  std::vector<std::vector<uint8_t>> jpegs, pngs;
  explicit BlobPool(std::mt19937& rng, int count) {
    std::uniform_int_distribution<int> u(0, 255);
    for (int i = 0; i < count; ++i) {
      cv::Mat rgb(480, 640, CV_8UC3);
      cv::randn(rgb, cv::Scalar(110, 120, 130), cv::Scalar(25, 25, 25));
      cv::GaussianBlur(rgb, rgb, cv::Size(0, 0), 1.2);
      for (int k = 0; k < 40; ++k) {
        cv::Point a(u(rng) * 640 / 256, u(rng) * 480 / 256), b(u(rng) * 640 / 256, u(rng) * 480 / 256);
        cv::rectangle(rgb, a, b, cv::Scalar(u(rng), u(rng), u(rng)), k % 3 == 0 ? -1 : 2);
      }
      cv::Mat depth(480, 640, CV_16UC1);
      for (int r = 0; r < 480; ++r) {
        for (int c = 0; c < 640; ++c) {
          depth.at<uint16_t>(r, c) = static_cast<uint16_t>(1500 + 2 * c + r + (u(rng) % 16));
        }
      }
      std::vector<uint8_t> j, p;
      cv::imencode(".jpg", rgb, j, {cv::IMWRITE_JPEG_QUALITY, 90});
      cv::imencode(".png", depth, p);
      jpegs.push_back(std::move(j));
      pngs.push_back(std::move(p));
    }
  }
};

Node makeNode(int64_t i, const BlobPool& pool, std::mt19937& rng) {
  std::uniform_real_distribution<float> uf(-4.f, 4.f);
  std::uniform_int_distribution<int> byte(0, 255);
  Node n;
  n.pose = Pose2D(0.5 * static_cast<double>(i), std::sin(0.01 * i), 0.001 * i);
  n.stamp = static_cast<double>(i);
  n.data.rgb_jpeg = pool.jpegs[i % pool.jpegs.size()];
  n.data.depth_png = pool.pngs[i % pool.pngs.size()];
  n.data.scan.points.resize(683);
  for (auto& p : n.data.scan.points) p = Eigen::Vector2f(uf(rng), uf(rng));
  n.data.scan.laser_pose = Pose2D(0.145, 0, 0);
  n.data.camera.fx = n.data.camera.fy = 525;
  n.data.camera.width = 640;
  n.data.camera.height = 480;
  n.words.resize(400);
  for (size_t k = 0; k < n.words.size(); ++k) {
    VisualWord& w = n.words[k];
    w.word_id = static_cast<WordId>((i * 400 + static_cast<int64_t>(k)) % 2000000);
    w.keypoint.x = uf(rng) + 320;
    w.keypoint.y = uf(rng) + 240;
    w.point = Eigen::Vector3f(uf(rng), uf(rng), uf(rng));
    w.has_point = true;
    w.descriptor.resize(128);
    for (auto& b : w.descriptor) b = static_cast<uint8_t>(byte(rng));
  }
  return n;
}

struct Options {
  int64_t nodes = 100000;
  std::string db = "/tmp/splam_bench_memory.db";
  double cost_per_wm_node = 1e-4;
  unsigned seed = 1;
  bool keep = false;
};

void removeDb(const std::string& path) {
  for (const char* s : {"", "-wal", "-shm"}) std::remove((path + s).c_str());
}

std::shared_ptr<SqliteStore> openStore(const std::string& path) {
  // Replaces a splam_mm database left by an earlier run; anything else at the path is refused.
  Status s = splam_mm::tools::prepareOutputDatabase("splam_bench_memory", path, true);
  if (!s.ok()) {
    std::fprintf(stderr, "%s\n", s.toString().c_str());
    return nullptr;
  }
  std::shared_ptr<SqliteStore> store(SqliteStore::open(path, {}, &s).release());
  if (!store) std::fprintf(stderr, "cannot open %s: %s\n", path.c_str(), s.toString().c_str());
  return store;
}

}  // namespace

namespace {

int growth(const Options& o, std::mt19937& rng) {
  auto store = openStore(o.db);
  if (!store) return 1;
  MemoryConfig cfg;  // the paper's defaults: S = 20, T = 0.2 s, M = 2
  Memory memory(cfg, store);
  Status s = memory.init(0.0);
  if (!s.ok()) return std::fprintf(stderr, "%s\n", s.toString().c_str()), 1;
  BlobPool pool(rng, 8);
  std::printf("blobs: jpeg %zu B, depth png %zu B, scan 683 points, 400 words x 128 B\n",
              pool.jpegs[0].size(), pool.pngs[0].size());
  Figures add, retrieve, end, total;
  size_t transferred = 0, retrieved = 0, wm_max_after_t = 0, wm_at_t = 0;
  long rss_at_t = -1, rss_max_after_t = 0;
  int64_t t_reached = -1;
  double end_ms_with_transfer = 0.0;
  int64_t wal_max = 0;  // largest -wal file seen after any commit (bytes)
  for (int64_t i = 1; i <= o.nodes; ++i) {
    Node n = makeNode(i, pool, rng);
    const auto t0 = Clock::now();
    memory.addNode(std::move(n));
    const double add_ms = msSince(t0);
    NodeId hypothesis = kNoNode;
    if (!memory.wm().empty()) {  // a loop-closure hypothesis on a random WM node
      auto it = memory.wm().begin();
      std::advance(it, std::uniform_int_distribution<size_t>(0, memory.wm().size() - 1)(rng) % 64);
      hypothesis = *it;
    }
    const auto t1 = Clock::now();
    const RetrievalResult rr = memory.retrieve(hypothesis);
    const double retrieve_ms = msSince(t1);
    const double modelled = o.cost_per_wm_node * static_cast<double>(memory.wm().size());
    const auto t2 = Clock::now();
    const IterationResult ir = memory.endIteration(modelled + (add_ms + retrieve_ms) / 1000.0);
    const double end_ms = msSince(t2);
    if (!ir.store_status.ok()) return std::fprintf(stderr, "%s\n", ir.store_status.toString().c_str()), 1;
    wal_max = std::max(wal_max, store->walStatus().wal_bytes);
    if (t_reached < 0 && ir.requested_transfers > 0) {
      t_reached = i;
      wm_at_t = memory.wm().size();
      rss_at_t = rssKb();
    }
    if (t_reached >= 0) {
      add.add(add_ms);
      retrieve.add(retrieve_ms);
      end.add(end_ms);
      total.add(add_ms + retrieve_ms + end_ms);
      transferred += ir.transferred.size();
      retrieved += rr.retrieved.size();
      if (!ir.transferred.empty()) end_ms_with_transfer += end_ms;
      wm_max_after_t = std::max(wm_max_after_t, memory.wm().size());
    }
    if (i % 10000 == 0 || i == o.nodes) {
      const long rss = rssKb();
      if (t_reached >= 0) rss_max_after_t = std::max(rss_max_after_t, rss);
      const WalStatus w = store->walStatus();
      std::printf("  %7lld nodes: WM %5zu  LTM %7zu  RSS %6.1f MiB  db %.2f GB  wal %.1f MB (max %.1f)\n",
                  static_cast<long long>(i), memory.wm().size(), memory.ltmSize(), rss / 1024.0,
                  fileBytes(o.db) / 1e9, w.wal_bytes / 1e6, wal_max / 1e6);
      std::fflush(stdout);
    }
  }
  std::printf("T first exceeded at node %lld with WM %zu; afterwards WM max %zu\n",
              static_cast<long long>(t_reached), wm_at_t, wm_max_after_t);
  std::printf("per iteration after T (memory work only):\n");
  std::printf("  add node (STM update)      %s\n", add.summary().c_str());
  std::printf("  retrieval (<= M = 2 nodes) %s  (%zu nodes retrieved)\n", retrieve.summary().c_str(), retrieved);
  std::printf("  commit + transfer          %s\n", end.summary().c_str());
  std::printf("  all memory work            %s\n", total.summary().c_str());
  std::printf("transfer: %zu nodes, %.3f ms per node amortized (whole commit of the iterations that"
              " transferred / nodes transferred)\n",
              transferred, transferred ? end_ms_with_transfer / transferred : 0.0);
  std::printf("RSS: %.1f MiB when T was first reached, %.1f MiB max afterwards\n", rss_at_t / 1024.0,
              rss_max_after_t / 1024.0);
  const WalStatus w = store->walStatus();
  std::printf("WAL: max %.1f MB after any commit (bound %.1f MB), %d background checkpoints, %d forced "
              "in a commit\n", wal_max / 1e6, SqliteStoreOptions().max_wal_bytes / 1e6,
              w.background_checkpoints, w.forced_checkpoints);
  store->checkpoint();
  std::printf("database: %.3f GB, %.1f kB per node\n", fileBytes(o.db) / 1e9,
              fileBytes(o.db) / 1e3 / static_cast<double>(memory.totalNodes()));
  Figures global;
  for (int k = 0; k < 5; ++k) {
    GraphSnapshot g;
    const auto t0 = Clock::now();
    memory.globalMap(&g);
    global.add(msSince(t0));
  }
  std::printf("global map of the grown database (%zu nodes, via Memory::globalMap): %s\n",
              memory.totalNodes(), global.summary().c_str());
  Figures load2;
  std::uniform_int_distribution<NodeId> pick(1, memory.lastNodeId());
  for (int k = 0; k < 200 && memory.ltmSize() >= 2; ++k) {
    std::vector<NodeId> ids;
    while (ids.size() < 2) {
      const NodeId id = pick(rng);
      if (memory.inLtm(id)) ids.push_back(id);
    }
    std::vector<Node> out;
    const auto t0 = Clock::now();
    memory.loadFromLtm(ids, true, &out);
    load2.add(msSince(t0));
  }
  std::printf("reading 2 random LTM nodes with all their data: %s\n", load2.summary().c_str());
  return 0;
}

int graphRead(const Options& o, std::mt19937& rng) {
  const std::string path = o.db + ".graph";
  auto store = openStore(path);
  if (!store) return 1;
  const int64_t kNodes = 24002, kLinks = 113368;
  std::vector<Node> nodes(kNodes);
  WriteBatch batch;
  for (int64_t i = 0; i < kNodes; ++i) {
    nodes[i].id = i + 1;
    nodes[i].map_id = static_cast<MapId>(1 + i / 2200);
    nodes[i].pose = Pose2D(0.5 * i, 0.0, 0.0);
    nodes[i].data.scan.points.resize(683);
    batch.new_nodes.push_back(&nodes[i]);
  }
  std::set<std::pair<NodeId, NodeId>> pairs;
  for (NodeId i = 1; i < kNodes; ++i) pairs.insert({i, i + 1});
  std::uniform_int_distribution<NodeId> pick(1, kNodes);
  while (static_cast<int64_t>(pairs.size()) < kLinks) {
    NodeId a = pick(rng), b = pick(rng);
    if (a == b) continue;
    pairs.insert({std::min(a, b), std::max(a, b)});
  }
  for (const auto& p : pairs) {
    batch.added_links.emplace_back(p.first, p.second, p.second == p.first + 1 ? LinkType::kNeighbor
                                                                               : LinkType::kLoopClosure,
                                   Pose2D(0.5, 0.0, 0.0), Eigen::Matrix3d::Identity() * 100.0);
  }
  Status s = store->commit(batch);
  if (!s.ok()) return std::fprintf(stderr, "%s\n", s.toString().c_str()), 1;
  store->checkpoint();
  Figures read, component, both;
  for (int k = 0; k < 20; ++k) {
    GraphSnapshot g;
    auto t0 = Clock::now();
    s = store->loadGraph(&g);
    read.add(msSince(t0));
    const auto t1 = Clock::now();
    g.keepComponentOf(kNodes);
    component.add(msSince(t1));
    both.add(msSince(t0));
    if (k == 0) std::printf("global graph: %zu nodes, %zu links\n", g.nodes.size(), g.links.size());
  }
  std::printf("  store read (SqliteStore::loadGraph):      %s\n", read.summary().c_str());
  std::printf("  connected component of the newest node:   %s\n", component.summary().c_str());
  std::printf("  global graph read (both):                 %s\n", both.summary().c_str());
  if (!o.keep) removeDb(path);
  return s.ok() ? 0 : 1;
}

}  // namespace

const char kUsage[] =
    "usage: splam_bench_memory [--nodes N] [--db PATH] [--cost-per-wm-node S] [--seed N] [--keep]\n"
    "  global graph read at the paper's 11-session size, then growth to N nodes under T = 0.2 s\n";

int main(int argc, char** argv) {
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  Options o;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&](const char* what) -> std::string {
        if (i + 1 >= argc) {
          splam_mm::tools::usageError("splam_bench_memory", std::string(what) + " needs a value", kUsage);
          std::exit(2);
        }
        return argv[++i];
      };
      if (a == "--nodes") o.nodes = std::stoll(next("--nodes"));
      else if (a == "--db") o.db = next("--db");
      else if (a == "--cost-per-wm-node") o.cost_per_wm_node = std::stod(next("--cost-per-wm-node"));
      else if (a == "--seed") o.seed = static_cast<unsigned>(std::stoul(next("--seed")));
      else if (a == "--keep") o.keep = true;
      else return splam_mm::tools::usageError("splam_bench_memory", "unknown option " + a, kUsage);
    }
  } catch (const std::exception&) {
    return splam_mm::tools::usageError("splam_bench_memory", "bad number in the options", kUsage);
  }
  std::mt19937 rng(o.seed);
  std::printf("== global graph read at the paper's 11-session size\n");
  if (graphRead(o, rng) != 0) return 1;
  std::printf("== growth to %lld nodes, T = 0.2 s, modelled cost %.2e s per WM node\n",
              static_cast<long long>(o.nodes), o.cost_per_wm_node);
  const int rc = growth(o, rng);
  int version = 0;  // only what this run wrote: a refused file at --db is not a splam_mm database
  if (!o.keep && SqliteStore::probe(o.db, &version).ok()) removeDb(o.db);
  return rc;
}
