// World: the 2.5D office world of the built-in simulator (DESIGN.md §6). Plain data, loaded from a
// YAML file by world_loader.h. Frame: the world frame ("world"), x/y on the floor, z up, metres.
// Everything is a vertical extrusion of a 2D shape between a bottom and a top height, so a level
// camera can be rendered exactly by casting one horizontal ray per image column.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "splam_mm/core/geometry/pose2d.h"

namespace splam_mm {
namespace core {
namespace sim {

/** How a texture is made. Procedural kinds are generated from `seed`; kPhoto reads `file`. */
enum class TextureKind { kPlain, kNoise, kBricks, kTiles, kPoster, kWood, kChecker, kPhoto };

struct TextureSpec {
  std::string name;
  TextureKind kind = TextureKind::kPlain;
  std::array<int, 3> color = {{200, 200, 200}};    // base colour, RGB 0..255
  std::array<int, 3> color2 = {{120, 120, 120}};   // second colour (mortar, grid lines, stripes)
  double amplitude = 12.0;                         // kNoise: std of the per-texel noise (levels)
  double width = 1.0, height = 1.0;                // physical size of one tile (m)
  int seed = 0;                                    // procedural kinds
  std::string file;                                // kPhoto: image file
  std::string fallback;                            // kPhoto: texture used when `file` is unreadable
  double pixels_per_metre = 200.0;                 // resolution of the generated image
};

/** A texture placed on a wall: lower-left corner at `at` metres along the wall from its start. */
struct Poster {
  std::string texture;
  double at = 0.0;      // m along the wall from `from`
  double bottom = 1.0;  // m above the floor
  double width = 0.0, height = 0.0;  // m; 0 = the texture's own size
};

struct Wall {
  Eigen::Vector2d from = Eigen::Vector2d::Zero(), to = Eigen::Vector2d::Zero();  // m, world frame
  double bottom = 0.0;  // m (lintels above doors have bottom > 0)
  double top = 2.6;     // m
  std::string texture;
  std::vector<Poster> posters;
  int line = 0;         // line of the world file (for messages)
  int chain = -1;       // index of the polyline it came from (-1: a single wall)
};

/** A door panel: closed it spans hinge -> end; open it is turned by open_angle about the hinge. */
struct Door {
  std::string name;
  Eigen::Vector2d hinge = Eigen::Vector2d::Zero(), end = Eigen::Vector2d::Zero();  // m
  double height = 2.0;          // m
  double open_angle = 1.5708;   // rad, counter-clockwise seen from above
  std::string texture;
  bool initially_open = true;
  /** (time s, open) events in increasing time; repeated every `period` s when period > 0. */
  std::vector<std::pair<double, bool>> schedule;
  double period = 0.0;
  int line = 0;
};

/** Low obstacle (chair base, pallet): a box or, when radius > 0, a cylinder; usually below the
 *  laser plane so that only the depth camera sees it. */
struct Obstacle {
  std::string name;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // m
  double size_x = 0.5, size_y = 0.5, yaw = 0.0;      // box: m, m, rad
  double radius = 0.0;                               // cylinder when > 0 (m)
  double height = 0.2;                               // m
  std::string texture;
  int line = 0;
};

/** A person: a cylinder walking a closed loop of waypoints at constant speed, standing waits[j] s at
 *  waypoint j each time it arrives there (people do not avoid the robot; the robot stops on contact).
 *  One loop, in time: walk leg 0 (waypoint 0 -> 1), stand at waypoint 1, walk leg 1, ..., walk the
 *  last leg (back to waypoint 0), stand at waypoint 0; period = loop length / speed + sum(waits).
 *  A person with a single waypoint stands there. */
struct Person {
  static constexpr double kMaxWait = 3600.0;  // s, the longest wait at a waypoint
  static constexpr int kMaxSession = 999;     // the highest session index in `sessions`
  std::string name;
  std::vector<Eigen::Vector2d> waypoints;  // m, the loop closes back to the first
  double speed = 1.0;                      // m/s, 0.5..1.4
  double radius = 0.25, height = 1.7;      // m
  /** m walked along the loop from waypoint 0 at t = 0 (taken modulo the loop length); the person is
   *  then walking on from there: at a waypoint, it has just finished standing there. */
  double phase = 0.0;
  /** s standing at each waypoint after arriving at it (empty: all 0; else one per waypoint). */
  std::vector<double> waits;
  /** Simulator sessions (0-based, Simulator::session()) in which the person exists; empty: all. */
  std::vector<int> sessions;
  std::array<int, 3> shirt = {{40, 90, 170}};
  int line = 0;

  /** True if the person is in the scene during `session`. */
  bool inSession(int session) const;
};

struct World {
  std::string name;
  std::string source;  // file it was loaded from
  double ceiling_height = 2.6;  // m
  std::string floor_texture, ceiling_texture;
  /** Defaults of walls; also the lintel above every door (door height .. wall_height). */
  std::string wall_texture;
  double wall_height = 2.6;  // m
  std::map<std::string, TextureSpec> textures;
  std::vector<Wall> walls;
  std::vector<Door> doors;
  std::vector<Obstacle> obstacles;
  std::vector<Person> people;
  /** Named scripted routes: poses (x m, y m, theta rad) to drive through. */
  std::map<std::string, std::vector<Pose2D>> routes;
  Pose2D start_pose;
  Eigen::Vector2d min_corner = Eigen::Vector2d::Zero(), max_corner = Eigen::Vector2d::Zero();

  /** Door state at time t from its schedule (overrides are applied by the Simulator). */
  static bool scheduledOpen(const Door& door, double t);
  /** Position of a person at time t (s; t < 0 counts as 0) (m, world frame); heading in *yaw if
   *  non-null (rad: the direction of the leg being walked; while standing at a waypoint, of the leg
   *  just walked to it). Analytic: depends on t only. */
  static Eigen::Vector2d personPosition(const Person& person, double t, double* yaw = nullptr);
  /** Door panel end point given its state. */
  static Eigen::Vector2d doorEnd(const Door& door, bool open);
  int findDoor(const std::string& name) const;  // index or -1
};

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
