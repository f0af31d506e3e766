// validateWorld: geometry and references of a loaded world.
#include <cmath>
#include <string>

#include "splam_mm/core/sim/world_loader.h"

namespace splam_mm {
namespace core {
namespace sim {
namespace {

constexpr double kMinLength = 1e-3;  // m

Status fail(const World& w, int line, const std::string& field, const std::string& what) {
  std::string where = w.source;
  if (line > 0) where += ":" + std::to_string(line);
  return Status(StatusCode::kInvalidArgument, where + ": " + field + ": " + what);
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

/** Proper or touching intersection of segments p1p2 and q1q2. */
bool segmentsIntersect(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q1,
                       const Eigen::Vector2d& q2) {
  const Eigen::Vector2d r = p2 - p1, s = q2 - q1;
  const double denom = cross(r, s);
  if (std::abs(denom) < 1e-12) {
    // Parallel: overlapping only if collinear with overlapping projections.
    if (std::abs(cross(q1 - p1, r)) > 1e-9) return false;
    const double rr = r.squaredNorm();
    const double t0 = (q1 - p1).dot(r) / rr, t1 = (q2 - p1).dot(r) / rr;
    return std::max(t0, t1) >= 0.0 && std::min(t0, t1) <= 1.0;
  }
  const double t = cross(q1 - p1, s) / denom, u = cross(q1 - p1, r) / denom;
  return t >= 0.0 && t <= 1.0 && u >= 0.0 && u <= 1.0;
}

bool known(const World& w, const std::string& name) { return w.textures.count(name) > 0; }

Status checkTextures(const World& w) {
  if (!known(w, w.floor_texture)) return fail(w, 0, "world.floor_texture", "unknown texture '" + w.floor_texture + "'");
  if (!known(w, w.ceiling_texture)) return fail(w, 0, "world.ceiling_texture", "unknown texture '" + w.ceiling_texture + "'");
  for (const auto& kv : w.textures) {
    const TextureSpec& t = kv.second;
    if (t.kind == TextureKind::kPhoto && !t.fallback.empty()) {
      auto it = w.textures.find(t.fallback);
      if (it == w.textures.end() || it->second.kind == TextureKind::kPhoto)
        return fail(w, 0, "textures." + kv.first + ".fallback",
                    "unknown or photo texture '" + t.fallback + "' (a fallback must be procedural)");
    }
  }
  for (size_t i = 0; i < w.walls.size(); ++i) {
    const Wall& wall = w.walls[i];
    if (!known(w, wall.texture))
      return fail(w, wall.line, "walls", "unknown texture '" + wall.texture + "'");
    for (const Poster& p : wall.posters) {
      if (!known(w, p.texture)) return fail(w, wall.line, "walls.posters", "unknown texture '" + p.texture + "'");
    }
  }
  for (const Door& d : w.doors) {
    if (!known(w, d.texture)) return fail(w, d.line, "doors." + d.name + ".texture", "unknown texture '" + d.texture + "'");
  }
  for (const Obstacle& o : w.obstacles) {
    if (!known(w, o.texture)) return fail(w, o.line, o.name + ".texture", "unknown texture '" + o.texture + "'");
  }
  return Status::Ok();
}

Status checkWalls(const World& w) {
  for (size_t i = 0; i < w.walls.size(); ++i) {
    const Wall& a = w.walls[i];
    if ((a.to - a.from).norm() < kMinLength)
      return fail(w, a.line, "walls", "zero-length wall (from == to at [" + std::to_string(a.from.x()) +
                                          ", " + std::to_string(a.from.y()) + "])");
    if (a.chain < 0) continue;
    for (size_t j = i + 2; j < w.walls.size() && w.walls[j].chain == a.chain; ++j) {
      const Wall& b = w.walls[j];
      // A closed polyline's last segment meets the first at its start: ignore that shared point.
      const bool shared = (b.to - a.from).norm() < kMinLength;
      const double e = 1e-6;
      const bool hit = shared ? segmentsIntersect(a.from + e * (a.to - a.from), a.to, b.from,
                                                  b.to - e * (b.to - b.from))
                              : segmentsIntersect(a.from, a.to, b.from, b.to);
      if (hit)
        return fail(w, a.line, "walls.polyline", "self-intersecting polyline (segments " +
                                                     std::to_string(i) + " and " + std::to_string(j) + ")");
    }
  }
  return Status::Ok();
}

/** waits and sessions of a person built in code (the loader checks them with their lines too). */
Status checkPersonTimes(const World& w, const Person& p) {
  if (!p.waits.empty() && p.waits.size() != p.waypoints.size())
    return fail(w, p.line, p.name + ".waits", "one value per waypoint (" + std::to_string(p.waits.size()) +
                                                  " for " + std::to_string(p.waypoints.size()) + ")");
  for (double t : p.waits) {
    if (!std::isfinite(t) || t < 0.0 || t > Person::kMaxWait)
      return fail(w, p.line, p.name + ".waits", "each must be finite and in [0, 3600] s");
  }
  for (size_t i = 0; i < p.sessions.size(); ++i) {
    if (p.sessions[i] < 0 || p.sessions[i] > Person::kMaxSession)
      return fail(w, p.line, p.name + ".sessions", "each must be in [0, 999]");
    for (size_t j = 0; j < i; ++j) {
      if (p.sessions[j] == p.sessions[i])
        return fail(w, p.line, p.name + ".sessions", "duplicate session " + std::to_string(p.sessions[i]));
    }
  }
  return Status::Ok();
}

Status checkMovers(const World& w) {
  for (const Door& d : w.doors) {
    if ((d.end - d.hinge).norm() < kMinLength) return fail(w, d.line, "doors." + d.name, "zero-length door (hinge == end)");
  }
  for (const Person& p : w.people) {
    double loop = 0.0;
    for (size_t i = 0; i < p.waypoints.size(); ++i)
      loop += (p.waypoints[(i + 1) % p.waypoints.size()] - p.waypoints[i]).norm();
    if (loop < kMinLength) return fail(w, p.line, p.name + ".waypoints", "the loop has zero length");
    Status s = checkPersonTimes(w, p);
    if (!s.ok()) return s;
  }
  for (const auto& kv : w.routes) {
    if (kv.second.empty()) return fail(w, 0, "routes." + kv.first, "empty route");
  }
  return Status::Ok();
}

}  // namespace

Status validateWorld(const World& w) {
  Status s = checkTextures(w);
  if (s.ok()) s = checkWalls(w);
  if (s.ok()) s = checkMovers(w);
  return s;
}

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
