// People of the simulator: standing at waypoints (waits), a different population per session
// (sessions), collisions with people counted apart from static ones, and the loader's errors.
// Expected values are worked out by hand in the comments.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "sim_test_util.h"

namespace splam_mm {
namespace core {
namespace sim {
namespace {

using test::exactConfig;
using test::initOrDie;
using test::wallWorld;
using test::worldYaml;

void expectAt(const Person& p, double t, double x, double y, double yaw) {
  double h = 123.0;
  const Eigen::Vector2d q = World::personPosition(p, t, &h);
  EXPECT_NEAR(q.x(), x, 1e-9) << "t = " << t;
  EXPECT_NEAR(q.y(), y, 1e-9) << "t = " << t;
  EXPECT_NEAR(std::abs(normalizeAngle(h - yaw)), 0.0, 1e-9) << "t = " << t;
}

// (0, 0) <-> (4, 0) at 1 m/s, standing 2 s at (0, 0) and 3 s at (4, 0): period 8 m / 1 m/s + 5 s =
// 13 s. With phase 0: walks east during [0, 4), stands at (4, 0) during [4, 7) facing east (the leg
// just walked), walks west during [7, 11), stands at (0, 0) during [11, 13) facing west.
Person shuttle(double phase) {
  Person p;
  p.waypoints = {Eigen::Vector2d(0, 0), Eigen::Vector2d(4, 0)};
  p.speed = 1.0;
  p.waits = {2.0, 3.0};
  p.phase = phase;
  return p;
}

TEST(PersonWaits, PositionsThroughTheLoop) {
  const Person p = shuttle(0.0);
  expectAt(p, 0.0, 0, 0, 0);
  expectAt(p, 1.0, 1, 0, 0);
  expectAt(p, 3.5, 3.5, 0, 0);
  expectAt(p, 4.5, 4, 0, 0);     // standing at (4, 0)
  expectAt(p, 6.9, 4, 0, 0);     // still standing
  expectAt(p, 8.0, 3, 0, M_PI);  // 1 s into the walk back
  expectAt(p, 10.5, 0.5, 0, M_PI);
  expectAt(p, 12.0, 0, 0, M_PI);  // standing at (0, 0), facing the way it came
  expectAt(p, 14.0, 1, 0, 0);     // next loop: 13 + 1
  expectAt(p, 3 * 13.0 + 5.5, 4, 0, 0);     // third loop, standing at (4, 0)
  expectAt(p, 100 * 13.0 + 9.0, 2, 0, M_PI);  // 100 loops later, halfway back
  expectAt(p, -5.0, 0, 0, 0);                 // t < 0 counts as 0
}

TEST(PersonWaits, PhaseIsMetresWalkedFromTheFirstWaypoint) {
  // phase 2: at (2, 0) walking east at t = 0; reaches (4, 0) at t = 2 and stands until t = 5.
  expectAt(shuttle(2.0), 0.0, 2, 0, 0);
  expectAt(shuttle(2.0), 3.0, 4, 0, 0);
  expectAt(shuttle(2.0), 6.0, 3, 0, M_PI);
  // phase 4 (at the waypoint (4, 0)): its wait is over, the person walks west from t = 0.
  expectAt(shuttle(4.0), 1.0, 3, 0, M_PI);
  // phase 6: (2, 0) walking west; at (0, 0) from t = 2 to t = 4, then east again.
  expectAt(shuttle(6.0), 0.0, 2, 0, M_PI);
  expectAt(shuttle(6.0), 2.5, 0, 0, M_PI);
  expectAt(shuttle(6.0), 5.0, 1, 0, 0);
  // phase 10 = 10 mod 8 = 2.
  expectAt(shuttle(10.0), 3.0, 4, 0, 0);
}

TEST(PersonWaits, SingleWaypointStandsStill) {
  Person p;
  p.waypoints = {Eigen::Vector2d(1, 2)};
  p.waits = {5.0};
  expectAt(p, 0.0, 1, 2, 0);
  expectAt(p, 1234.5, 1, 2, 0);
}

TEST(PersonWaits, LoadedFromTheWorldFile) {
  World w;
  const Status s = parseWorld(worldYaml("people:\n"
                                        "  - {name: a, speed: 1.0, waypoints: [[0, 0], [4, 0]], waits: [2, 3],\n"
                                        "     sessions: [0, 2, 5]}\n"
                                        "  - {name: b, speed: 1.0, waypoints: [[0, 1], [4, 1]]}\n"),
                              "ok.yaml", &w);
  ASSERT_TRUE(s.ok()) << s.toString();
  ASSERT_EQ(w.people.size(), 2u);
  ASSERT_EQ(w.people[0].waits.size(), 2u);
  EXPECT_EQ(w.people[0].waits[1], 3.0);
  expectAt(w.people[0], 5.0, 4, 0, 0);  // as the shuttle above
  EXPECT_TRUE(w.people[0].inSession(2));
  EXPECT_FALSE(w.people[0].inSession(1));
  EXPECT_FALSE(w.people[0].inSession(6));
  EXPECT_TRUE(w.people[1].waits.empty());
  EXPECT_TRUE(w.people[1].inSession(0));  // no `sessions`: every session
  EXPECT_TRUE(w.people[1].inSession(999));
}

// Room [-5, 5]^2, a wall at x = 3 (y -4..4). Person A stands in front of the robot at (1.5, 0) in
// sessions 0 and 2, B behind it at (-2, 0) in session 1, C at (0, -3) in every session (each walks
// a 4 m north-south leg at 1 m/s, phase 2 m: at its leg's middle at t = 0; time does not advance).
std::string populationWorld() {
  return wallWorld(3.0,
                   "people:\n"
                   "  - {name: A, speed: 1.0, phase: 2, waypoints: [[1.5, -2], [1.5, 2]], sessions: [0, 2]}\n"
                   "  - {name: B, speed: 1.0, phase: 2, waypoints: [[-2, -2], [-2, 2]], sessions: [1]}\n"
                   "  - {name: C, speed: 1.0, phase: 2, waypoints: [[-2, -3], [2, -3]]}\n");
}

TEST(PersonSessions, OnlyThePeopleOfTheSessionAreInTheScene) {
  Simulator sim;
  initOrDie(&sim, populationWorld(), exactConfig());
  const Eigen::Vector2d o(0, 0), east(1, 0), west(-1, 0), south(0, -1);
  const double h = 0.4, r = 0.25;  // laser height, people's radius
  // Expected per session: ranges east / west / south and the clearance at the origin.
  struct Expect {
    double east, west, south, clearance;
  };
  const Expect expect[4] = {
      {1.5 - r, 5.0, 3.0 - r, 1.5 - r},  // 0: A and C
      {3.0, 2.0 - r, 3.0 - r, 2.0 - r},  // 1: B and C (east: the wall at x = 3)
      {1.5 - r, 5.0, 3.0 - r, 1.5 - r},  // 2: A and C
      {3.0, 5.0, 3.0 - r, 3.0 - r},      // 3: C alone (the wall at 3 is as far as C's surface, 2.75)
  };
  for (int session = 0; session < 4; ++session) {
    ASSERT_EQ(sim.session(), session);
    const Expect& e = expect[session];
    const Scene& scene = sim.scene();
    EXPECT_NEAR(scene.rangeAtHeight(o, east, h, 20.0), e.east, 1e-9) << "session " << session;
    EXPECT_NEAR(scene.rangeAtHeight(o, west, h, 20.0), e.west, 1e-9) << "session " << session;
    EXPECT_NEAR(scene.rangeAtHeight(o, south, h, 20.0), e.south, 1e-9) << "session " << session;
    EXPECT_NEAR(scene.clearance(o, 0.8), e.clearance, 1e-9) << "session " << session;
    EXPECT_NEAR(scene.clearance(o, 0.8, false), 3.0, 1e-9) << "session " << session;
    // The laser at (0.15, 0) straight ahead (beam 341, as in test_sensors): A's surface or the wall.
    LaserScanData scan;
    sim.scan(&scan);
    EXPECT_NEAR(scan.ranges[341], e.east - 0.15, 1e-6) << "session " << session;
    sim.resetOdometry();  // the next session's people at once
  }
}

TEST(PersonSessions, ResumeContinuesAsARunThatNeverStopped) {
  // Run A never stops: 3 s with two new sessions on the way (session 2: A and C). Run B is a fresh
  // simulator resumed at t = 3 s, session 2. At t = 3 A (phase 2: at (1.5, 0) walking north at
  // t = 0) has reached (1.5, 2) at t = 2 and walked 1 m back: (1.5, 1). From the origin the ray
  // through its centre meets it at |(1.5, 1)| - r = sqrt(3.25) - 0.25; due east is clear to the
  // wall (3 m); due west is clear (B, of session 1 only, is gone): 5 m.
  Simulator a, b;
  initOrDie(&a, populationWorld(), exactConfig());
  initOrDie(&b, populationWorld(), exactConfig());
  for (int k = 0; k < 100; ++k) a.step();
  a.resetOdometry();
  for (int k = 0; k < 100; ++k) a.step();
  a.resetOdometry();
  for (int k = 0; k < 100; ++k) a.step();
  ASSERT_NEAR(a.time(), 3.0, 1e-12);
  // Refused (inside the wall at x = 3): nothing changes.
  EXPECT_FALSE(b.resume(3.0, 2, Pose2D(3.0, 0.0, 0.0)).ok());
  EXPECT_EQ(b.session(), 0);
  EXPECT_EQ(b.tick(), 0u);
  EXPECT_EQ(b.exposure(), 1.0);
  EXPECT_FALSE(b.resume(-1.0, 2, Pose2D()).ok());
  EXPECT_FALSE(b.resume(3.0, -1, Pose2D()).ok());
  ASSERT_TRUE(b.resume(3.0, 2, a.groundTruth()).ok());
  EXPECT_EQ(b.session(), 2);
  EXPECT_EQ(b.tick(), 300u);
  EXPECT_EQ(b.exposure(), a.exposure());  // the same exposure sequence
  EXPECT_NE(b.exposure(), 1.0);
  EXPECT_EQ(b.odometry().x, 0.0);
  const double h = 0.4, r = 0.25;
  const Eigen::Vector2d o(0, 0), to_a = Eigen::Vector2d(1.5, 1.0).normalized();
  for (const Simulator* sim : {&a, &b}) {
    EXPECT_NEAR(sim->scene().rangeAtHeight(o, to_a, h, 20.0), std::sqrt(3.25) - r, 1e-9);
    EXPECT_NEAR(sim->scene().rangeAtHeight(o, Eigen::Vector2d(1, 0), h, 20.0), 3.0, 1e-9);
    EXPECT_NEAR(sim->scene().rangeAtHeight(o, Eigen::Vector2d(-1, 0), h, 20.0), 5.0, 1e-9);
  }
  // And they go on alike: one more second, a new session (3: C alone).
  for (Simulator* sim : {&a, &b}) {
    for (int k = 0; k < 100; ++k) sim->step();
    sim->resetOdometry();
  }
  EXPECT_EQ(b.session(), 3);
  EXPECT_EQ(b.exposure(), a.exposure());
  EXPECT_NEAR(b.scene().rangeAtHeight(o, Eigen::Vector2d(1, 0), h, 20.0), 3.0, 1e-9);
}

TEST(PersonCollisions, PersonAndWallCountedApart) {
  // A stands at (1.5, 0) from t = 6 s (walks to (1.5, 3) and back, then waits 3600 s) and exists
  // in session 0 only; the wall at x = 3. The robot waits 6 s, then drives east.
  Simulator sim;
  initOrDie(&sim,
            wallWorld(3.0, "people:\n  - {name: A, speed: 1.0, waypoints: [[1.5, 0], [1.5, 3]], waits: [3600, 0],\n"
                           "     sessions: [0]}\n"),
            exactConfig());
  for (int k = 0; k < 600; ++k) sim.step();
  const Eigen::Vector2d a = World::personPosition(sim.world().people[0], sim.time());
  ASSERT_NEAR((a - Eigen::Vector2d(1.5, 0)).norm(), 0.0, 1e-9);
  auto drive = [&](int steps) {
    for (int k = 0; k < steps; ++k) {
      if (k % 10 == 0) {
        ASSERT_TRUE(sim.setCommand(0.6, 0.0).ok());
      }
      sim.step();
    }
  };
  drive(600);
  // Stopped by A: its surface at x = 1.25, the footprint radius 0.3 -> x just below 0.95.
  EXPECT_EQ(sim.personCollisions(), 1);
  EXPECT_EQ(sim.staticCollisions(), 0);
  EXPECT_EQ(sim.collisions(), 1);
  EXPECT_LT(sim.groundTruth().x, 0.95 + 1e-9);
  EXPECT_GT(sim.groundTruth().x, 0.95 - 0.02);
  // Session 1: A is gone, the robot goes on to the wall (x just below 3 - 0.3 = 2.7).
  sim.resetOdometry();
  drive(800);
  EXPECT_EQ(sim.personCollisions(), 1);
  EXPECT_EQ(sim.staticCollisions(), 1);
  EXPECT_EQ(sim.collisions(), 2);
  EXPECT_LT(sim.groundTruth().x, 2.7 + 1e-9);
  EXPECT_GT(sim.groundTruth().x, 2.7 - 0.02);
}

TEST(PersonCollisions, StandingPersonBuiltInCode) {
  // A single-waypoint person (stands still) at (1.5, 0) in front of the robot: a person collision.
  World w;
  const Status s = parseWorld(wallWorld(3.0), "w.yaml", &w);
  ASSERT_TRUE(s.ok()) << s.toString();
  Person p;
  p.name = "still";
  p.waypoints = {Eigen::Vector2d(1.5, 0)};
  w.people.push_back(p);
  Simulator sim;
  ASSERT_TRUE(sim.init(w, exactConfig()).ok());
  for (int k = 0; k < 600; ++k) {
    if (k % 10 == 0) {
      ASSERT_TRUE(sim.setCommand(0.6, 0.0).ok());
    }
    sim.step();
  }
  EXPECT_EQ(sim.personCollisions(), 1);
  EXPECT_EQ(sim.staticCollisions(), 0);
  EXPECT_GT(sim.groundTruth().x, 0.95 - 0.02);
  EXPECT_LT(sim.groundTruth().x, 0.95 + 1e-9);
}

void expectError(const std::string& people, const std::string& field, const std::string& what) {
  World w;
  const std::string text = worldYaml("people:\n" + people);
  const Status s = parseWorld(text, "bad.yaml", &w);
  ASSERT_FALSE(s.ok()) << "accepted:\n" << text;
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("bad.yaml:14:"), std::string::npos) << s.message();  // the person's line
  EXPECT_NE(s.message().find(field), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(what), std::string::npos) << s.message();
}

TEST(PersonLoader, BadWaits) {
  const std::string p = "  - {speed: 1.0, waypoints: [[0, 0], [1, 0]], ";
  expectError(p + "waits: [1]}\n", "people[0].waits", "1 values for 2 waypoints");
  expectError(p + "waits: [1, 2, 3]}\n", "people[0].waits", "3 values for 2 waypoints");
  expectError(p + "waits: 5}\n", "people[0].waits", "must be a list");
  expectError(p + "waits: {a: 1}}\n", "people[0].waits", "must be a list");
  expectError(p + "waits: [1, soon]}\n", "people[0].waits[1]", "not a finite number");
  expectError(p + "waits: [1, [2]]}\n", "people[0].waits[1]", "not a finite number");
  expectError(p + "waits: [.nan, 0]}\n", "people[0].waits[0]", "not a finite number");
  expectError(p + "waits: [-1, 0]}\n", "people[0].waits[0]", "out of range");
  expectError(p + "waits: [0, 3601]}\n", "people[0].waits[1]", "out of range");
  World w;
  EXPECT_TRUE(parseWorld(worldYaml("people:\n" + p + "waits: [0, 3600]}\n"), "ok.yaml", &w).ok());
}

TEST(PersonLoader, BadSessions) {
  const std::string p = "  - {speed: 1.0, waypoints: [[0, 0], [1, 0]], ";
  expectError(p + "sessions: [0, 3, 0]}\n", "people[0].sessions[2]", "duplicate");
  expectError(p + "sessions: [1.5]}\n", "people[0].sessions[0]", "not an integer");
  expectError(p + "sessions: [two]}\n", "people[0].sessions[0]", "not an integer");
  expectError(p + "sessions: [-1]}\n", "people[0].sessions[0]", "out of range");
  expectError(p + "sessions: [1000]}\n", "people[0].sessions[0]", "out of range");
  expectError(p + "sessions: 3}\n", "people[0].sessions", "must be a list");
  World w;
  EXPECT_TRUE(parseWorld(worldYaml("people:\n" + p + "sessions: [999, 0]}\n"), "ok.yaml", &w).ok());
}

TEST(PersonLoader, ValidateWorldChecksWaitsAndSessionsBuiltInCode) {
  World w;
  ASSERT_TRUE(parseWorld(wallWorld(3.0), "w.yaml", &w).ok());
  Person p;
  p.name = "p";
  p.waypoints = {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0)};
  w.people = {p};
  EXPECT_TRUE(validateWorld(w).ok());
  w.people[0].waits = {1.0};
  Status s = validateWorld(w);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("p.waits"), std::string::npos) << s.message();
  w.people[0].waits = {1.0, NAN};
  EXPECT_FALSE(validateWorld(w).ok());
  w.people[0].waits = {1.0, 2.0};
  EXPECT_TRUE(validateWorld(w).ok());
  w.people[0].sessions = {1, 1};
  s = validateWorld(w);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("p.sessions"), std::string::npos) << s.message();
  w.people[0].sessions = {1000};
  EXPECT_FALSE(validateWorld(w).ok());
}

}  // namespace
}  // namespace sim
}  // namespace core
}  // namespace splam_mm
