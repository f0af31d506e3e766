// Consecutive-scan registration against a CARMEN log's corrected poses (issue 5, the RPE floor):
//   splam_scan_check --carmen LOG [--period S] [--map-nodes K] [--beams gmapping|inclusive|centered]
//                    [--laser-offset M] [--truth-guess] [--seed N] [--stretch M] [--max-range M]
//                    [--normal-neighbors K] [--noise-per-scan] [--fusion-oracle] [--consistency K [--passes N]
//                    [--damping D] [--likelihood-field RES] [--likelihood-sigma M] [--print-corrections]]
// Picks the scans the replay turns into nodes (acquisition period S, default the engine's 1 s, and
// motion), registers each against the previous one (K <= 1) or against the previous K scans placed
// at their chained poses (the engine's scan-to-local-map neighbor link, K default 4) with the
// engine's default ICP, from the noisy-odometry guess of `splam_replay --odom-noise --seed N`
// (--truth-guess: the corrected increment; the noise stepped per odometry message as the replay's,
// --noise-per-scan: per laser line). Prints, against the corrected increments: the error
// (mean / median / p90, rotation), its signed mean in the step's frame (along-track x, lateral y,
// heading), the distance scale sum(icp . gt) / sum(|gt|^2), the mean chi2 with the ICP information;
// over straight stretches (heading change < 3 deg over >= --stretch m, default 5) the chained
// length ratio and heading difference; and the RPE (1 m) and ATE of the trajectory chained from the
// registrations (the floor of a map built on these links, measured against the corrected poses).
// --beams: the FLASER beam angles (n readings from -90 deg): gmapping = step 180/n deg for even n,
// 180/(n-1) for odd n (the reader's default); inclusive = step 180/(n-1) deg; centered = step 180/n
// deg from -90 + step/2. --laser-offset M: the laser is M metres ahead of the pose frame.
// --max-range M: readings at or beyond M are dropped (toLaserScan, default 40 m); --normal-neighbors K:
// icp/normal_neighbors.
// --fusion-oracle: also the lowest RPE of a chain whose increments blend the registrations with the
// noisy odometry by fixed per-axis weights, the weights searched with the truth known (fusionOracle).
// --consistency K [--passes N] [--damping D] [--likelihood-field RES [--likelihood-sigma M]]
// [--print-corrections]: instead of the chain, registers every scan against its K neighbours on each
// side at the corrected poses (scanConsistency, src/tools/scan_consistency.h) and prints per pass the
// RMS of the corrections (along / lateral in the scan's frame, heading) and the RPE of the moved poses
// against the corrected ones, then their lag curve; --print-corrections lists pass 1 per scan
// (`scan i along lateral heading_deg translation_constraint`).
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "cli_usage.h"
#include "splam_mm/core/engine.h"
#include "splam_mm/core/geometry/trajectory.h"
#include "splam_mm/core/laser/carmen_log.h"
#include "splam_mm/core/laser/proximity_detection.h"
#include "replay_link_errors.h"
#include "replay_options.h"
#include "scan_consistency.h"

using namespace splam_mm::core;
using splam_mm::tools::meanOf;
using splam_mm::tools::quantile;

namespace {

struct Options {
  std::string carmen, beams = "gmapping";
  double period = EngineConfig().acquisition_period, laser_offset = 0.0, stretch = 5.0, max_range = 40.0;
  int normal_neighbors = IcpConfig().normal_neighbors;
  int map_nodes = 4;
  unsigned seed = 1;
  bool truth_guess = false, fusion_oracle = false, print_corrections = false, noise_per_scan = false;
  bool run_consistency = false;  // --consistency K given
  splam_mm::tools::ScanConsistencyConfig consistency;
};

const char kUsage[] =
    "usage: splam_scan_check --carmen LOG [--period S] [--map-nodes K] [--beams gmapping|inclusive|centered]\n"
    "       [--laser-offset M] [--truth-guess] [--seed N] [--stretch M] [--max-range M] [--normal-neighbors K]\n"
    "       [--noise-per-scan] [--fusion-oracle]\n"
    "       [--consistency K [--passes N] [--damping D] [--likelihood-field RES] [--likelihood-sigma M]\n"
    "        [--print-corrections]]\n";

bool parse(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--truth-guess") { o->truth_guess = true; continue; }
    if (a == "--fusion-oracle") { o->fusion_oracle = true; continue; }
    if (a == "--noise-per-scan") { o->noise_per_scan = true; continue; }
    if (a == "--print-corrections") { o->print_corrections = true; continue; }
    if (i + 1 >= argc) return false;
    const std::string v = argv[++i];
    if (a == "--carmen") o->carmen = v;
    else if (a == "--period") o->period = std::stod(v);
    else if (a == "--map-nodes") o->map_nodes = std::stoi(v);
    else if (a == "--beams") o->beams = v;
    else if (a == "--laser-offset") o->laser_offset = std::stod(v);
    else if (a == "--seed") o->seed = static_cast<unsigned>(std::stoul(v));
    else if (a == "--stretch") o->stretch = std::stod(v);
    else if (a == "--max-range") o->max_range = std::stod(v);
    else if (a == "--normal-neighbors") o->normal_neighbors = std::stoi(v);
    else if (a == "--consistency") { o->consistency.neighbors = std::stoi(v); o->run_consistency = true; }
    else if (a == "--passes") o->consistency.passes = std::stoi(v);
    else if (a == "--damping") o->consistency.damping = std::stod(v);
    else if (a == "--likelihood-field") o->consistency.likelihood_resolution = std::stod(v);
    else if (a == "--likelihood-sigma") o->consistency.likelihood_sigma = std::stod(v);
    else return false;
  }
  const auto& c = o->consistency;
  if (c.neighbors < 1 || c.passes < 1 || !(c.damping > 0.0 && c.damping <= 1.0) || c.likelihood_resolution < 0.0 ||
      !(c.likelihood_sigma > 0.0)) {
    return false;
  }
  return !o->carmen.empty() && (o->beams == "gmapping" || o->beams == "inclusive" || o->beams == "centered");
}

LaserScan2D convert(CarmenScan c, const Options& o) {
  const size_t n = c.ranges.size();
  if (c.max_range == 0.0 && n > 1) {  // FLASER: the reader gives the gmapping convention
    if (o.beams == "inclusive") c.angle_increment = M_PI / static_cast<double>(n - 1);
    if (o.beams == "centered") {
      c.angle_increment = M_PI / static_cast<double>(n);
      c.angle_min = -M_PI / 2 + 0.5 * c.angle_increment;
    }
  }
  LaserScan2D s = toLaserScan(c, o.max_range);
  for (auto& p : s.points) p.x() += static_cast<float>(o.laser_offset);
  s.laser_pose = Pose2D(o.laser_offset, 0.0, 0.0);
  return s;
}

struct Selected {
  std::vector<LaserScan2D> scans;
  std::vector<Pose2D> truth, odom;
};

// The scans the engine makes nodes of: acquisition period, and a pose change (memory/min_*).
Selected select(const std::vector<CarmenScan>& log, const Options& o) {
  Selected s;
  OdometryNoise noise(OdometryNoiseModel(), o.seed);
  const MemoryConfig mc;
  size_t repeated = 0;  // as splam_replay: stamps that never increase mean an acquisition period of 0
  for (size_t i = 1; i < log.size(); ++i) repeated += log[i].stamp <= log[i - 1].stamp;
  const double period = repeated * 2 > log.size() ? 0.0 : o.period;
  double last_stamp = -1e300;
  for (const CarmenScan& c : log) {
    const Pose2D odom = splam_mm::tools::noisyFrameOdometry(&noise, c.odom_before, c.odom, o.noise_per_scan);
    if (c.stamp - last_stamp < period - 1e-9) continue;
    if (!s.odom.empty()) {
      const Pose2D d = s.odom.back().inverse() * odom;
      if (d.norm() <= mc.min_translation + 1e-9 && std::abs(d.theta) <= mc.min_rotation + 1e-9) continue;
    }
    last_stamp = c.stamp;
    s.scans.push_back(convert(c, o));
    s.truth.push_back(c.pose);
    s.odom.push_back(odom);
  }
  return s;
}

double standardError(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = meanOf(v);
  double sq = 0.0;
  for (double x : v) sq += (x - m) * (x - m);
  return std::sqrt(sq / (v.size() - 1) / v.size());
}

struct PairErrors {
  std::vector<double> trans, rot_deg, ex, ey, eth_deg, chi2;
  std::vector<Pose2D> steps;  // the chained increments
  double dot = 0.0, gt_sq = 0.0;
  int accepted = 0, failed = 0;
};

// Chains the registrations; rel[i] = pose of scan i in scan i-1 (the guess where ICP failed).
std::vector<Pose2D> chain(const Selected& s, const Options& o, PairErrors* pe) {
  IcpConfig ic = EngineConfig().icp;
  ic.normal_neighbors = o.normal_neighbors;
  const Icp2D icp(ic);
  std::map<NodeId, Pose2D> poses{{0, Pose2D()}};
  const ScanProvider scans = [&s](NodeId i) { return i >= 0 && static_cast<size_t>(i) < s.scans.size() ? &s.scans[i] : nullptr; };
  std::vector<Pose2D> chained{Pose2D()};
  for (size_t i = 1; i < s.scans.size(); ++i) {
    const Pose2D gt = s.truth[i - 1].inverse() * s.truth[i];
    const Pose2D guess = o.truth_guess ? gt : s.odom[i - 1].inverse() * s.odom[i];
    std::vector<NodeId> nodes;
    for (int k = 0; k < std::max(1, o.map_nodes) && static_cast<int>(i) - 1 - k >= 0; ++k) nodes.push_back(i - 1 - k);
    IcpResult r;
    const Status st = nodes.size() > 1 ? alignToLocalMap(icp, nodes, i - 1, poses, scans, s.scans[i], guess, &r)
                                       : icp.align(s.scans[i - 1], s.scans[i], guess, &r);
    Pose2D rel = guess;
    if (st.ok() && r.accepted) {
      rel = r.transform;
      ++pe->accepted;
      const Pose2D e = gt.inverse() * rel;
      const Eigen::Vector3d v(e.x, e.y, e.theta);
      pe->trans.push_back(std::hypot(e.x, e.y));
      pe->rot_deg.push_back(std::abs(e.theta) * 180.0 / M_PI);
      pe->ex.push_back(e.x);
      pe->ey.push_back(e.y);
      pe->eth_deg.push_back(e.theta * 180.0 / M_PI);
      pe->chi2.push_back(v.dot(r.information * v));
      pe->dot += rel.x * gt.x + rel.y * gt.y;
      pe->gt_sq += gt.x * gt.x + gt.y * gt.y;
    } else {
      ++pe->failed;
    }
    pe->steps.push_back(rel);
    chained.push_back(chained.back() * rel);
    poses[i] = chained.back();
  }
  return chained;
}

// Straight stretches of the corrected path: chained length / true length, heading difference.
void stretches(const std::vector<Pose2D>& est, const std::vector<Pose2D>& gt, double min_len) {
  std::vector<double> ratio, dheading;
  size_t a = 0;
  while (a + 1 < gt.size()) {
    size_t b = a;
    double len = 0.0;
    while (b + 1 < gt.size() && std::abs(angleDistance(gt[b + 1], gt[a])) < 3.0 * M_PI / 180.0) {
      len += translationDistance(gt[b + 1], gt[b]);
      ++b;
    }
    if (len >= min_len) {
      const Pose2D rg = gt[a].inverse() * gt[b], re = est[a].inverse() * est[b];
      ratio.push_back(re.norm() / rg.norm());
      dheading.push_back((re.theta - rg.theta) * 180.0 / M_PI);
    }
    a = std::max(a + 1, b);
  }
  std::printf("straight stretches (>= %.1f m, < 3 deg): %zu, chained / true length mean %.4f median %.4f, "
              "heading difference mean %+.3f deg median %+.3f deg\n",
              min_len, ratio.size(), meanOf(ratio), quantile(ratio, 0.5), meanOf(dheading),
              quantile(dheading, 0.5));
}

// Error growth with the lag: a chained estimate's error grows with the steps it spans, per-pose noise
// of the reference does not. RMS translation error e(L) of (GT_i^-1 GT_i+L)^-1 (EST_i^-1 EST_i+L) for
// L = 1..8 nodes; the least-squares fit e(L)^2 = a + b L + c L^2 (random-walk translation, heading
// drift) gives a = 2 sigma^2 of a per-pose noise of the reference (or of the estimate's poses).
void lags(const std::vector<Pose2D>& est, const std::vector<Pose2D>& gt) {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  std::printf("lag L (nodes): RMS translation error (m) / mean rotation error (deg) / mean true distance (m)\n");
  for (int L = 1; L <= 8; ++L) {
    double sq = 0.0, rot = 0.0, dist = 0.0;
    size_t n = 0;
    for (size_t i = 0; i + L < gt.size(); ++i, ++n) {
      const Pose2D rg = gt[i].inverse() * gt[i + L];
      const Pose2D e = rg.inverse() * (est[i].inverse() * est[i + L]);
      sq += e.x * e.x + e.y * e.y;
      rot += std::abs(e.theta) * 180.0 / M_PI;
      dist += rg.norm();
    }
    if (n == 0) return;
    std::printf("  L %d: %.4f / %.3f / %.2f\n", L, std::sqrt(sq / n), rot / n, dist / n);
    const Eigen::Vector3d row(1.0, L, static_cast<double>(L) * L);
    ata += row * row.transpose();
    atb += row * (sq / n);
  }
  const Eigen::Vector3d abc = ata.ldlt().solve(atb);
  std::printf("fit e(L)^2 = a + b L + c L^2: per-pose noise sqrt(a / 2) = %.4f m (each axis %.4f m), "
              "per-step sqrt(b) = %.4f m\n", std::sqrt(std::max(0.0, abc(0)) / 2),
              std::sqrt(std::max(0.0, abc(0)) / 4), std::sqrt(std::max(0.0, abc(1))));
}

double rms(const std::vector<double>& v) {
  double q = 0.0;
  for (double x : v) q += x * x;
  return v.empty() ? 0.0 : std::sqrt(q / v.size());
}

// --consistency: the corrections the scans ask of the corrected poses, pass by pass.
void consistency(const Selected& s, const Options& o) {
  splam_mm::tools::ScanConsistencyConfig c = o.consistency;
  c.icp = EngineConfig().icp;
  c.icp.normal_neighbors = o.normal_neighbors;
  const auto passes = splam_mm::tools::scanConsistency(s.scans, s.truth, c);
  for (size_t k = 0; k < passes.size(); ++k) {
    std::vector<double> along, lateral, heading;
    for (size_t i = 0; i < passes[k].corrections.size(); ++i) {
      const auto& sc = passes[k].corrections[i];
      if (!sc.accepted) continue;
      along.push_back(sc.correction.x);
      lateral.push_back(sc.correction.y);
      heading.push_back(sc.correction.theta * 180.0 / M_PI);
      if (k == 0 && o.print_corrections) {
        std::printf("scan %zu %+.4f %+.4f %+.3f %.4f\n", i, sc.correction.x, sc.correction.y,
                    sc.correction.theta * 180.0 / M_PI, sc.translation_constraint);
      }
    }
    const RelativeError re = relativePoseError(passes[k].poses, s.truth);
    std::printf("consistency K %d pass %zu: corrections RMS along %.4f lateral %.4f m heading %.3f deg (%zu of %zu "
                "refused); RPE of the moved poses vs corrected %.4f +- %.4f m, %.3f deg\n", c.neighbors, k + 1,
                rms(along), rms(lateral), rms(heading), s.scans.size() - along.size(), s.scans.size(), re.trans_mean,
                re.trans_std, re.rot_mean);
  }
  if (!passes.empty()) lags(passes.back().poses, s.truth);
}

// --fusion-oracle: the chain's increments blended with the odometry, best fixed weights.
void fusion(const Selected& s, const PairErrors& pe) {
  std::vector<Pose2D> odom;
  for (size_t i = 1; i < s.odom.size(); ++i) odom.push_back(s.odom[i - 1].inverse() * s.odom[i]);
  const splam_mm::tools::FusionOracle f = splam_mm::tools::fusionOracle(pe.steps, odom, s.truth);
  std::printf("fusion oracle (fixed weights of the registrations, searched against the truth): along %.1f lateral "
              "%.1f heading %.1f: RPE %.4f +- %.4f m, %.3f deg\n", f.w_x, f.w_y, f.w_theta, f.rpe.trans_mean,
              f.rpe.trans_std, f.rpe.rot_mean);
}

}  // namespace

int main(int argc, char** argv) {
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  Options o;
  try {
    if (!parse(argc, argv, &o)) {
      return splam_mm::tools::usageError("splam_scan_check", "unknown option, missing value or bad value", kUsage);
    }
  } catch (const std::exception&) {
    return splam_mm::tools::usageError("splam_scan_check", "bad number in the options", kUsage);
  }
  std::vector<CarmenScan> log;
  const Status st = readCarmenLog(o.carmen, &log);
  if (!st.ok()) {
    std::fprintf(stderr, "splam_scan_check: %s\n", st.toString().c_str());
    return 1;
  }
  const Selected s = select(log, o);
  if (o.run_consistency) {
    consistency(s, o);
    return 0;
  }
  PairErrors pe;
  const std::vector<Pose2D> est = chain(s, o, &pe);
  std::printf("scans %zu, selected %zu, pairs accepted %d, refused %d (K %d, beams %s, laser offset %.3f m, %s guess)\n",
              log.size(), s.scans.size(), pe.accepted, pe.failed, o.map_nodes, o.beams.c_str(), o.laser_offset,
              o.truth_guess ? "truth" : "noisy odometry");
  std::printf("pair error vs corrected: mean %.4f median %.4f p90 %.4f m, rot %.3f deg; chi2 mean %.2f\n",
              meanOf(pe.trans), quantile(pe.trans, 0.5), quantile(pe.trans, 0.9), meanOf(pe.rot_deg),
              meanOf(pe.chi2));
  std::printf("signed mean error (+- standard error): along %+.4f +- %.4f m, lateral %+.4f +- %.4f m, heading "
              "%+.4f +- %.4f deg; distance scale %.4f\n", meanOf(pe.ex), standardError(pe.ex), meanOf(pe.ey),
              standardError(pe.ey), meanOf(pe.eth_deg), standardError(pe.eth_deg),
              pe.gt_sq > 0 ? pe.dot / pe.gt_sq : 0.0);
  stretches(est, s.truth, o.stretch);
  const RelativeError re = relativePoseError(est, s.truth), ro = relativePoseError(s.odom, s.truth);
  std::printf("chained registrations: RPE %.4f +- %.4f m, %.3f deg; ATE %.3f m\n", re.trans_mean, re.trans_std,
              re.rot_mean, absoluteTrajectoryError(est, s.truth));
  lags(est, s.truth);
  if (o.fusion_oracle) fusion(s, pe);
  std::printf("noisy odometry (seed %u): RPE %.4f +- %.4f m, %.3f deg\n", o.seed, ro.trans_mean, ro.trans_std,
              ro.rot_mean);
  return 0;
}
