#include "splam_mm/core/sim/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace splam_mm {
namespace core {
namespace sim {
namespace {

constexpr double kEps = 1e-9;

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

/** Diffuse lighting of a vertical surface with horizontal normal n from a fixed light. */
float shadeFor(const Eigen::Vector2d& n) {
  const Eigen::Vector2d light(0.6, 0.8);
  return static_cast<float>(0.78 + 0.22 * std::abs(n.normalized().dot(light)));
}

Scene::Segment makeSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double bottom, double top,
                           int texture) {
  Scene::Segment s;
  s.a = a;
  s.e = b - a;
  s.length = s.e.norm();
  s.bottom = static_cast<float>(bottom);
  s.top = static_cast<float>(top);
  s.texture = texture;
  s.shade = shadeFor(Eigen::Vector2d(-s.e.y(), s.e.x()));
  return s;
}

bool hitSegment(const Scene::Segment& s, const Eigen::Vector2d& o, const Eigen::Vector2d& d, double max_z,
                RayHit* out) {
  const double den = cross(d, s.e);
  if (std::abs(den) < kEps) return false;
  const Eigen::Vector2d ao = s.a - o;
  const double z = cross(ao, s.e) / den;
  if (z <= kEps || z > max_z) return false;
  const double t = cross(ao, d) / den;
  if (t < 0.0 || t > 1.0) return false;
  RayHit h;
  h.z_in = h.z_out = z;
  h.bottom = s.bottom;
  h.top = s.top;
  h.texture = s.texture;
  h.u = t * s.length;
  h.shade = s.shade;
  h.poster_begin = s.poster_begin;
  h.poster_end = s.poster_end;
  h.primitive = &s;
  *out = h;
  return true;
}

bool hitBox(const Scene::Box& b, const Eigen::Vector2d& o, const Eigen::Vector2d& d, double max_z,
            RayHit* out) {
  // Ray in the box frame, then the slab test.
  const Eigen::Vector2d q = o - b.c;
  const double ox = b.cos_yaw * q.x() + b.sin_yaw * q.y(), oy = -b.sin_yaw * q.x() + b.cos_yaw * q.y();
  const double dx = b.cos_yaw * d.x() + b.sin_yaw * d.y(), dy = -b.sin_yaw * d.x() + b.cos_yaw * d.y();
  double t_in = -std::numeric_limits<double>::infinity(), t_out = std::numeric_limits<double>::infinity();
  int axis = 0;
  const double o2[2] = {ox, oy}, d2[2] = {dx, dy}, h2[2] = {b.hx, b.hy};
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d2[k]) < kEps) {
      if (std::abs(o2[k]) > h2[k]) return false;
      continue;
    }
    double t0 = (-h2[k] - o2[k]) / d2[k], t1 = (h2[k] - o2[k]) / d2[k];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_in) {
      t_in = t0;
      axis = k;
    }
    t_out = std::min(t_out, t1);
  }
  if (t_in > t_out || t_in <= kEps || t_in > max_z) return false;
  RayHit h;
  h.z_in = t_in;
  h.z_out = t_out;
  h.top = b.top;
  h.texture = b.texture;
  h.solid = true;
  const double px = ox + t_in * dx, py = oy + t_in * dy;
  h.u = axis == 0 ? py + b.hy : px + b.hx;
  const Eigen::Vector2d n_local = axis == 0 ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1);
  h.shade = shadeFor(Eigen::Vector2d(b.cos_yaw * n_local.x() - b.sin_yaw * n_local.y(),
                                     b.sin_yaw * n_local.x() + b.cos_yaw * n_local.y()));
  h.primitive = &b;
  *out = h;
  return true;
}

bool hitCylinder(const Scene::Cylinder& c, const Eigen::Vector2d& o, const Eigen::Vector2d& d, double max_z,
                 RayHit* out) {
  const Eigen::Vector2d q = o - c.c;
  const double a = d.squaredNorm(), b = q.dot(d), cc = q.squaredNorm() - c.r * c.r;
  const double disc = b * b - a * cc;
  if (disc <= 0.0) return false;
  const double sq = std::sqrt(disc);
  const double t_in = (-b - sq) / a, t_out = (-b + sq) / a;
  if (t_in <= kEps || t_in > max_z) return false;
  RayHit h;
  h.z_in = t_in;
  h.z_out = t_out;
  h.bottom = c.bottom;
  h.top = c.top;
  h.texture = c.texture;
  h.solid = true;
  const Eigen::Vector2d p = q + t_in * d;
  h.u = c.r * (std::atan2(p.y(), p.x()) - c.yaw + M_PI);
  h.shade = shadeFor(p);
  h.primitive = &c;
  *out = h;
  return true;
}

double pointSegmentDistance(const Eigen::Vector2d& p, const Scene::Segment& s) {
  const double t = std::clamp((p - s.a).dot(s.e) / std::max(kEps, s.e.squaredNorm()), 0.0, 1.0);
  return (s.a + t * s.e - p).norm();
}

double pointBoxDistance(const Eigen::Vector2d& p, const Scene::Box& b) {
  const Eigen::Vector2d q = p - b.c;
  const double x = std::abs(b.cos_yaw * q.x() + b.sin_yaw * q.y()) - b.hx;
  const double y = std::abs(-b.sin_yaw * q.x() + b.cos_yaw * q.y()) - b.hy;
  const double outside = Eigen::Vector2d(std::max(x, 0.0), std::max(y, 0.0)).norm();
  return outside + std::min(std::max(x, y), 0.0);
}

}  // namespace

Status Scene::build(const World& world, TextureLibrary* textures) {
  world_ = &world;
  textures_ = textures;
  static_segments_.clear();
  boxes_.clear();
  static_cylinders_.clear();
  posters_.clear();
  floor_texture_ = textures->id(world.floor_texture);
  ceiling_texture_ = textures->id(world.ceiling_texture);
  ceiling_height_ = world.ceiling_height;
  if (floor_texture_ < 0 || ceiling_texture_ < 0)
    return Status(StatusCode::kInvalidArgument, world.source + ": floor or ceiling texture not built");
  for (const Wall& w : world.walls) {
    Segment s = makeSegment(w.from, w.to, w.bottom, w.top, textures->id(w.texture));
    s.poster_begin = static_cast<int>(posters_.size());
    for (const Poster& p : w.posters) {
      ScenePoster sp;
      sp.texture = textures->id(p.texture);
      const Texture& t = textures->get(sp.texture);
      const double pw = p.width > 0 ? p.width : t.width_m, ph = p.height > 0 ? p.height : t.height_m;
      sp.u0 = p.at;
      sp.u1 = p.at + pw;
      sp.v0 = p.bottom;
      sp.v1 = p.bottom + ph;
      sp.scale_u = t.width_m / pw;
      sp.scale_v = t.height_m / ph;
      posters_.push_back(sp);
    }
    s.poster_end = static_cast<int>(posters_.size());
    static_segments_.push_back(s);
  }
  door_textures_.clear();
  for (const Door& d : world.doors) {
    door_textures_.push_back(textures->id(d.texture));
    if (d.height < world.wall_height)  // lintel above the door
      static_segments_.push_back(makeSegment(d.hinge, d.end, d.height, world.wall_height,
                                             textures->id(world.wall_texture)));
  }
  for (const Obstacle& o : world.obstacles) {
    if (o.radius > 0.0) {
      Cylinder c;
      c.c = o.center;
      c.r = o.radius;
      c.top = static_cast<float>(o.height);
      c.texture = textures->id(o.texture);
      static_cylinders_.push_back(c);
    } else {
      Box b;
      b.c = o.center;
      b.cos_yaw = std::cos(o.yaw);
      b.sin_yaw = std::sin(o.yaw);
      b.hx = 0.5 * o.size_x;
      b.hy = 0.5 * o.size_y;
      b.top = static_cast<float>(o.height);
      b.texture = textures->id(o.texture);
      boxes_.push_back(b);
    }
  }
  person_textures_.clear();
  for (const Person& p : world.people) {
    Texture t = makePersonTexture(p);
    t.name = "person:" + p.name;
    person_textures_.push_back(textures->add(std::move(t)));
  }
  update(0.0, std::vector<bool>());
  return Status::Ok();
}

void Scene::update(double t, const std::vector<bool>& door_open, int session) {
  if (!world_) return;
  dynamic_segments_.clear();
  for (size_t i = 0; i < world_->doors.size(); ++i) {
    const Door& d = world_->doors[i];
    const bool open = i < door_open.size() ? door_open[i] : World::scheduledOpen(d, t);
    dynamic_segments_.push_back(makeSegment(d.hinge, World::doorEnd(d, open), 0.0, d.height, door_textures_[i]));
  }
  people_.clear();
  for (size_t i = 0; i < world_->people.size(); ++i) {
    const Person& p = world_->people[i];
    if (!p.inSession(session)) continue;
    Cylinder c;
    c.c = World::personPosition(p, t, &c.yaw);
    c.r = p.radius;
    c.top = static_cast<float>(p.height);
    c.texture = person_textures_[i];
    c.person = true;
    people_.push_back(c);
  }
}

void Scene::castRay(const Eigen::Vector2d& o, const Eigen::Vector2d& d, double max_z,
                    std::vector<RayHit>* hits) const {
  hits->clear();
  RayHit h;
  for (const Segment& s : static_segments_) if (hitSegment(s, o, d, max_z, &h)) hits->push_back(h);
  for (const Segment& s : dynamic_segments_) if (hitSegment(s, o, d, max_z, &h)) hits->push_back(h);
  for (const Box& b : boxes_) if (hitBox(b, o, d, max_z, &h)) hits->push_back(h);
  for (const Cylinder& c : static_cylinders_) if (hitCylinder(c, o, d, max_z, &h)) hits->push_back(h);
  for (const Cylinder& c : people_) if (hitCylinder(c, o, d, max_z, &h)) hits->push_back(h);
  std::sort(hits->begin(), hits->end(), [](const RayHit& a, const RayHit& b) { return a.z_in < b.z_in; });
}

namespace {

/** True when the circle (centre q, radius r) meets the wedge around the unit direction m with
 *  half-angle `half` from o, within max_distance. */
bool circleInWedge(const Eigen::Vector2d& o, const Eigen::Vector2d& m, double half, double max_distance,
                   const Eigen::Vector2d& q, double r) {
  const Eigen::Vector2d v = q - o;
  const double dist = v.norm();
  if (dist <= r) return true;
  if (dist - r > max_distance) return false;
  const double angle = std::atan2(cross(m, v), m.dot(v));
  return std::abs(angle) <= half + std::asin(std::min(1.0, r / dist)) + 1e-6;
}

}  // namespace

template <class Keep>
void Scene::gather(const Eigen::Vector2d& o, const Keep& keep, Candidates* out) const {
  out->items.clear();
  auto add = [&](Candidates::Kind kind, const void* p, const Eigen::Vector2d& c, double r) {
    if (!keep(c, r)) return;
    Candidates::Item item;
    item.kind = kind;
    item.primitive = p;
    item.min_distance = std::max(0.0, (c - o).norm() - r);
    out->items.push_back(item);
  };
  for (const auto* list : {&static_segments_, &dynamic_segments_}) {
    for (const Segment& s : *list) add(Candidates::kSegment, &s, s.a + 0.5 * s.e, 0.5 * s.length);
  }
  for (const Box& b : boxes_) add(Candidates::kBox, &b, b.c, std::hypot(b.hx, b.hy));
  for (const auto* list : {&static_cylinders_, &people_}) {
    for (const Cylinder& c : *list) add(Candidates::kCylinder, &c, c.c, c.r);
  }
  std::stable_sort(out->items.begin(), out->items.end(), [](const Candidates::Item& x, const Candidates::Item& y) {
    return x.min_distance < y.min_distance;
  });
}

void Scene::candidates(const Eigen::Vector2d& o, const Eigen::Vector2d& d0, const Eigen::Vector2d& d1,
                       double max_distance, Candidates* out) const {
  const Eigen::Vector2d u0 = d0.normalized(), u1 = d1.normalized();
  Eigen::Vector2d m = u0 + u1;
  m = m.norm() > kEps ? m.normalized() : Eigen::Vector2d(-u0.y(), u0.x());
  const double half = 0.5 * std::acos(std::clamp(u0.dot(u1), -1.0, 1.0));
  gather(o, [&](const Eigen::Vector2d& c, double r) { return circleInWedge(o, m, half, max_distance, c, r); }, out);
}

void Scene::allPrimitives(const Eigen::Vector2d& o, Candidates* out) const {
  gather(o, [](const Eigen::Vector2d&, double) { return true; }, out);
}

int Scene::bounds(const Candidates::Item& c, Eigen::Vector2d corners[4], double* bottom, double* top) const {
  switch (c.kind) {
    case Candidates::kSegment: {
      const Segment& s = *static_cast<const Segment*>(c.primitive);
      corners[0] = s.a;
      corners[1] = s.a + s.e;
      *bottom = s.bottom;
      *top = s.top;
      return 2;
    }
    case Candidates::kBox: {
      const Box& b = *static_cast<const Box*>(c.primitive);
      const Eigen::Vector2d ax(b.cos_yaw * b.hx, b.sin_yaw * b.hx), ay(-b.sin_yaw * b.hy, b.cos_yaw * b.hy);
      corners[0] = b.c - ax - ay;
      corners[1] = b.c + ax - ay;
      corners[2] = b.c + ax + ay;
      corners[3] = b.c - ax + ay;
      *bottom = 0.0;
      *top = b.top;
      return 4;
    }
    case Candidates::kCylinder: {
      const Cylinder& y = *static_cast<const Cylinder*>(c.primitive);
      corners[0] = y.c + Eigen::Vector2d(-y.r, -y.r);
      corners[1] = y.c + Eigen::Vector2d(y.r, -y.r);
      corners[2] = y.c + Eigen::Vector2d(y.r, y.r);
      corners[3] = y.c + Eigen::Vector2d(-y.r, y.r);
      *bottom = y.bottom;
      *top = y.top;
      return 4;
    }
  }
  return 0;
}

bool Scene::castRay(const Eigen::Vector2d& o, const Eigen::Vector2d& d, double max_z, const Candidates::Item& c,
                    RayHit* hit) const {
  switch (c.kind) {
    case Candidates::kSegment: return hitSegment(*static_cast<const Segment*>(c.primitive), o, d, max_z, hit);
    case Candidates::kBox: return hitBox(*static_cast<const Box*>(c.primitive), o, d, max_z, hit);
    case Candidates::kCylinder: return hitCylinder(*static_cast<const Cylinder*>(c.primitive), o, d, max_z, hit);
  }
  return false;
}

double Scene::rangeAtHeight(const Eigen::Vector2d& o, const Eigen::Vector2d& d, double height,
                            double max_range) const {
  thread_local std::vector<RayHit> hits;
  castRay(o, d, max_range, &hits);
  for (const RayHit& h : hits) {
    if (h.bottom <= height && height < h.top) return h.z_in;
  }
  return std::numeric_limits<double>::infinity();
}

double Scene::clearance(const Eigen::Vector2d& p, double max_height, bool with_people) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto* list : {&static_segments_, &dynamic_segments_}) {
    for (const Segment& s : *list) {
      if (s.bottom < max_height) best = std::min(best, pointSegmentDistance(p, s));
    }
  }
  for (const Box& b : boxes_) best = std::min(best, pointBoxDistance(p, b));
  for (const Cylinder& c : static_cylinders_) best = std::min(best, (p - c.c).norm() - c.r);
  if (with_people) {
    for (const Cylinder& c : people_) best = std::min(best, (p - c.c).norm() - c.r);
  }
  return best;
}

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
