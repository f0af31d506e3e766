// World file loading: the default worlds load; bad files give errors naming file, line and field.
#include <string>

#include <gtest/gtest.h>

#include "sim_test_util.h"

namespace splam_mm {
namespace core {
namespace sim {
namespace {

using test::worldYaml;

std::string repoPath(const std::string& rel) {
  std::string f = __FILE__;  // .../test/unit/sim/test_world_loader.cpp
  return f.substr(0, f.rfind("/test/unit/sim/")) + "/" + rel;
}

Status parse(const std::string& text) {
  World w;
  return parseWorld(text, "bad.yaml", &w);
}

void expectError(const std::string& text, const std::string& location, const std::string& field,
                 const std::string& what) {
  const Status s = parse(text);
  ASSERT_FALSE(s.ok()) << "accepted:\n" << text;
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find(location), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(field), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(what), std::string::npos) << s.message();
}

TEST(WorldLoader, DefaultOfficeWorldLoadsAndIsLargeEnough) {
  World w;
  const Status s = loadWorldFile(repoPath("config/worlds/office.yaml"), &w);
  ASSERT_TRUE(s.ok()) << s.toString();
  EXPECT_GE(w.max_corner.x() - w.min_corner.x(), 60.0);
  EXPECT_GE(w.max_corner.y() - w.min_corner.y(), 40.0);
  EXPECT_GE(w.doors.size(), 8u);
  EXPECT_GE(w.people.size(), 2u);
  EXPECT_GE(w.obstacles.size(), 4u);
  EXPECT_TRUE(w.routes.count("mapping"));
}

TEST(WorldLoader, ParsesFieldsAndPolylines) {
  World w;
  const std::string text = worldYaml(R"(walls:
  - {polyline: [[0, 0], [4, 0], [4, 3]], height: 2.0}
  - {from: [0, 1], to: [0, 2], bottom: 0.5, texture: wood}
doors:
  - {name: d1, hinge: [1, 0], end: [2, 0], texture: wood, open: false, open_angle: -90,
     schedule: [[10, true], [20, false]], period: 30}
people:
  - {name: bob, speed: 1.0, waypoints: [[0, 0], [3, 0]]}
routes:
  r: [[0, 0, 0], [1, 0, 90]]
start_pose: [1, 2, 180]
)");
  const Status s = parseWorld(text, "ok.yaml", &w);
  ASSERT_TRUE(s.ok()) << s.toString();
  ASSERT_EQ(w.walls.size(), 3u);
  EXPECT_DOUBLE_EQ(w.walls[1].to.y(), 3.0);
  EXPECT_DOUBLE_EQ(w.walls[1].top, 2.0);
  EXPECT_DOUBLE_EQ(w.walls[2].bottom, 0.5);
  EXPECT_EQ(w.walls[2].texture, "wood");
  EXPECT_EQ(w.walls[0].texture, "white");  // the world default
  ASSERT_EQ(w.doors.size(), 1u);
  EXPECT_NEAR(w.doors[0].open_angle, -M_PI / 2, 1e-12);
  EXPECT_FALSE(World::scheduledOpen(w.doors[0], 5.0));
  EXPECT_TRUE(World::scheduledOpen(w.doors[0], 15.0));
  EXPECT_FALSE(World::scheduledOpen(w.doors[0], 25.0));
  EXPECT_TRUE(World::scheduledOpen(w.doors[0], 45.0));  // period 30: 45 -> 15
  EXPECT_NEAR(w.routes.at("r")[1].theta, M_PI / 2, 1e-12);
  EXPECT_NEAR(std::abs(w.start_pose.theta), M_PI, 1e-12);
  // A person walking a 6 m loop at 1 m/s is back at the start after 6 s and at the far end at 3 s.
  EXPECT_NEAR((World::personPosition(w.people[0], 3.0) - Eigen::Vector2d(3, 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((World::personPosition(w.people[0], 7.5) - Eigen::Vector2d(1.5, 0)).norm(), 0.0, 1e-9);
}

TEST(WorldLoader, MissingFieldNamesLineAndField) {
  expectError(worldYaml("walls:\n  - {from: [0, 0]}\n"), "bad.yaml:14", "walls[0].to", "missing field");
  expectError(worldYaml("people:\n  - {speed: 1.0}\n"), "bad.yaml:14", "people[0].waypoints", "missing field");
  expectError("textures: {}\n", "bad.yaml", "world", "missing field");
}

TEST(WorldLoader, ZeroLengthWall) {
  expectError(worldYaml("walls:\n  - {from: [0, 0], to: [4, 0]}\n  - {from: [1, 1], to: [1, 1]}\n"),
              "bad.yaml:15", "walls", "zero-length");
}

TEST(WorldLoader, SelfIntersectingPolyline) {
  expectError(worldYaml("walls:\n  - {polyline: [[0, 0], [4, 0], [4, 4], [2, -1]]}\n"), "bad.yaml:14",
              "polyline", "self-intersecting");
  // A closed square is not self-intersecting.
  EXPECT_TRUE(parse(worldYaml("walls:\n  - {polyline: [[0, 0], [4, 0], [4, 4], [0, 4], [0, 0]]}\n")).ok());
}

TEST(WorldLoader, UnknownTextures) {
  expectError(worldYaml("walls:\n  - {from: [0, 0], to: [4, 0], texture: marble}\n"), "bad.yaml:14",
              "walls", "unknown texture 'marble'");
  expectError(worldYaml("obstacles:\n  - {center: [1, 1], height: 0.2, texture: nope}\n"), "bad.yaml:14",
              "texture", "unknown texture 'nope'");
  std::string t = worldYaml("");
  t.replace(t.find("type: wood"), 10, "type: velvet");
  expectError(t, "bad.yaml:12", "textures.wood.type", "unknown texture type 'velvet'");
}

TEST(WorldLoader, OutOfRangeValues) {
  expectError(worldYaml("people:\n  - {speed: 2.0, waypoints: [[0, 0], [1, 0]]}\n"), "bad.yaml:14",
              "people[0].speed", "out of range");
  expectError(worldYaml("walls:\n  - {from: [0, 0], to: [4, 0], height: -1}\n"), "bad.yaml:14",
              "walls[0].height", "out of range");
  expectError(worldYaml("walls:\n  - {from: [0, 0], to: [4000, 0]}\n"), "bad.yaml:14", "walls[0].to",
              "1000 m");
  expectError(worldYaml("walls:\n  - {from: [0, .nan], to: [4, 0]}\n"), "bad.yaml:14", "walls[0].from",
              "finite");
  expectError(worldYaml("doors:\n  - {name: d, hinge: [0, 0], end: [1, 0], texture: wood,\n"
                        "     schedule: [[10, true], [5, false]]}\n"),
              "bad.yaml:15", "doors[0].schedule[1]", "increasing");
}

// Issue 17 item 5: a value of the wrong type for a numeric (or boolean) field is refused naming
// file:line:field, never read as 0 or a default.
TEST(WorldLoader, WrongTypesForNumericFieldsAreRefused) {
  expectError(worldYaml("walls:\n  - {from: [0, 0], to: [4, 0], height: abc}\n"), "bad.yaml:14",
              "walls[0].height", "not a finite number");
  expectError(worldYaml("people:\n  - {speed: fast, waypoints: [[0, 0], [1, 0]]}\n"), "bad.yaml:14",
              "people[0].speed", "not a finite number");
  expectError(worldYaml("obstacles:\n  - {center: [1, 1], height: [0.2, 0.3]}\n"), "bad.yaml:14",
              "obstacles[0].height", "not a finite number");
  expectError(worldYaml("walls:\n  - {from: [0, zero], to: [4, 0]}\n"), "bad.yaml:14", "walls[0].from",
              "finite numbers");
  expectError(worldYaml("people:\n  - {speed: 1.0, waypoints: [[0, 0], [1, 0]], waits: [1, x]}\n"),
              "bad.yaml:14", "people[0].waits[1]", "not a finite number");
  expectError(worldYaml("doors:\n  - {name: d, hinge: [0, 0], end: [1, 0], texture: wood,\n"
                        "     schedule: [[ten, true]]}\n"),
              "bad.yaml:15", "doors[0].schedule[0]", "not an event");
  expectError(worldYaml("doors:\n  - {name: d, hinge: [0, 0], end: [1, 0], texture: wood,\n"
                        "     schedule: [[10, maybe]]}\n"),
              "bad.yaml:15", "doors[0].schedule[0]", "not an event");
  std::string t = worldYaml("");
  t.replace(t.find("ceiling_height: 2.6"), 19, "ceiling_height: tall");
  expectError(t, "bad.yaml:3", "world.ceiling_height", "not a finite number");
  t = worldYaml("");
  t.replace(t.find("seed: 7"), 7, "seed: 7.5");
  expectError(t, "bad.yaml:11", "seed", "not an integer");
  t = worldYaml("");
  t.replace(t.find("seed: 7"), 7, "seed: seven");
  expectError(t, "bad.yaml:11", "seed", "not a finite number");
  t = worldYaml("");
  t.replace(t.find("[100, 100, 100]"), 15, "[grey, 100, 100]");
  expectError(t, "bad.yaml:9", "textures.floor", "0..255");
}

// A directory given as the world file read as an empty text ("not a YAML map").
TEST(WorldLoader, ADirectoryIsAnErrorNamingThePath) {
  World w;
  const std::string dir = ::testing::TempDir();
  const Status s = loadWorldFile(dir, &w);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "world file '" + dir + "' is a directory, not a file");
}

TEST(WorldLoader, SyntaxErrorAndMissingFile) {
  const Status s = parse(worldYaml("walls:\n  - {from: [0, 0], to: [4, 0]\n"));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("bad.yaml:"), std::string::npos) << s.message();
  World w;
  const Status m = loadWorldFile("/nonexistent/world.yaml", &w);
  EXPECT_EQ(m.code(), StatusCode::kNotFound);
  EXPECT_NE(m.message().find("/nonexistent/world.yaml"), std::string::npos);
}

TEST(WorldLoader, PhotoFallsBackWhenUnreadable) {
  std::string t = worldYaml("walls:\n  - {from: [0, 0], to: [4, 0],\n"
                            "     posters: [{texture: photo, at: 1}]}\n");
  t.insert(t.find("walls:"), "  photo: {type: photo, file: /nonexistent.jpg, size: [1, 0.7], fallback: poster}\n");
  // Inserted before "walls:", i.e. as the last entry of the textures map.
  World w;
  ASSERT_TRUE(parseWorld(t, "p.yaml", &w).ok());
  TextureLibrary lib;
  std::vector<std::string> warnings;
  ASSERT_TRUE(lib.build(w, &warnings).ok());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("/nonexistent.jpg"), std::string::npos);
  EXPECT_NEAR(lib.get(lib.id("photo")).width_m, 1.0, 1e-12);
  // Without a fallback the library refuses.
  w.textures["photo"].fallback.clear();
  EXPECT_EQ(lib.build(w, &warnings).code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace sim
}  // namespace core
}  // namespace splam_mm
