// splam_bench_cloud_map: cost of the Slam nodelet's 3D outputs on one core, with nodes rendered by
// the simulator along the office world's mapping route: decoding a node's coloured cloud (JPEG +
// 16-bit PNG), the voxel-filtered map cloud, and the OctoMap (ray casting) of N nodes. Prints
// median / p99 / max of this thread's CPU time and of wall time; not a test.
// Usage: splam_bench_cloud_map [--nodes N] [--repeats R] [--width W --height H] [--voxel M]
//                              [--resolution M]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_usage.h"
#include "splam_mm/core/sim/route.h"
#include "splam_mm/core/sim/simulator.h"
#include "splam_mm/core/sim/world_loader.h"
#include "splam_mm/core/vision/cloud_map.h"
#include "splam_mm/core/vision/image.h"
#include "splam_mm/core/vision/octo_map.h"

using namespace splam_mm::core;
using Clock = std::chrono::steady_clock;

namespace {

double ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

/** CPU time of this thread (ms): other processes on a shared machine do not inflate it. */
double cpuMs() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

void printStats(const char* what, std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))]; };
  std::printf("%-34s median %8.2f ms  p99 %8.2f ms  max %8.2f ms  (n = %zu)\n", what, at(0.5), at(0.99), v.back(),
              v.size());
}

std::string defaultWorld() {
  std::string f = __FILE__;  // <repo>/src/tools/splam_bench_cloud_map.cpp
  return f.substr(0, f.rfind("/src/tools/")) + "/config/worlds/office.yaml";
}

/** One node per camera frame at least 0.3 m or 0.3 rad from the previous one (as with A = 1 s). */
Status makeNodes(int count, const sim::SimulatorConfig& config, std::vector<Node>* nodes) {
  sim::World world;
  Status s = sim::loadWorldFile(defaultWorld(), &world);
  if (!s.ok()) return s;
  sim::Simulator simulator;
  std::vector<std::string> warnings;
  if (!(s = simulator.init(world, config, &warnings)).ok()) return s;
  sim::RouteFollower route(world.routes.at("mapping"), sim::RouteConfig());
  sim::RgbdImage img;
  Pose2D last(1e9, 0, 0);
  for (int step = 0; static_cast<int>(nodes->size()) < count && step < 200000; ++step) {
    double v = 0, w = 0;
    route.command(simulator.groundTruth(), &v, &w);
    simulator.setCommand(v, w);
    if (!simulator.step().camera) continue;
    const Pose2D p = simulator.groundTruth();
    const Pose2D d = last.inverse() * p;
    if (std::hypot(d.x, d.y) < 0.3 && std::abs(d.theta) < 0.3) continue;
    last = p;
    simulator.renderCamera(&img);
    Node n;
    n.id = static_cast<NodeId>(nodes->size() + 1);
    n.pose = p;
    n.data.camera = simulator.cameraModel();
    cv::Mat rgb(img.height, img.width, CV_8UC3, img.rgb.data()), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    std::vector<uchar> jpeg;
    cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, 80});
    n.data.rgb_jpeg.assign(jpeg.begin(), jpeg.end());
    std::vector<uchar> png;
    cv::imencode(".png", cv::Mat(img.height, img.width, CV_16UC1, img.depth_mm.data()), png);
    n.data.depth_png.assign(png.begin(), png.end());
    nodes->push_back(std::move(n));
  }
  return Status::Ok();
}


struct Options {
  int count = 100, repeats = 5;
  sim::SimulatorConfig sim_config;
  CloudMapConfig cfg;
};

const char kUsage[] =
    "usage: splam_bench_cloud_map [--nodes N] [--repeats R] [--width W --height H] [--voxel M] [--resolution M]\n"
    "  decode, map-cloud and OctoMap times of N simulated nodes (median / p99 / max, CPU and wall)\n";

/** Options in pairs. Returns 2 (bad usage, message and usage on stderr) or 0. */
int parseArgs(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; i += 2) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return splam_mm::tools::usageError("splam_bench_cloud_map", a + " needs a value", kUsage);
    if (a == "--nodes") o->count = std::atoi(argv[i + 1]);
    else if (a == "--repeats") o->repeats = std::atoi(argv[i + 1]);
    else if (a == "--width") o->sim_config.camera.width = std::atoi(argv[i + 1]);
    else if (a == "--height") o->sim_config.camera.height = std::atoi(argv[i + 1]);
    else if (a == "--voxel") o->cfg.voxel_size = std::atof(argv[i + 1]);
    else if (a == "--resolution") o->cfg.octomap_resolution = std::atof(argv[i + 1]);
    else return splam_mm::tools::usageError("splam_bench_cloud_map", "unknown option " + a, kUsage);
  }
  if (o->count < 1 || o->repeats < 1 || !o->cfg.validate().ok()) {
    return splam_mm::tools::usageError("splam_bench_cloud_map", "bad option value", kUsage);
  }
  return 0;
}

/** CPU and wall times (ms) of one stage. */
struct Times {
  std::vector<double> cpu, wall;
};

/** Decodes every node's coloured cloud, timing each; the total point count in *points. */
Status decodeClouds(const std::vector<Node>& nodes, const CloudMapConfig& cfg, std::vector<ColoredCloud>* clouds,
                    Times* t, size_t* points) {
  clouds->resize(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) {
    const auto a = Clock::now();
    const double c = cpuMs();
    const Status s = coloredCloudOfNode(nodes[i], cfg, &(*clouds)[i]);
    if (!s.ok()) return s;
    t->cpu.push_back(cpuMs() - c);
    t->wall.push_back(ms(a, Clock::now()));
    *points += (*clouds)[i].size();
  }
  return Status::Ok();
}

/** `repeats` times: the voxel-filtered map cloud and the OctoMap of the placed clouds. Prints the
 *  sizes of the last ones. */
void timeMaps(const std::vector<PlacedColoredCloud>& placed, const CloudMapConfig& cfg, int repeats, size_t points,
              Times* cloud, Times* octo) {
  size_t map_points = 0, occupied = 0;
  for (int r = 0; r < repeats; ++r) {
    auto a = Clock::now();
    double c = cpuMs();
    map_points = mapColoredCloud(placed, cfg.voxel_size).size();
    cloud->cpu.push_back(cpuMs() - c);
    cloud->wall.push_back(ms(a, Clock::now()));
    a = Clock::now();
    c = cpuMs();
    OctoMap tree(cfg.octomap_resolution);
    for (const auto& p : placed) tree.insert(p.pose, *p.cloud, p.sensor, cfg.max_depth + 1.0);
    tree.finish();
    occupied = tree.occupiedCells().size();
    octo->cpu.push_back(cpuMs() - c);
    octo->wall.push_back(ms(a, Clock::now()));
  }
  std::printf("points: %zu from the nodes, %zu in the voxel-filtered map cloud; %zu occupied OctoMap cells\n",
              points, map_points, occupied);
}

}  // namespace

int main(int argc, char** argv) {
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  Options o;
  if (const int rc = parseArgs(argc, argv, &o)) return rc;
  const CloudMapConfig& cfg = o.cfg;
  std::vector<Node> nodes;
  Status s = makeNodes(o.count, o.sim_config, &nodes);
  if (!s.ok()) { std::fprintf(stderr, "%s\n", s.toString().c_str()); return 1; }
  std::printf("%zu nodes from the simulator, camera %dx%d, decimation %d, max depth %.1f m, voxel %.3f m, "
              "octomap %.3f m\n", nodes.size(), o.sim_config.camera.width, o.sim_config.camera.height, cfg.decimation,
              cfg.max_depth, cfg.voxel_size, cfg.octomap_resolution);
  std::vector<ColoredCloud> clouds;
  Times decode, cloud, octo;
  size_t points = 0;
  if (!(s = decodeClouds(nodes, cfg, &clouds, &decode, &points)).ok()) {
    std::fprintf(stderr, "%s\n", s.toString().c_str());
    return 1;
  }
  std::vector<PlacedColoredCloud> placed;
  for (size_t i = 0; i < nodes.size(); ++i) {
    placed.push_back({nodes[i].pose, &clouds[i], nodes[i].data.camera.local_transform.translation().cast<float>()});
  }
  timeMaps(placed, cfg, o.repeats, points, &cloud, &octo);
  printStats("decode one node's cloud, CPU", decode.cpu);
  printStats("map cloud (transform + voxel), CPU", cloud.cpu);
  printStats("OctoMap (insert+prune+cells), CPU", octo.cpu);
  printStats("decode one node's cloud, wall", decode.wall);
  printStats("map cloud, wall", cloud.wall);
  printStats("OctoMap, wall", octo.wall);
  return 0;
}
