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

}  // namespace

int main(int argc, char** argv) {
  int count = 100, repeats = 5;
  sim::SimulatorConfig sim_config;
  CloudMapConfig cfg;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--nodes") count = std::atoi(argv[i + 1]);
    else if (a == "--repeats") repeats = std::atoi(argv[i + 1]);
    else if (a == "--width") sim_config.camera.width = std::atoi(argv[i + 1]);
    else if (a == "--height") sim_config.camera.height = std::atoi(argv[i + 1]);
    else if (a == "--voxel") cfg.voxel_size = std::atof(argv[i + 1]);
    else if (a == "--resolution") cfg.octomap_resolution = std::atof(argv[i + 1]);
    else { std::fprintf(stderr, "unknown option %s\n", a.c_str()); return 2; }
  }
  if (count < 1 || repeats < 1 || !cfg.validate().ok()) { std::fprintf(stderr, "bad option value\n"); return 2; }
  std::vector<Node> nodes;
  Status s = makeNodes(count, sim_config, &nodes);
  if (!s.ok()) { std::fprintf(stderr, "%s\n", s.toString().c_str()); return 1; }
  std::printf("%zu nodes from the simulator, camera %dx%d, decimation %d, max depth %.1f m, voxel %.3f m, "
              "octomap %.3f m\n", nodes.size(), sim_config.camera.width, sim_config.camera.height, cfg.decimation,
              cfg.max_depth, cfg.voxel_size, cfg.octomap_resolution);
  std::vector<ColoredCloud> clouds(nodes.size());
  std::vector<double> t_decode, t_cloud, t_octo, c_decode, c_cloud, c_octo;
  size_t points = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const auto a = Clock::now();
    const double c = cpuMs();
    if (!(s = coloredCloudOfNode(nodes[i], cfg, &clouds[i])).ok()) { std::fprintf(stderr, "%s\n", s.toString().c_str()); return 1; }
    c_decode.push_back(cpuMs() - c);
    t_decode.push_back(ms(a, Clock::now()));
    points += clouds[i].size();
  }
  std::vector<PlacedColoredCloud> placed;
  for (size_t i = 0; i < nodes.size(); ++i) {
    placed.push_back({nodes[i].pose, &clouds[i], nodes[i].data.camera.local_transform.translation().cast<float>()});
  }
  size_t map_points = 0, occupied = 0;
  for (int r = 0; r < repeats; ++r) {
    auto a = Clock::now();
    double c = cpuMs();
    map_points = mapColoredCloud(placed, cfg.voxel_size).size();
    c_cloud.push_back(cpuMs() - c);
    t_cloud.push_back(ms(a, Clock::now()));
    a = Clock::now();
    c = cpuMs();
    OctoMap tree(cfg.octomap_resolution);
    for (const auto& p : placed) tree.insert(p.pose, *p.cloud, p.sensor, cfg.max_depth + 1.0);
    tree.finish();
    occupied = tree.occupiedCells().size();
    c_octo.push_back(cpuMs() - c);
    t_octo.push_back(ms(a, Clock::now()));
  }
  std::printf("points: %zu from the nodes, %zu in the voxel-filtered map cloud; %zu occupied OctoMap cells\n",
              points, map_points, occupied);
  printStats("decode one node's cloud, CPU", c_decode);
  printStats("map cloud (transform + voxel), CPU", c_cloud);
  printStats("OctoMap (insert+prune+cells), CPU", c_octo);
  printStats("decode one node's cloud, wall", t_decode);
  printStats("map cloud, wall", t_cloud);
  printStats("OctoMap, wall", t_octo);
  return 0;
}
