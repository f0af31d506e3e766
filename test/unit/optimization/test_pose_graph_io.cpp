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
