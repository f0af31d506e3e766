// ICP benchmark (issue 4): accuracy and time of Icp2D on real scans with a known perturbation.
//   splam_bench_icp [--log CARMEN.log.gz] [--verbose]
// 1) CARMEN consecutive scans (default aces): truth = corrected relative pose, guess = truth * perturbation.
// 2) URG-04LX scans (../shared/data/urg04lx_mines/exp1.dat, 682 beams, 240 deg): each scan against
//    itself moved by a known offset (exact truth), the scan size of the AZIMUT-3's laser.
// 3) URG-04LX consecutive scans (exp1.dat through readMinesLog, base frame): no ground truth, so
//    the reference is ICP from the wheel-odometry guess (accepted pairs only); the measured run starts
//    from reference * perturbation (0.10 m, -0.07 m, 0.05 rad). Error = |perturbed result -
//    reference| (does ICP return to the same answer from a perturbed start); consistency = |reference
//    * reverse alignment| (scan b against a from reference^-1, should be the identity).
// 4) Unrelated places: CARMEN scans > 15 m apart, identity guess: the correspondence ratio.
// Prints median / p99 wall time and median process CPU time per pair and the error distribution.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_usage.h"
#include "splam_mm/core/laser/carmen_log.h"
#include "splam_mm/core/laser/icp2d.h"
#include "splam_mm/core/laser/mines_log.h"
#include "sample_stats.h"

using namespace splam_mm::core;

namespace {

using splam_mm::tools::quantile;

struct Stats {
  std::vector<double> ms, cpu, terr, rerr, ratio;
  int accepted = 0, total = 0;
  void print(const char* name) const {
    std::printf("%-28s pairs %4d accepted %4d | time ms median %.3f p99 %.3f (cpu median %.3f) | trans err m median %.4f p90 %.4f max %.4f"
                " | rot err deg median %.3f p90 %.3f | ratio median %.2f\n",
                name, total, accepted, quantile(ms, 0.5), quantile(ms, 0.99), quantile(cpu, 0.5), quantile(terr, 0.5),
                quantile(terr, 0.9), quantile(terr, 1.0), quantile(rerr, 0.5) * 180 / M_PI,
                quantile(rerr, 0.9) * 180 / M_PI, quantile(ratio, 0.5));
  }
};

void run(const Icp2D& icp, const LaserScan2D& a, const LaserScan2D& b, const Pose2D& guess, const Pose2D& truth,
         Stats* s, bool verbose, int id) {
  IcpResult r;
  const std::clock_t c0 = std::clock();
  const auto t0 = std::chrono::steady_clock::now();
  const Status st = icp.align(a, b, guess, &r);
  const auto t1 = std::chrono::steady_clock::now();
  const std::clock_t c1 = std::clock();
  if (!st.ok()) {
    std::printf("pair %d: %s\n", id, st.toString().c_str());
    return;
  }
  s->ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  s->cpu.push_back(1e3 * static_cast<double>(c1 - c0) / CLOCKS_PER_SEC);
  s->total++;
  s->accepted += r.accepted ? 1 : 0;
  s->ratio.push_back(r.correspondence_ratio);
  s->terr.push_back(translationDistance(r.transform, truth));
  s->rerr.push_back(angleDistance(r.transform, truth));
  if (verbose) {
    std::printf("pair %4d pts %zu/%zu it %2d conv %d acc %d ratio %.2f terr %.4f rerr %.4f step %.2f %s\n", id,
                a.points.size(), b.points.size(), r.iterations, r.converged, r.accepted, r.correspondence_ratio,
                s->terr.back(), s->rerr.back(), truth.norm(), r.reason.c_str());
  }
}

// exp1.dat: timestamp, 23 odometry/status fields, then 682 ranges in mm over 240 deg.
std::vector<LaserScan2D> readUrg(const std::string& path, size_t max_scans) {
  std::vector<LaserScan2D> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && out.size() < max_scans) {
    std::istringstream ss(line);
    std::vector<double> v;
    double x;
    while (ss >> x) v.push_back(x);
    if (v.size() < 24 + 682) continue;
    LaserScan2D scan;
    scan.max_range = 4.0f;
    for (int i = 0; i < 682; ++i) {
      const double r = v[24 + i] / 1000.0;
      if (r < 0.02 || r > 5.6) continue;
      const double a = -120.0 * M_PI / 180 + i * (240.0 * M_PI / 180) / 681;
      scan.points.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    out.push_back(scan);
  }
  return out;
}

LaserScan2D movedBy(const LaserScan2D& scan, const Pose2D& t) {
  LaserScan2D out = scan;
  const Pose2D inv = t.inverse();
  for (auto& p : out.points) p = inv.transformPoint(p.cast<double>()).cast<float>();
  return out;
}

// Section 3 (see the header); returns the number of valid points over the scans used.
size_t benchUrgConsecutive(const Icp2D& icp, const Pose2D& perturbation, Stats* perturbed, Stats* reverse,
                           size_t* scans_read) {
  std::vector<MinesRecord> records;
  const Status st = readMinesLog(std::string(SPLAM_DATA_DIR) + "/urg04lx_mines/exp1.dat", MinesKinematics(), &records);
  *scans_read = records.size();
  if (!st.ok()) {
    std::printf("urg04lx: %s\n", st.toString().c_str());
    return 0;
  }
  size_t pts = 0;
  for (size_t i = 0; i + 1 < records.size(); ++i) {
    const LaserScan2D& a = records[i].scan;
    const LaserScan2D& b = records[i + 1].scan;
    pts += a.points.size();
    IcpResult ref;
    const Pose2D odom = records[i].odom.inverse() * records[i + 1].odom;
    if (!icp.align(a, b, odom, &ref).ok() || !ref.accepted) continue;
    run(icp, a, b, ref.transform * perturbation, ref.transform, perturbed, false, static_cast<int>(i));
    run(icp, b, a, ref.transform.inverse(), ref.transform.inverse(), reverse, false, static_cast<int>(i));
  }
  return pts;
}

}  // namespace

const char kUsage[] =
    "usage: splam_bench_icp [--log CARMEN.log.gz] [--verbose]\n"
    "  accuracy and time of Icp2D on CARMEN and URG-04LX scans (default log: " SPLAM_DATA_DIR
    "/carmen/aces-corrected.log.gz)\n";

int main(int argc, char** argv) {
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  std::string log = std::string(SPLAM_DATA_DIR) + "/carmen/aces-corrected.log.gz";
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--log" && i + 1 < argc) log = argv[++i];
    else if (a == "--verbose") verbose = true;
    else return splam_mm::tools::usageError("splam_bench_icp", "unknown option or missing value: " + a, kUsage);
  }
  std::vector<CarmenScan> scans;
  const Status st = readCarmenLog(log, &scans);
  if (!st.ok()) {
    std::fprintf(stderr, "%s\n", st.toString().c_str());
    return 1;
  }
  const Icp2D icp;
  const Pose2D perturbation(0.10, -0.07, 0.05);
  Stats consecutive, self, unrelated;
  for (size_t i = 0; i + 1 < scans.size(); ++i) {
    const Pose2D truth = scans[i].pose.inverse() * scans[i + 1].pose;
    run(icp, toLaserScan(scans[i]), toLaserScan(scans[i + 1]), truth * perturbation, truth, &consecutive, verbose,
        static_cast<int>(i));
  }
  const auto urg = readUrg(std::string(SPLAM_DATA_DIR) + "/urg04lx_mines/exp1.dat", 2000);
  size_t pts = 0;
  for (size_t i = 0; i < urg.size(); ++i) {
    pts += urg[i].points.size();
    const Pose2D truth(0.15 * std::cos(i * 0.7), 0.10 * std::sin(i * 1.3), 0.08 * std::cos(i * 0.3));
    run(icp, urg[i], movedBy(urg[i], truth), Pose2D(), truth, &self, false, static_cast<int>(i));
  }
  Stats urg_perturbed, urg_reverse;
  size_t urg_read = 0;
  const size_t urg_pts = benchUrgConsecutive(icp, perturbation, &urg_perturbed, &urg_reverse, &urg_read);
  for (size_t i = 0; i < scans.size(); i += 3) {
    const size_t j = (i + 211) % scans.size();
    if (translationDistance(scans[i].pose, scans[j].pose) < 15.0) continue;
    run(icp, toLaserScan(scans[i]), toLaserScan(scans[j]), Pose2D(), Pose2D(), &unrelated, verbose,
        static_cast<int>(i));
  }
  std::printf("CARMEN log %s: %zu scans; URG-04LX: %zu scans, %.0f valid points per scan on average\n", log.c_str(),
              scans.size(), urg.size(), urg.empty() ? 0.0 : double(pts) / urg.size());
  consecutive.print("carmen consecutive (perturbed)");
  self.print("urg04lx self (known offset)");
  std::printf("URG-04LX consecutive: %zu scans, %.0f valid points per scan on average, %d of %zu pairs with an "
              "accepted reference\n", urg_read, urg_read > 1 ? double(urg_pts) / (urg_read - 1) : 0.0,
              urg_perturbed.total, urg_read > 0 ? urg_read - 1 : 0);
  urg_perturbed.print("urg04lx consecutive (perturbed, err vs reference)");
  urg_reverse.print("urg04lx consecutive (reverse, err vs reference^-1)");
  unrelated.print("carmen unrelated (>15 m)");
  return 0;
}
