#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "splam_mm/core/optimization/pose_graph_io.h"

using namespace splam_mm::core;

namespace {
std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST(PoseGraphIo, ReadsG2o) {
  const std::string p = writeTemp("a.g2o",
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0.1\nVERTEX_SE2 5 2 1 0.2\nFIX 0\n"
      "EDGE_SE2 0 1 1 0 0.1 10 1 2 20 3 30\nEDGE_SE2 1 5 1 1 0.1 1 0 0 1 0 1\n");
  PoseGraph2D g;
  GraphReadInfo info;
  ASSERT_TRUE(readPoseGraph(p, GraphFormat::kAuto, &g, &info).ok());
  EXPECT_EQ(info.format, GraphFormat::kG2o);
  ASSERT_EQ(g.poses.size(), 3u);
  ASSERT_EQ(g.links.size(), 2u);
  EXPECT_EQ(g.links[0].type, LinkType::kNeighbor);
  EXPECT_EQ(g.links[1].type, LinkType::kLoopClosure);
  Eigen::Matrix3d expected;
  expected << 10, 1, 2, 1, 20, 3, 2, 3, 30;
  EXPECT_TRUE(g.links[0].information.isApprox(expected));
  EXPECT_NEAR(g.poses[5].theta, 0.2, 1e-12);
}

TEST(PoseGraphIo, ToroInformationOrder) {
  // EDGE2 ... inf_ff inf_fs inf_ss inf_rr inf_fr inf_sr
  const std::string p = writeTemp("a.graph", "VERTEX2 0 0 0 0\nVERTEX2 1 1 0 0\nEDGE2 0 1 1 0 0 10 1 20 30 2 3\n");
  PoseGraph2D g;
  GraphReadInfo info;
  ASSERT_TRUE(readPoseGraph(p, GraphFormat::kAuto, &g, &info).ok());
  EXPECT_EQ(info.format, GraphFormat::kToro);
  Eigen::Matrix3d expected;
  expected << 10, 1, 2, 1, 20, 3, 2, 3, 30;
  EXPECT_TRUE(g.links[0].information.isApprox(expected)) << g.links[0].information;
}

TEST(PoseGraphIo, IsamSquareRootInformationAndChainedPoses) {
  // No vertices: poses chained from the edges, id 0 at the origin. sqrt info R = diag(10, 10, 20)
  // -> information diag(100, 100, 400).
  const std::string p = writeTemp("a.isam",
      "EDGE2 0 1 1 0 1.5707963267948966 10 0 0 10 0 20\nEDGE2 1 2 2 0 0 10 0 0 10 0 20\n"
      "EDGE2 2 0 0 3 0 10 0 0 10 0 20\n");
  PoseGraph2D g;
  GraphReadInfo info;
  ASSERT_TRUE(readPoseGraph(p, GraphFormat::kAuto, &g, &info).ok());
  EXPECT_EQ(info.format, GraphFormat::kIsam);
  EXPECT_TRUE(info.chained);
  EXPECT_TRUE(g.links[0].information.isApprox(Eigen::Vector3d(100, 100, 400).asDiagonal().toDenseMatrix()));
  // 0 at the origin, 1 at (1, 0) facing +y, 2 two metres further along +y.
  EXPECT_NEAR(g.poses[1].x, 1.0, 1e-12);
  EXPECT_NEAR(g.poses[2].x, 1.0, 1e-12);
  EXPECT_NEAR(g.poses[2].y, 2.0, 1e-12);
  EXPECT_NEAR(g.poses[2].theta, M_PI / 2, 1e-12);
}

TEST(PoseGraphIo, ErrorsNameTheLine) {
  PoseGraph2D g;
  Status st = readPoseGraph(writeTemp("b1.g2o", "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 x\n"), GraphFormat::kAuto, &g);
  EXPECT_EQ(st.code(), StatusCode::kCorrupt);
  EXPECT_NE(st.message().find(":2:"), std::string::npos) << st.message();
  st = readPoseGraph(writeTemp("b2.g2o", "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 7 1 0 0 1 0 0 1 0 1\n"),
                     GraphFormat::kAuto, &g);
  EXPECT_NE(st.message().find(":3: edge to unknown vertex 7"), std::string::npos) << st.message();
  st = readPoseGraph(writeTemp("b3.g2o", "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 -1 0 1\n"),
                     GraphFormat::kAuto, &g);
  EXPECT_NE(st.message().find("positive definite"), std::string::npos) << st.message();
  st = readPoseGraph(writeTemp("b4.g2o", "VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 nan 1 0 0 1 0 1\n"),
                     GraphFormat::kAuto, &g);
  EXPECT_FALSE(st.ok());
  st = readPoseGraph(writeTemp("b5.g2o", "VERTEX_SE2 0 0 0 0\nVERTEX_SE3:QUAT 1 0 0 0 0 0 0 1\n"), GraphFormat::kG2o, &g);
  EXPECT_NE(st.message().find(":2: unsupported record"), std::string::npos) << st.message();
  EXPECT_EQ(readPoseGraph("/nonexistent.g2o", GraphFormat::kAuto, &g).code(), StatusCode::kNotFound);
}

TEST(PoseGraphIo, WriteThenReadRoundTrips) {
  PoseGraph2D g;
  g.poses[0] = Pose2D(0.1, 0.2, 0.3);
  g.poses[3] = Pose2D(1.0 / 3.0, -2.0, -3.0);
  Eigen::Matrix3d info;
  info << 10, 1, 2, 1, 20, 3, 2, 3, 30;
  g.links.emplace_back(0, 3, LinkType::kLoopClosure, Pose2D(1, 2, 0.5), info);
  const std::string p = ::testing::TempDir() + "rt.g2o";
  ASSERT_TRUE(writeG2o(p, g).ok());
  PoseGraph2D h;
  ASSERT_TRUE(readPoseGraph(p, GraphFormat::kAuto, &h).ok());
  EXPECT_EQ(h.poses[3].x, g.poses[3].x);
  EXPECT_EQ(h.poses[3].theta, g.poses[3].theta);
  EXPECT_TRUE(h.links[0].information.isApprox(info));
  std::remove(p.c_str());
}

// Issue 17 item 5: an id that does not fit NodeId (int64) used to be clamped to INT64_MAX by
// strtoll; negative and non-integer ids were refused without saying why.
TEST(PoseGraphIo, IdsThatDoNotFitAreRefusedNamingTheLine) {
  PoseGraph2D g;
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"VERTEX_SE2 0 0 0 0\nVERTEX_SE2 9223372036854775808 1 0 0\n", ":2: VERTEX_SE2: expected id x y theta: "
                                                                     "vertex id '9223372036854775808' does not fit"},
      {"VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 99999999999999999999 1 0 0 1 0 0 1 0 1\n",
       ":3: EDGE_SE2: expected two vertex ids: vertex id '99999999999999999999' does not fit"},
      {"VERTEX_SE2 -3 0 0 0\n", ":1: VERTEX_SE2: expected id x y theta: vertex id '-3' is negative"},
      {"VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1.5 1 0 0 1 0 0 1 0 1\n", ":2: EDGE_SE2: expected two vertex ids: vertex id '1.5' is not an integer"},
      {"EDGE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE2 -1 0 1 0 0 1 0 0 1 0 1\n", ":2: EDGE2: expected two vertex ids: vertex id '-1' is negative"},
  };
  for (const Case& c : cases) {
    const Status st = readPoseGraph(writeTemp("id.txt", c.text), GraphFormat::kAuto, &g);
    EXPECT_EQ(st.code(), StatusCode::kCorrupt) << c.text;
    EXPECT_NE(st.message().find(c.expected), std::string::npos) << st.message();
  }
  // The largest id that fits is kept exactly; consecutive ids at the top are neighbors (no overflow).
  const std::string p = writeTemp("idmax.g2o",
      "VERTEX_SE2 9223372036854775806 0 0 0\nVERTEX_SE2 9223372036854775807 1 0 0\n"
      "EDGE_SE2 9223372036854775807 9223372036854775806 -1 0 0 1 0 0 1 0 1\n");
  ASSERT_TRUE(readPoseGraph(p, GraphFormat::kAuto, &g).ok());
  ASSERT_EQ(g.links.size(), 1u);
  EXPECT_EQ(g.links[0].from, INT64_MAX);
  EXPECT_EQ(g.links[0].to, INT64_MAX - 1);
  EXPECT_EQ(g.links[0].type, LinkType::kNeighbor);
  EXPECT_EQ(g.poses.count(INT64_MAX), 1u);
}

// Issue 17 item 5: a 1e300 measurement used to load and end as "final chi2 inf" with exit 0.
// Bounds (pose_graph_io.h): |x|, |y| <= 1e6 m, |theta| <= 1e3 rad, |information entry| <= 1e15.
TEST(PoseGraphIo, AbsurdValuesAreRefusedNamingTheLine) {
  PoseGraph2D g;
  const std::string v = "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\n";
  struct Case {
    std::string text;
    const char* expected;
  };
  const Case cases[] = {
      {v + "EDGE_SE2 0 1 1e300 0 0 1 0 0 1 0 1\n", ":3: EDGE_SE2: measurement translation beyond 1000000 m"},
      {v + "EDGE_SE2 0 1 1 -1000001 0 1 0 0 1 0 1\n", ":3: EDGE_SE2: measurement translation beyond"},
      {v + "EDGE_SE2 0 1 1 0 1e4 1 0 0 1 0 1\n", ":3: EDGE_SE2: measurement angle beyond 1000 rad"},
      {v + "EDGE_SE2 0 1 1 0 0 1e300 0 0 1 0 1\n", ":3: EDGE_SE2: information entry beyond 1e15"},
      {v + "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 2e15\n", ":3: EDGE_SE2: information entry beyond 1e15"},
      {v + "EDGE_SE2 0 1 1 0 0 inf 0 0 1 0 1\n", ":3: EDGE_SE2: expected 3 measurement and 6 information values: value 'inf' is not finite"},
      {v + "EDGE_SE2 0 1 1 0 0 1 0 0 nan 0 1\n", ":3: EDGE_SE2: expected 3 measurement and 6 information values: value 'nan' is not finite"},
      {v + "EDGE_SE2 0 1 1 0 0 1 0 0 -1 0 1\n", ":3: EDGE_SE2: link information is not positive definite"},
      {"VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 2e6 0 0\n", ":2: VERTEX_SE2: expected id x y theta: pose translation beyond"},
      {"VERTEX_SE2 0 0 0 -1e300\n", ":1: VERTEX_SE2: expected id x y theta: pose angle beyond"},
      // iSAM square-root information 1e8 squares to 1e16.
      {"EDGE2 0 1 1 0 0 1e8 0 0 1 0 1\n", ":1: EDGE2: information entry beyond 1e15"},
      {"0 0 0 0\n1 1e7 0 0\n", ":2: expected: id x y theta: pose translation beyond"},
  };
  for (const Case& c : cases) {
    const Status st = readPoseGraph(writeTemp("abs.txt", c.text), GraphFormat::kAuto, &g);
    EXPECT_EQ(st.code(), StatusCode::kCorrupt) << c.text;
    EXPECT_NE(st.message().find(c.expected), std::string::npos) << st.message();
  }
  // On the bounds: accepted.
  ASSERT_TRUE(readPoseGraph(writeTemp("edge.g2o", "VERTEX_SE2 0 -1e6 1e6 -1e3\nVERTEX_SE2 1 1 0 1e3\n"
                                                   "EDGE_SE2 0 1 1e6 -1e6 1e3 1e15 0 0 1e15 0 1e15\n"),
                            GraphFormat::kAuto, &g).ok());
  EXPECT_EQ(g.links[0].information(2, 2), 1e15);
}

// The real benchmarks load as before: vertex and edge counts as counted with grep in
// ../shared/data/pose_graphs (manhattan_sesync has no vertices: poses chained from the edges).
TEST(PoseGraphIo, RealBenchmarksLoad) {
  const struct {
    const char* file;
    size_t poses, edges;
  } files[] = {{"city10000.g2o", 10000, 20687},          {"intel_g2o_943.g2o", 943, 1837},
               {"intel_sesync_1728.g2o", 1728, 2512},    {"manhattanOlson3500.g2o", 3500, 5598},
               {"manhattan_sesync_3500.g2o", 3500, 5453}, {"w10000_toro.graph", 10000, 64311},
               {"ring/originalDataset/ring.g2o", 434, 459}, {"ringCity/originalDataset/ringCity.g2o", 2361, 3261}};
  for (const auto& f : files) {
    PoseGraph2D g;
    const Status st = readPoseGraph(std::string(SPLAM_DATA_DIR) + "/pose_graphs/" + f.file, GraphFormat::kAuto, &g);
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_EQ(g.poses.size(), f.poses) << f.file;
    EXPECT_EQ(g.links.size(), f.edges) << f.file;
  }
}

TEST(PoseGraphIo, ADirectoryIsAnErrorNamingThePath) {
  PoseGraph2D g;
  const std::string dir = ::testing::TempDir();  // a directory that exists
  const Status st = readPoseGraph(dir, GraphFormat::kAuto, &g);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(st.message(), "pose graph '" + dir + "' is a directory, not a file");
}
