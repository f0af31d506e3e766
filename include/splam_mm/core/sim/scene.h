// Scene: the world's geometry at one instant as ray-castable primitives (thin vertical segments for
// walls and doors, oriented boxes and cylinders for obstacles and people). Shared by the camera
// renderer, the laser and the robot's collision test. Frame: world, metres.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/sim/texture.h"
#include "splam_mm/core/sim/world.h"

namespace splam_mm {
namespace core {
namespace sim {

/** A poster on a wall, in the wall's texture coordinates (u along, v up; metres). */
struct ScenePoster {
  double u0 = 0, u1 = 0, v0 = 0, v1 = 0;
  int texture = -1;
  double scale_u = 1.0, scale_v = 1.0;  // texture metres per wall metre
};

/** One crossing of a ray with a primitive, at ray parameters z_in <= z_out. With a direction
 *  whose forward component is 1 (a camera column), z is the depth along the optical axis. */
struct RayHit {
  double z_in = 0.0, z_out = 0.0;
  float bottom = 0.f, top = 0.f;  // vertical extent (m above the floor)
  int texture = -1;
  double u = 0.0;                 // horizontal texture coordinate at entry (m)
  float shade = 1.f;              // lighting of the side that was hit
  bool solid = false;             // box/cylinder: the top cap can be seen between z_in and z_out
  int poster_begin = 0, poster_end = 0;  // posters of a wall: [begin, end) in posters()
  const void* primitive = nullptr;       // identity of the primitive that was hit
};

class Scene {
 public:
  /** Static part from the world (walls, lintels, obstacles); textures must outlive the scene. */
  Status build(const World& world, TextureLibrary* textures);
  /** Dynamic part at time t (s): door panels (door_open[i] for world.doors[i]; missing entries
   *  follow the schedule) and the people of `session` (Person::inSession; the others are not in
   *  the scene at all: not drawn, not ranged, no clearance). */
  void update(double t, const std::vector<bool>& door_open, int session = 0);

  /** Every crossing of the ray o + z * d with 0 < z <= max_z, sorted by z_in. */
  void castRay(const Eigen::Vector2d& o, const Eigen::Vector2d& d, double max_z,
               std::vector<RayHit>* hits) const;
  /** Distance along the unit direction d to the first surface that spans `height`, or +inf. */
  double rangeAtHeight(const Eigen::Vector2d& o, const Eigen::Vector2d& d, double height,
                       double max_range) const;
  /** Distance from p to the nearest primitive whose bottom is below max_height (m; negative
   *  inside a solid). People are included when with_people. */
  double clearance(const Eigen::Vector2d& p, double max_height, bool with_people = true) const;

  const std::vector<ScenePoster>& posters() const { return posters_; }
  int floorTexture() const { return floor_texture_; }
  int ceilingTexture() const { return ceiling_texture_; }
  double ceilingHeight() const { return ceiling_height_; }
  const TextureLibrary& textures() const { return *textures_; }

  struct Segment {
    Eigen::Vector2d a, e;  // start and (end - start)
    double length = 0.0;
    float bottom = 0.f, top = 0.f, shade = 1.f;
    int texture = -1, poster_begin = 0, poster_end = 0;
  };
  struct Box {
    Eigen::Vector2d c;
    double cos_yaw = 1.0, sin_yaw = 0.0, hx = 0.0, hy = 0.0;
    float top = 0.f;
    int texture = -1;
  };
  struct Cylinder {
    Eigen::Vector2d c;
    double r = 0.0, yaw = 0.0;
    float bottom = 0.f, top = 0.f;
    int texture = -1;
    bool person = false;
  };
  /** The primitives that a fan of rays may hit (candidates()), nearest first; valid until the next
   *  update(). */
  struct Candidates {
    enum Kind { kSegment, kBox, kCylinder };
    struct Item {
      Kind kind = kSegment;
      const void* primitive = nullptr;
      double min_distance = 0.0;  // from the fan's origin to the primitive's bounding circle (m)
    };
    std::vector<Item> items;
  };
  /** Primitives whose bounding circle meets the wedge of directions between d0 and d1 (less than
   *  180 deg apart) from o within max_distance (m), sorted by min_distance. */
  void candidates(const Eigen::Vector2d& o, const Eigen::Vector2d& d0, const Eigen::Vector2d& d1,
                  double max_distance, Candidates* out) const;
  /** The crossing of the ray o + z * d (0 < z <= max_z) with one candidate, if any; true if hit. */
  bool castRay(const Eigen::Vector2d& o, const Eigen::Vector2d& d, double max_z, const Candidates::Item& c,
               RayHit* hit) const;
  /** Every primitive, sorted by the distance from o to its bounding circle (min_distance). */
  void allPrimitives(const Eigen::Vector2d& o, Candidates* out) const;
  /** A vertical prism that contains candidate c: its footprint's corners (2 for a wall or door, 4
   *  for a box or the square around a cylinder) and its height range (m); returns the corner count. */
  int bounds(const Candidates::Item& c, Eigen::Vector2d corners[4], double* bottom, double* top) const;

 private:
  const World* world_ = nullptr;
  TextureLibrary* textures_ = nullptr;
  std::vector<Segment> static_segments_, dynamic_segments_;
  std::vector<Box> boxes_;
  std::vector<Cylinder> static_cylinders_, people_;
  std::vector<int> door_textures_, person_textures_;
  std::vector<ScenePoster> posters_;
  int floor_texture_ = -1, ceiling_texture_ = -1;
  double ceiling_height_ = 2.6;
  template <class Keep>
  void gather(const Eigen::Vector2d& o, const Keep& keep, Candidates* out) const;
};

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
