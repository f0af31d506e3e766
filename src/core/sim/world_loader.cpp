// World file parsing with yaml-cpp. yaml-cpp reports errors by exceptions: they are caught here and
// turned into a Status naming file:line and the field, so none leaves the core.
#include "splam_mm/core/sim/world_loader.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "sim/yaml_reader.h"
#include "splam_mm/core/common/input_file.h"

namespace splam_mm {
namespace core {
namespace sim {
namespace {

constexpr double kMaxCoord = 1000.0;   // m, |x|, |y| of any point
constexpr double kMaxHeight = 20.0;    // m

Status readTexture(const YamlReader& r, const std::string& name, const YAML::Node& n,
                   const std::string& base_dir, TextureSpec* t) {
  const std::string f = "textures." + name;
  t->name = name;
  std::string type;
  Status s = r.string(n, "type", f, &type, true);
  if (!s.ok()) return s;
  static const std::map<std::string, TextureKind> kinds = {
      {"plain", TextureKind::kPlain},   {"noise", TextureKind::kNoise},
      {"bricks", TextureKind::kBricks}, {"tiles", TextureKind::kTiles},
      {"poster", TextureKind::kPoster}, {"wood", TextureKind::kWood},
      {"checker", TextureKind::kChecker}, {"photo", TextureKind::kPhoto}};
  auto it = kinds.find(type);
  if (it == kinds.end())
    return r.error(n["type"], f + ".type",
                   "unknown texture type '" + type +
                       "' (plain, noise, bricks, tiles, poster, wood, checker, photo)");
  t->kind = it->second;
  if (!(s = r.color(n, "color", f, &t->color, false)).ok()) return s;
  if (!(s = r.color(n, "color2", f, &t->color2, false)).ok()) return s;
  if (!(s = r.number(n, "amplitude", f, &t->amplitude, false, 0.0, 128.0)).ok()) return s;
  if (!(s = r.integer(n, "seed", f, &t->seed, false, 0, 1 << 30)).ok()) return s;
  if (!(s = r.number(n, "pixels_per_metre", f, &t->pixels_per_metre, false, 10.0, 2000.0)).ok())
    return s;
  Eigen::Vector2d size(t->width, t->height);
  if (!(s = r.point(n, "size", f, &size, false)).ok()) return s;
  if (size.x() <= 0.01 || size.y() <= 0.01 || size.x() > 100.0 || size.y() > 100.0)
    return r.error(n["size"], f + ".size", "out of range (0.01..100 m)");
  t->width = size.x();
  t->height = size.y();
  if (t->kind == TextureKind::kPhoto) {
    if (!(s = r.string(n, "file", f, &t->file, true)).ok()) return s;
    if (!t->file.empty() && t->file[0] != '/' && !base_dir.empty()) t->file = base_dir + "/" + t->file;
    if (!(s = r.string(n, "fallback", f, &t->fallback, false)).ok()) return s;
  }
  return Status::Ok();
}

Status readPosters(const YamlReader& r, const YAML::Node& n, const std::string& f, Wall* w) {
  const YAML::Node list = n["posters"];
  if (!list) return Status::Ok();
  if (!list.IsSequence()) return r.error(list, f + ".posters", "must be a list");
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string pf = f + ".posters[" + std::to_string(i) + "]";
    Poster p;
    Status s = r.string(list[i], "texture", pf, &p.texture, true);
    if (s.ok()) s = r.number(list[i], "at", pf, &p.at, true, 0.0, 1000.0);
    if (s.ok()) s = r.number(list[i], "bottom", pf, &p.bottom, false, 0.0, kMaxHeight);
    if (s.ok()) s = r.number(list[i], "width", pf, &p.width, false, 0.0, 100.0);
    if (s.ok()) s = r.number(list[i], "height", pf, &p.height, false, 0.0, 100.0);
    if (!s.ok()) return s;
    w->posters.push_back(p);
  }
  return Status::Ok();
}

Status readWalls(const YamlReader& r, const YAML::Node& list, double default_height,
                 const std::string& default_texture, World* world) {
  if (!list) return Status::Ok();
  if (!list.IsSequence()) return r.error(list, "walls", "must be a list");
  int chain = 0;
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    const std::string f = "walls[" + std::to_string(i) + "]";
    if (!n.IsMap()) return r.error(n, f, "must be a map");
    Wall proto;
    proto.top = default_height;
    proto.texture = default_texture;
    proto.line = r.line(n);
    Status s = r.number(n, "height", f, &proto.top, false, 0.05, kMaxHeight);
    if (s.ok()) s = r.number(n, "bottom", f, &proto.bottom, false, 0.0, kMaxHeight);
    if (s.ok()) s = r.string(n, "texture", f, &proto.texture, false);
    if (!s.ok()) return s;
    if (proto.bottom >= proto.top) return r.error(n, f + ".bottom", "must be below the wall's height");
    std::vector<Eigen::Vector2d> pts;
    if (n["polyline"]) {
      if (!(s = r.pointList(n, "polyline", f, &pts, 2)).ok()) return s;
      proto.chain = chain++;
    } else {
      pts.resize(2);
      if (!(s = r.point(n, "from", f, &pts[0], true)).ok()) return s;
      if (!(s = r.point(n, "to", f, &pts[1], true)).ok()) return s;
    }
    for (size_t k = 0; k + 1 < pts.size(); ++k) {
      Wall w = proto;
      w.from = pts[k];
      w.to = pts[k + 1];
      if (k == 0 && (s = readPosters(r, n, f, &w)).ok() == false) return s;
      world->walls.push_back(w);
    }
  }
  return Status::Ok();
}

Status readDoors(const YamlReader& r, const YAML::Node& list, World* world) {
  if (!list) return Status::Ok();
  if (!list.IsSequence()) return r.error(list, "doors", "must be a list");
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    const std::string f = "doors[" + std::to_string(i) + "]";
    Door d;
    d.line = r.line(n);
    double angle_deg = 90.0;
    Status s = r.string(n, "name", f, &d.name, true);
    if (s.ok()) s = r.point(n, "hinge", f, &d.hinge, true);
    if (s.ok()) s = r.point(n, "end", f, &d.end, true);
    if (s.ok()) s = r.number(n, "height", f, &d.height, false, 0.5, kMaxHeight);
    if (s.ok()) s = r.number(n, "open_angle", f, &angle_deg, false, -180.0, 180.0);
    if (s.ok()) s = r.string(n, "texture", f, &d.texture, true);
    if (s.ok()) s = r.boolean(n, "open", f, &d.initially_open, false);
    if (s.ok()) s = r.number(n, "period", f, &d.period, false, 0.0, 1e7);
    if (s.ok()) s = r.schedule(n, "schedule", f, &d.schedule);
    if (!s.ok()) return s;
    d.open_angle = angle_deg * M_PI / 180.0;
    if (world->findDoor(d.name) >= 0) return r.error(n["name"], f + ".name", "duplicate door name");
    world->doors.push_back(d);
  }
  return Status::Ok();
}

Status readObstacles(const YamlReader& r, const YAML::Node& list, World* world) {
  if (!list) return Status::Ok();
  if (!list.IsSequence()) return r.error(list, "obstacles", "must be a list");
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    const std::string f = "obstacles[" + std::to_string(i) + "]";
    Obstacle o;
    o.line = r.line(n);
    o.name = f;
    Eigen::Vector2d size(o.size_x, o.size_y);
    double yaw_deg = 0.0;
    Status s = r.string(n, "name", f, &o.name, false);
    if (s.ok()) s = r.point(n, "center", f, &o.center, true);
    if (s.ok()) s = r.point(n, "size", f, &size, false);
    if (s.ok()) s = r.number(n, "radius", f, &o.radius, false, 0.0, 10.0);
    if (s.ok()) s = r.number(n, "yaw", f, &yaw_deg, false, -360.0, 360.0);
    if (s.ok()) s = r.number(n, "height", f, &o.height, true, 0.01, kMaxHeight);
    if (s.ok()) s = r.string(n, "texture", f, &o.texture, true);
    if (!s.ok()) return s;
    if (size.x() <= 0.01 || size.y() <= 0.01 || size.x() > 20 || size.y() > 20)
      return r.error(n["size"], f + ".size", "out of range (0.01..20 m)");
    o.size_x = size.x();
    o.size_y = size.y();
    o.yaw = yaw_deg * M_PI / 180.0;
    world->obstacles.push_back(o);
  }
  return Status::Ok();
}

Status readPeople(const YamlReader& r, const YAML::Node& list, World* world) {
  if (!list) return Status::Ok();
  if (!list.IsSequence()) return r.error(list, "people", "must be a list");
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    const std::string f = "people[" + std::to_string(i) + "]";
    Person p;
    p.line = r.line(n);
    p.name = f;
    Status s = r.string(n, "name", f, &p.name, false);
    if (s.ok()) s = r.number(n, "speed", f, &p.speed, true, 0.5, 1.4);
    if (s.ok()) s = r.number(n, "radius", f, &p.radius, false, 0.1, 0.6);
    if (s.ok()) s = r.number(n, "height", f, &p.height, false, 0.5, 2.5);
    if (s.ok()) s = r.number(n, "phase", f, &p.phase, false, 0.0, 1e6);
    if (s.ok()) s = r.color(n, "shirt", f, &p.shirt, false);
    if (s.ok()) s = r.pointList(n, "waypoints", f, &p.waypoints, 2);
    if (s.ok()) s = r.numberList(n, "waits", f, &p.waits, 0.0, Person::kMaxWait);
    if (s.ok()) s = r.integerSet(n, "sessions", f, &p.sessions, 0, Person::kMaxSession);
    if (!s.ok()) return s;
    if (n["waits"] && p.waits.size() != p.waypoints.size())
      return r.error(n["waits"], f + ".waits",
                     std::to_string(p.waits.size()) + " values for " + std::to_string(p.waypoints.size()) +
                         " waypoints (one per waypoint, s)");
    world->people.push_back(p);
  }
  return Status::Ok();
}

Status readRoutes(const YamlReader& r, const YAML::Node& map, World* world) {
  if (!map) return Status::Ok();
  if (!map.IsMap()) return r.error(map, "routes", "must be a map of name: [[x, y, theta_deg], ...]");
  for (const auto& kv : map) {
    const std::string name = kv.first.as<std::string>();
    std::vector<Pose2D> poses;
    Status s = r.poseList(map, name, "routes", &poses);
    if (!s.ok()) return s;
    world->routes[name] = poses;
  }
  return Status::Ok();
}

Status readHeader(const YamlReader& r, const YAML::Node& root, World* world, double* wall_height,
                  std::string* wall_texture) {
  const YAML::Node w = root["world"];
  if (!w || !w.IsMap()) return r.error(root, "world", "missing field (name, ceiling_height, ...)");
  Status s = r.string(w, "name", "world", &world->name, true);
  if (s.ok()) s = r.number(w, "ceiling_height", "world", &world->ceiling_height, false, 1.0, kMaxHeight);
  if (s.ok()) s = r.string(w, "floor_texture", "world", &world->floor_texture, true);
  if (s.ok()) s = r.string(w, "ceiling_texture", "world", &world->ceiling_texture, true);
  *wall_height = world->ceiling_height;
  if (s.ok()) s = r.number(w, "wall_height", "world", wall_height, false, 0.05, kMaxHeight);
  if (s.ok()) s = r.string(w, "wall_texture", "world", wall_texture, true);
  if (s.ok()) s = r.pose(root, "start_pose", "", &world->start_pose, false);
  return s;
}

void computeBounds(World* w) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = Eigen::Vector2d::Constant(-1e9);
  for (const Wall& wall : w->walls) {
    lo = lo.cwiseMin(wall.from).cwiseMin(wall.to);
    hi = hi.cwiseMax(wall.from).cwiseMax(wall.to);
  }
  if (w->walls.empty()) lo = hi = Eigen::Vector2d::Zero();
  w->min_corner = lo;
  w->max_corner = hi;
}

}  // namespace

Status parseWorld(const std::string& yaml_text, const std::string& source, World* world,
                  const std::string& base_dir) {
  *world = World();
  world->source = source;
  YamlReader r(source);
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsMap()) return Status(StatusCode::kInvalidArgument, source + ": not a YAML map");
    Status s = readHeader(r, root, world, &world->wall_height, &world->wall_texture);
    if (!s.ok()) return s;
    const YAML::Node tex = root["textures"];
    if (!tex || !tex.IsMap()) return r.error(root, "textures", "missing field (a map name: spec)");
    for (const auto& kv : tex) {
      TextureSpec t;
      const std::string name = kv.first.as<std::string>();
      if (!(s = readTexture(r, name, kv.second, base_dir, &t)).ok()) return s;
      world->textures[name] = t;
    }
    if (s.ok()) s = readWalls(r, root["walls"], world->wall_height, world->wall_texture, world);
    if (s.ok()) s = readDoors(r, root["doors"], world);
    if (s.ok()) s = readObstacles(r, root["obstacles"], world);
    if (s.ok()) s = readPeople(r, root["people"], world);
    if (s.ok()) s = readRoutes(r, root["routes"], world);
    if (!s.ok()) return s;
  } catch (const YAML::Exception& e) {
    return Status(StatusCode::kInvalidArgument,
                  source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  Status s = validateWorld(*world);
  if (!s.ok()) return s;
  computeBounds(world);
  return Status::Ok();
}

Status loadWorldFile(const std::string& path, World* world) {
  const Status checked = checkInputFile(path, "world file");
  if (checked.code() == StatusCode::kInvalidArgument) return checked;  // a missing file: below
  std::ifstream in(path);
  if (!in) return Status(StatusCode::kNotFound, path + ": cannot open world file");
  std::stringstream ss;
  ss << in.rdbuf();
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? std::string() : path.substr(0, slash);
  return parseWorld(ss.str(), path, world, dir);
}

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
