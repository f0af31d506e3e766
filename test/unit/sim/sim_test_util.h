// Helpers of the simulator tests: small worlds written as YAML text.
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "splam_mm/core/sim/simulator.h"
#include "splam_mm/core/sim/world_loader.h"

namespace splam_mm {
namespace core {
namespace sim {
namespace test {

/** Header + textures of a world; `body` adds walls/doors/obstacles/people/routes. */
inline std::string worldYaml(const std::string& body) {
  return R"(world:
  name: test
  ceiling_height: 2.6
  floor_texture: floor
  ceiling_texture: ceiling
  wall_texture: white
textures:
  white: {type: plain, color: [240, 240, 240]}
  floor: {type: plain, color: [100, 100, 100]}
  ceiling: {type: plain, color: [250, 250, 250]}
  poster: {type: poster, seed: 7, size: [1.2, 0.9], pixels_per_metre: 300}
  wood: {type: wood, color: [150, 100, 60]}
)" + body;
}

/** A square room [-5, 5]^2 plus a wall at x = wall_x across it. */
inline std::string wallWorld(double wall_x, const std::string& extra = "") {
  const std::string x = std::to_string(wall_x);
  return worldYaml("walls:\n"
                   "  - {polyline: [[-5, -5], [5, -5], [5, 5], [-5, 5], [-5, -5]]}\n"
                   "  - {from: [" + x + ", -4], to: [" + x + ", 4], texture: white,\n"
                   "     posters: [{texture: poster, at: 3.0, bottom: 0.6, width: 2.0, height: 1.5}]}\n" +
                   extra + "start_pose: [0, 0, 0]\n");
}

/** Noise-free sensors (exact geometry checks). */
inline SimulatorConfig exactConfig() {
  SimulatorConfig c;
  c.laser.noise_std = 0.0;
  c.camera.depth_noise_a = c.camera.depth_noise_b = 0.0;
  c.camera.rgb_noise = 0.0;
  return c;
}

/** Noise-free sensors with a level camera (pitch 0): one vertical plane per image column. */
inline SimulatorConfig levelConfig() {
  SimulatorConfig c = exactConfig();
  c.camera.pitch = 0.0;
  return c;
}

inline void initOrDie(Simulator* sim, const std::string& yaml, const SimulatorConfig& config) {
  World w;
  const Status s = parseWorld(yaml, "test.yaml", &w);
  ASSERT_TRUE(s.ok()) << s.toString();
  const Status i = sim->init(w, config);
  ASSERT_TRUE(i.ok()) << i.toString();
}

}  // namespace test
}  // namespace sim
}  // namespace core
}  // namespace splam_mm
