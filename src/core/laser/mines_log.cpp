#include "splam_mm/core/laser/mines_log.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "splam_mm/core/common/input_file.h"

namespace splam_mm {
namespace core {

Status readMinesLog(const std::string& path, const MinesKinematics& k, std::vector<MinesRecord>* out) {
  const Status file = checkInputFile(path, "Mines log");
  if (!file.ok()) return file;
  std::ifstream in(path);
  if (!in) return Status(StatusCode::kNotFound, "cannot open '" + path + "'");
  std::string line;
  int number = 0;
  bool first = true;
  double last_left = 0, last_right = 0;
  Pose2D odom;
  const double per_tick = 2.0 * M_PI * k.wheel_radius / k.ticks_per_turn;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    std::vector<double> v;
    double x;
    while (fields >> x) v.push_back(x);
    if (!fields.eof() || static_cast<int>(v.size()) < k.first_range_field + k.beams) {
      return Status(StatusCode::kCorrupt, path + ":" + std::to_string(number) + ": expected " +
                                              std::to_string(k.first_range_field + k.beams) +
                                              " numbers, got " + std::to_string(v.size()));
    }
    MinesRecord r;
    r.line = number;
    r.stamp = v[0] * 1e-6;
    if (!first) {
      const double dl = (v[2] - last_left) * per_tick, dr = (v[3] - last_right) * per_tick;
      const double d = 0.5 * (dl + dr), dth = (dr - dl) / (2.0 * k.half_axle);
      odom = odom * Pose2D(d * std::cos(0.5 * dth), d * std::sin(0.5 * dth), dth);
    }
    first = false;
    last_left = v[2];
    last_right = v[3];
    r.odom = odom;
    r.scan.laser_pose = k.laser_pose;
    r.scan.max_range = static_cast<float>(k.max_range);
    const double step = k.fov / (k.beams - 1);
    for (int i = 0; i < k.beams; ++i) {
      const double range = v[k.first_range_field + i] * 1e-3;
      if (!(range > 0.02 && range < k.max_range)) continue;
      const double a = -0.5 * k.fov + i * step;
      const Eigen::Vector2d p = k.laser_pose.transformPoint(Eigen::Vector2d(range * std::cos(a), range * std::sin(a)));
      r.scan.points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    }
    out->push_back(std::move(r));
  }
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
