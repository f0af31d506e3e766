// splam_bench_sim: time per frame of the simulator's sensors (RGB-D render, laser scan, physics
// step) on one core, along the office world's mapping route. Prints figures; not a test.
// Usage: splam_bench_sim [--world FILE] [--frames N] [--width W --height H] [--pitch RAD] [--save DIR]
//                       [--pose X,Y,DEG]  (teleports there first, e.g. for --save) [--reference 1]
//                       [--threads N]  (camera/render_threads, default the simulator's)
//   --reference 1 times CameraRenderer::renderReference (every pixel's ray against its column's
//   wedge) instead of the renderer the simulator uses. Render times are wall clock and CPU time of
//   all the rendering threads (the latter less sensitive to other processes sharing the cores).
//   Also times SIFT feature extraction (FeatureExtractor, 400 features) on every 50th rendered frame (up to 30)
//   with features/max_width 0 (full image) and 320.
//   --save DIR writes the first rendered frame (rgb.png, depth.png in mm, depth_view.png 8-bit) and a
//   top view (top.png).
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_usage.h"
#include "splam_mm/core/planning/ground_segmentation.h"
#include "splam_mm/core/sim/route.h"
#include "splam_mm/core/vision/features.h"
#include "splam_mm/core/sim/simulator.h"
#include "splam_mm/core/sim/world_loader.h"
#include "sample_stats.h"

using namespace splam_mm::core;
using Clock = std::chrono::steady_clock;

namespace {

double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

/** CPU time (ms) of `clock`: CLOCK_THREAD_CPUTIME_ID, or CLOCK_PROCESS_CPUTIME_ID for every thread's
 *  (the renderer's workers included). */
double cpuMs(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

using splam_mm::tools::quantile;

std::string defaultWorld() {
  std::string f = __FILE__;  // <repo>/src/tools/splam_bench_sim.cpp
  return f.substr(0, f.rfind("/src/tools/")) + "/config/worlds/office.yaml";
}

/** A top view of the world (10 px/m): walls black, doors brown, obstacles grey, people red. */
void saveTopView(const sim::Simulator& s, const std::string& path) {
  const sim::World& w = s.world();
  const double ppm = 10.0;
  const cv::Point2d lo(w.min_corner.x() - 1, w.min_corner.y() - 1);
  const int W = static_cast<int>((w.max_corner.x() - lo.x + 1) * ppm), H = static_cast<int>((w.max_corner.y() - lo.y + 1) * ppm);
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](const Eigen::Vector2d& p) { return cv::Point(int((p.x() - lo.x) * ppm), H - 1 - int((p.y() - lo.y) * ppm)); };
  for (const auto& wall : w.walls) cv::line(img, px(wall.from), px(wall.to), cv::Scalar(0, 0, 0), 2);
  for (size_t i = 0; i < w.doors.size(); ++i)
    cv::line(img, px(w.doors[i].hinge), px(sim::World::doorEnd(w.doors[i], s.doorOpen(i))), cv::Scalar(40, 80, 160), 2);
  for (const auto& o : w.obstacles) cv::circle(img, px(o.center), int(std::max(2.0, 0.4 * ppm)), cv::Scalar(150, 150, 150), cv::FILLED);
  for (const auto& p : w.people) cv::circle(img, px(sim::World::personPosition(p, s.time())), 3, cv::Scalar(0, 0, 255), cv::FILLED);
  for (const auto& r : w.routes) {
    for (size_t i = 0; i + 1 < r.second.size(); ++i)
      cv::line(img, px(r.second[i].translation()), px(r.second[i + 1].translation()), cv::Scalar(0, 160, 0), 1);
  }
  const Pose2D& g = s.groundTruth();  // the robot: blue disc and heading
  cv::circle(img, px(g.translation()), int(0.3 * ppm), cv::Scalar(200, 80, 0), cv::FILLED);
  cv::line(img, px(g.translation()), px(g.translation() + Eigen::Vector2d(std::cos(g.theta), std::sin(g.theta))),
           cv::Scalar(200, 80, 0), 2);
  cv::imwrite(path, img);
}

/** Median and p99 (ms) of FeatureExtractor on the frames with features/max_width = max_width. */
void timeFeatures(const std::vector<sim::RgbdImage>& frames, const CameraModel& camera, int max_width) {
  FeatureConfig fc;
  fc.max_width = max_width;
  FeatureExtractor fx(fc);
  std::vector<double> t;
  size_t words = 0, points = 0;
  for (const sim::RgbdImage& img : frames) {
    ImageU8 rgb;
    rgb.width = img.width;
    rgb.height = img.height;
    rgb.channels = 3;
    rgb.data = img.rgb;  // RGB order: the grey conversion's weights differ slightly, fine for timing
    DepthImage depth;
    depth.width = img.width;
    depth.height = img.height;
    depth.meters.resize(img.depth_mm.size());
    for (size_t k = 0; k < img.depth_mm.size(); ++k) depth.meters[k] = img.depth_mm[k] * 0.001f;
    FeatureResult r;
    const auto a = Clock::now();
    fx.extract(rgb, &depth, &camera, &r);
    t.push_back(ms(a, Clock::now()));
    words += r.words.size();
    points += r.with_point;
  }
  if (t.empty()) return;
  std::sort(t.begin(), t.end());
  std::printf("features (SIFT, max_width %d): median %.1f ms, p99 %.1f ms over %zu frames; %.0f words, %.0f with 3D "
              "points per frame\n", max_width, t[t.size() / 2], t[std::min(t.size() - 1, size_t(0.99 * t.size()))],
              t.size(), double(words) / t.size(), double(points) / t.size());
}


struct Options {
  std::string world_file = defaultWorld(), save_dir, pose_arg;
  int frames = 300;
  bool reference = false;
  sim::SimulatorConfig config;
};

const char kUsage[] =
    "usage: splam_bench_sim [--world FILE] [--frames N] [--width W --height H] [--pitch RAD] [--save DIR]\n"
    "                       [--pose X,Y,DEG] [--reference 1] [--threads N]\n"
    "  time per frame of the simulator's sensors along the world's mapping route (default world: the\n"
    "  office); --save DIR writes the first frame and a top view; --pose teleports there first\n";

/** Options in pairs; false (message and usage on stderr) on an unknown option or a missing value. */
bool parseArgs(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; i += 2) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return splam_mm::tools::usageError("splam_bench_sim", a + " needs a value", kUsage), false;
    if (a == "--world") o->world_file = argv[i + 1];
    else if (a == "--frames") o->frames = std::atoi(argv[i + 1]);
    else if (a == "--width") o->config.camera.width = std::atoi(argv[i + 1]);
    else if (a == "--height") o->config.camera.height = std::atoi(argv[i + 1]);
    else if (a == "--save") o->save_dir = argv[i + 1];
    else if (a == "--pitch") o->config.camera.pitch = std::atof(argv[i + 1]);
    else if (a == "--pose") o->pose_arg = argv[i + 1];
    else if (a == "--reference") o->reference = std::atoi(argv[i + 1]) != 0;
    else if (a == "--threads") o->config.camera.render_threads = std::atoi(argv[i + 1]);
    else return splam_mm::tools::usageError("splam_bench_sim", "unknown option " + a, kUsage), false;
  }
  return true;
}

/** Loads the world, starts the simulator (timing its init) and teleports it to --pose.
 *  Returns the exit status on failure (1 bad input, 2 bad --pose), 0 on success. */
int setup(const Options& o, sim::World* world, sim::Simulator* simulator) {
  Status s = sim::loadWorldFile(o.world_file, world);
  if (!s.ok()) { std::fprintf(stderr, "%s\n", s.toString().c_str()); return 1; }
  std::vector<std::string> warnings;
  const auto t_init = Clock::now();
  s = simulator->init(*world, o.config, &warnings);
  if (!s.ok()) { std::fprintf(stderr, "%s\n", s.toString().c_str()); return 1; }
  std::printf("world %s: %zu walls, %zu doors, %zu obstacles, %zu people; init (textures) %.0f ms\n",
              o.world_file.c_str(), world->walls.size(), world->doors.size(), world->obstacles.size(),
              world->people.size(), ms(t_init, Clock::now()));
  for (const auto& w : warnings) std::printf("warning: %s\n", w.c_str());
  if (o.pose_arg.empty()) return 0;
  double px = 0, py = 0, pdeg = 0;
  if (std::sscanf(o.pose_arg.c_str(), "%lf,%lf,%lf", &px, &py, &pdeg) != 3) {
    std::fprintf(stderr, "--pose wants X,Y,DEG\n");
    return 2;
  }
  s = simulator->teleport(Pose2D(px, py, pdeg * M_PI / 180.0));
  if (!s.ok()) { std::fprintf(stderr, "%s\n", s.toString().c_str()); return 1; }
  return 0;
}

/** --save DIR: the frame (rgb.png, depth.png in mm, depth_view.png 8-bit) and the top view. */
void saveFrame(const sim::Simulator& simulator, sim::RgbdImage& img, double depth_max, const std::string& dir) {
  cv::Mat rgb(img.height, img.width, CV_8UC3, img.rgb.data()), bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::imwrite(dir + "/rgb.png", bgr);
  cv::imwrite(dir + "/depth.png", cv::Mat(img.height, img.width, CV_16UC1, img.depth_mm.data()));
  cv::Mat view;  // for looking at: 8-bit, white at depth_max, black = no depth
  cv::Mat(img.height, img.width, CV_16UC1, img.depth_mm.data()).convertTo(view, CV_8U, 255.0 / (1000.0 * depth_max));
  cv::imwrite(dir + "/depth_view.png", view);
  saveTopView(simulator, dir + "/top.png");
}

/** Sensor timings along the route (ms), and the frames kept for the feature timings. */
struct Timings {
  double render = 0, laser = 0, step = 0;  // sums
  std::vector<double> renders, render_cpu;
  std::vector<double> segment;  // ObstacleDetection's segmentDepthImage on the frame (default config)
  std::vector<sim::RgbdImage> feature_frames;
  int n_render = 0, n_laser = 0, n_step = 0;
};

/** ObstacleDetection's ground segmentation of one frame (its default configuration): thread CPU ms. */
void timeSegmentation(const sim::RgbdImage& img, const CameraModel& camera, std::vector<double>* ms_out) {
  DepthImage depth;
  depth.width = img.width;
  depth.height = img.height;
  depth.meters.resize(img.depth_mm.size());
  for (size_t i = 0; i < img.depth_mm.size(); ++i) depth.meters[i] = img.depth_mm[i] * 0.001f;
  GroundSegmentation seg;
  const double cpu0 = cpuMs(CLOCK_THREAD_CPUTIME_ID);
  const Status s = segmentDepthImage(depth, camera, GroundSegmentationConfig(), &seg);
  if (s.ok()) ms_out->push_back(cpuMs(CLOCK_THREAD_CPUTIME_ID) - cpu0);
}

/** Drives the route until o.frames frames are rendered, timing each sensor. */
void timeSensors(const Options& o, sim::Simulator& simulator, sim::RouteFollower& route, Timings* t) {
  sim::RgbdImage img;
  sim::LaserScanData scan;
  sim::CameraRenderer reference_camera(o.config.camera, 3);
  const CameraModel camera = o.config.camera.model();
  while (t->n_render < o.frames) {
    double v = 0, w = 0;
    route.command(simulator.groundTruth(), &v, &w);
    simulator.setCommand(v, w);
    const auto a = Clock::now();
    const sim::StepEvents e = simulator.step();
    t->step += ms(a, Clock::now());
    ++t->n_step;
    // Measure every sensor every 5th step regardless of its rate, to sample many poses quickly.
    if (t->n_step % 5 != 0 && !e.camera) continue;
    const double cpu0 = cpuMs(CLOCK_PROCESS_CPUTIME_ID);
    const auto b = Clock::now();
    if (o.reference) reference_camera.renderReference(simulator.scene(), simulator.groundTruth(), 1.0, &img);
    else simulator.renderCamera(&img);
    const auto c = Clock::now();
    t->render_cpu.push_back(cpuMs(CLOCK_PROCESS_CPUTIME_ID) - cpu0);
    simulator.scan(&scan);
    const auto d = Clock::now();
    t->render += ms(b, c);
    t->renders.push_back(ms(b, c));
    t->laser += ms(c, d);
    ++t->n_render;
    ++t->n_laser;
    timeSegmentation(img, camera, &t->segment);
    if (t->n_render % 50 == 0 && t->feature_frames.size() < 30) t->feature_frames.push_back(img);
    if (t->n_render == 1 && !o.save_dir.empty()) saveFrame(simulator, img, o.config.camera.depth_max, o.save_dir);
  }
}

void printTimings(const Options& o, const Timings& t) {
  const sim::CameraConfig& cam = o.config.camera;
  const double per_frame = t.render / t.n_render + t.laser / t.n_laser;
  std::printf("camera %dx%d, pitch %.2f rad (%s, %d threads): render %.2f ms/frame mean, median %.2f, p99 %.2f; "
              "CPU median %.2f, p99 %.2f (RGB + depth)\n", cam.width, cam.height, cam.pitch,
              o.reference ? "reference per-pixel cast" : "simulator's renderer", cam.render_threads, t.render / t.n_render,
              quantile(t.renders, 0.5), quantile(t.renders, 0.99), quantile(t.render_cpu, 0.5),
              quantile(t.render_cpu, 0.99));
  std::printf("laser %d beams: %.3f ms/scan\n", o.config.laser.beams, t.laser / t.n_laser);
  std::printf("obstacle segmentation (segmentDepthImage, default obstacles/ parameters): thread CPU "
              "median %.2f, p99 %.2f ms/frame\n", quantile(t.segment, 0.5), quantile(t.segment, 0.99));
  std::printf("physics step: %.4f ms\n", t.step / t.n_step);
  std::printf("render + laser: %.2f ms/frame = %.1f frames/s on one core (target >= 30)\n", per_frame,
              1000.0 / per_frame);
}

}  // namespace

int main(int argc, char** argv) {
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  Options o;
  if (!parseArgs(argc, argv, &o)) return 2;
  sim::World world;
  sim::Simulator simulator;
  if (const int rc = setup(o, &world, &simulator)) return rc;
  sim::RouteFollower route(world.routes.count("mapping") ? world.routes.at("mapping") : std::vector<Pose2D>(),
                           sim::RouteConfig());
  Timings t;
  timeSensors(o, simulator, route, &t);
  printTimings(o, t);
  timeFeatures(t.feature_frames, simulator.cameraModel(), 0);
  timeFeatures(t.feature_frames, simulator.cameraModel(), 320);
  std::printf("route progress: waypoint %zu of %zu, sim time %.1f s, collisions %d\n", route.index(),
              route.size(), simulator.time(), simulator.collisions());
  return 0;
}
