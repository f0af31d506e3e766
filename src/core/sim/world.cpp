#include "splam_mm/core/sim/world.h"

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

Eigen::Vector2d World::personPosition(const Person& person, double t, double* yaw) {
  const size_t n = person.waypoints.size();
  if (n == 0) return Eigen::Vector2d::Zero();
  if (n == 1) {
    if (yaw) *yaw = 0.0;
    return person.waypoints[0];
  }
  double loop = 0.0;
  for (size_t i = 0; i < n; ++i) loop += (person.waypoints[(i + 1) % n] - person.waypoints[i]).norm();
  if (loop <= 0.0) return person.waypoints[0];
  double s = std::fmod(person.phase + person.speed * std::max(0.0, t), loop);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = person.waypoints[i];
    const Eigen::Vector2d& b = person.waypoints[(i + 1) % n];
    const double len = (b - a).norm();
    if (s <= len || i + 1 == n) {
      const Eigen::Vector2d d = len > 0.0 ? Eigen::Vector2d((b - a) / len) : Eigen::Vector2d(1, 0);
      if (yaw) *yaw = std::atan2(d.y(), d.x());
      return a + d * std::min(s, len);
    }
    s -= len;
  }
  return person.waypoints[0];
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
