#include "splam_mm/core/sim/world.h"

#include <algorithm>
#include <cmath>

namespace splam_mm {
namespace core {
namespace sim {

bool World::scheduledOpen(const Door& door, double t) {
  if (door.schedule.empty()) return door.initially_open;
  double local = t;
  if (door.period > 0.0) local = std::fmod(std::max(0.0, t), door.period);
  bool open = door.initially_open;
  for (const auto& event : door.schedule) {
    if (event.first <= local) open = event.second;
  }
  return open;
}

bool Person::inSession(int session) const {
  return sessions.empty() || std::find(sessions.begin(), sessions.end(), session) != sessions.end();
}

Eigen::Vector2d World::personPosition(const Person& person, double t, double* yaw) {
  const std::vector<Eigen::Vector2d>& w = person.waypoints;
  const size_t n = w.size();
  if (yaw) *yaw = 0.0;
  if (n == 0) return Eigen::Vector2d::Zero();
  const auto leg = [&](size_t i) { return (w[(i + 1) % n] - w[i]).norm(); };
  const auto wait = [&](size_t j) { return j < person.waits.size() ? std::max(0.0, person.waits[j]) : 0.0; };
  double length = 0.0, waits = 0.0;
  for (size_t i = 0; i < n; ++i) {
    length += leg(i);
    waits += wait(i);
  }
  if (n == 1 || length <= 0.0 || !(person.speed > 0.0)) return w[0];
  const double period = length / person.speed + waits;
  // Loop time at t = 0 (0: leaving waypoint 0): the walk to `phase` plus the waits at the waypoints
  // passed on the way (at a waypoint: its wait is over).
  double s = std::fmod(person.phase, length);
  if (s < 0.0) s += length;
  double tau = s / person.speed, cum = 0.0;
  for (size_t j = 1; j < n; ++j) {
    cum += leg(j - 1);
    if (cum > s) break;
    tau += wait(j);
  }
  tau = std::fmod(tau + std::max(0.0, t), period);
  // Heading before the first leg: the last leg of non-zero length (zero-length legs keep the heading).
  double heading = 0.0;
  for (size_t k = n; k-- > 0;) {
    const Eigen::Vector2d d = w[(k + 1) % n] - w[k];
    if (d.norm() > 0.0) {
      heading = std::atan2(d.y(), d.x());
      break;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = w[i];
    const Eigen::Vector2d& b = w[(i + 1) % n];
    const double len = leg(i), walk = len / person.speed;
    if (len > 0.0) heading = std::atan2(b.y() - a.y(), b.x() - a.x());
    if (yaw) *yaw = heading;
    if (tau < walk) return a + (b - a) / len * std::min(tau * person.speed, len);
    tau -= walk;
    const double stand = wait((i + 1) % n);
    if (tau < stand) return b;
    tau -= stand;
  }
  return w[0];  // rounding at the very end of the loop
}

Eigen::Vector2d World::doorEnd(const Door& door, bool open) {
  if (!open) return door.end;
  const Eigen::Vector2d d = door.end - door.hinge;
  const double c = std::cos(door.open_angle), s = std::sin(door.open_angle);
  return door.hinge + Eigen::Vector2d(c * d.x() - s * d.y(), s * d.x() + c * d.y());
}

int World::findDoor(const std::string& name) const {
  for (size_t i = 0; i < doors.size(); ++i) {
    if (doors[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
