// docs/ros_api.md cannot drift from the Config structs: every parameter that the bridge's readers
// (and the Slam nodelet's 3D outputs) read is documented under its nodelet, with the default that
// the code leaves when the parameter is unset. The values come from the code itself, through
// bridge::setParamObserver, on this test node's private namespace, where nothing is set (run by
// test/docs/ros_api.test: a node handle needs a master). The names of the parameters read
// directly by the nodelets (nh.param), the topics and the services are checked by
// test/docs/ros_api_doc_test.py.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <ros/ros.h>

#include "splam_mm/bridge/params.h"
#include "splam_mm/bridge/planning_params.h"
#include "splam_mm/bridge/sim_conversions.h"
#include "../../src/nodelets/slam_map_outputs.h"

namespace splam_mm {
namespace bridge {
namespace {

using Section = std::map<std::string, std::string>;  // parameter name (without ~) -> default cell

std::string docPath() { return std::string(SPLAM_SOURCE_DIR) + "/docs/ros_api.md"; }

/** The parameter tables of docs/ros_api.md: `## splam_mm/<Nodelet>` sections, rows
 *  "| `~name` | type | default | unit | meaning |". */
std::map<std::string, Section> readDoc(const std::string& path) {
  std::map<std::string, Section> doc;
  std::ifstream in(path);
  std::string line, nodelet;
  const std::regex heading("^## splam_mm/(\\w+)");
  const std::regex row("^\\|\\s*`~([^`]+)`\\s*\\|[^|]*\\|([^|]*)\\|");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, heading)) {
      nodelet = m[1];
    } else if (line.rfind("## ", 0) == 0) {
      nodelet.clear();
    } else if (!nodelet.empty() && std::regex_search(line, m, row)) {
      std::string cell = m[2];
      cell = std::regex_replace(cell, std::regex("^\\s+|\\s+$"), "");
      if (cell.size() >= 2 && cell.front() == '`' && cell.back() == '`') cell = cell.substr(1, cell.size() - 2);
      if (cell == "\"\"") cell.clear();
      doc[nodelet][m[1]] = cell;
    }
  }
  return doc;
}

bool sameValue(const std::string& doc, const std::string& code) {
  if (doc == code) return true;
  char* end_doc = nullptr;
  char* end_code = nullptr;
  const double a = std::strtod(doc.c_str(), &end_doc), b = std::strtod(code.c_str(), &end_code);
  if (doc.empty() || code.empty() || *end_doc != '\0' || *end_code != '\0') return false;
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
}

struct Reading {
  std::string nodelet, name, value;
};

/** Every parameter the readers read, with the value left when nothing is set. */
std::vector<Reading> readDefaults() {
  std::vector<Reading> out;
  std::string nodelet;
  setParamObserver([&](const std::string& name, const std::string& value) { out.push_back({nodelet, name, value}); });
  ros::NodeHandle pnh("~");
  const RosParamSource src(pnh);
  nodelet = "Slam";
  SlamNodeletParams slam;
  readSlamNodeletParams(src, &slam);
  core::EngineConfig engine;
  engine.use_vision = false;  // as SlamNodelet::onInit: ~subscribe_rgbd's default
  engine.use_laser = true;    // ~subscribe_scan's default
  EXPECT_TRUE(readEngineConfig(src, &engine).ok());
  std::mutex mutex;
  std::unique_ptr<core::Engine> none;
  nodelets::SlamMapOutputs maps("map", &mutex, &none);
  EXPECT_TRUE(maps.readParams(pnh).ok());
  nodelet = "TopologicalPlanner";
  core::TopologicalPlannerConfig planner;
  core::PathFollowerConfig follower;
  EXPECT_TRUE(readTopologicalConfig(src, &planner, &follower).ok());
  TopologicalPlannerNodeletParams tpp;
  readTopologicalNodeletParams(src, &tpp);
  nodelet = "MetricPlanner";
  core::MetricControllerConfig controller;
  core::LocalCostmapConfig local;
  EXPECT_TRUE(readMetricConfig(src, &controller, &local).ok());
  MetricPlannerNodeletParams mpp;
  readMetricNodeletParams(src, &mpp);
  nodelet = "ObstacleDetection";
  core::GroundSegmentationConfig ground;
  EXPECT_TRUE(readGroundSegmentationConfig(src, &ground).ok());
  ObstacleDetectionNodeletParams obstacles;
  readObstacleDetectionNodeletParams(src, &obstacles);
  nodelet = "Patrol";
  PatrolNodeletParams patrol;
  readPatrolNodeletParams(src, &patrol);
  nodelet = "Simulator";
  core::sim::SimulatorConfig sim;
  EXPECT_TRUE(readSimulatorConfig(pnh, &sim).ok());
  core::sim::RouteConfig route;
  EXPECT_TRUE(readRouteConfig(pnh, &route).ok());
  setParamObserver(ParamObserver());
  return out;
}

TEST(RosApiDoc, EveryReaderParameterIsDocumentedWithTheConfigDefault) {
  const std::map<std::string, Section> doc = readDoc(docPath());
  ASSERT_FALSE(doc.empty()) << "no `## splam_mm/<Nodelet>` section with parameters in " << docPath();
  const std::vector<Reading> readings = readDefaults();
  ASSERT_GT(readings.size(), 100u) << "the observer saw too few parameter reads";
  size_t checked = 0;
  for (const Reading& r : readings) {
    const auto section = doc.find(r.nodelet);
    const bool documented = section != doc.end() && section->second.count(r.name);
    EXPECT_TRUE(documented) << "docs/ros_api.md: `~" << r.name << "` (default " << r.value
                            << ") is read by splam_mm/" << r.nodelet << " but not in its parameter table";
    if (!documented) continue;
    const std::string& written = section->second.at(r.name);
    EXPECT_TRUE(sameValue(written, r.value)) << "docs/ros_api.md: splam_mm/" << r.nodelet << " `~" << r.name
                                             << "` default is `" << written << "`, the code's is `" << r.value << "`";
    ++checked;
  }
  std::cout << "checked " << checked << " defaults of " << readings.size() << " parameter reads" << std::endl;
}

// Not a doc check, but it needs a master too: a parameter of the wrong type is named, never
// silently replaced by its default (nh.param alone returns the default).
TEST(RosParamSource, WrongTypesAreNamedAndRangesRefused) {
  ros::NodeHandle pnh("~wrong_types");
  pnh.setParam("memory/stm_size", 2.5);          // an int parameter given a number
  pnh.setParam("memory/time_limit", std::string("abc"));
  pnh.setParam("memory/max_retrieved", 3);       // right type: read
  pnh.setParam("proximity/radius", 5);           // an int where a double is read: accepted as 5.0
  const RosParamSource src(pnh);
  core::EngineConfig c;
  EXPECT_TRUE(readEngineConfig(src, &c).ok());  // the values it could read are valid
  EXPECT_EQ(c.memory.stm_size, core::MemoryConfig().stm_size);  // kept, and reported below
  EXPECT_EQ(c.memory.max_retrieved, 3);
  EXPECT_DOUBLE_EQ(c.proximity.radius, 5.0);
  const std::string e = src.status().message();
  EXPECT_EQ(src.status().code(), core::StatusCode::kInvalidArgument);
  EXPECT_NE(e.find("~memory/stm_size has the wrong type (expected an int)"), std::string::npos) << e;
  EXPECT_NE(e.find("~memory/time_limit has the wrong type (expected a number)"), std::string::npos) << e;
  EXPECT_EQ(e.find("max_retrieved"), std::string::npos) << e;
  EXPECT_EQ(e.find("proximity/radius"), std::string::npos) << e;

  SlamNodeletParams p;
  EXPECT_TRUE(validate(p).ok());
  p.tf_rate = -5.0;
  EXPECT_NE(validate(p).message().find("~tf_rate"), std::string::npos);
  p = SlamNodeletParams();
  p.tf_tolerance = std::nan("");
  EXPECT_NE(validate(p).message().find("~tf_tolerance"), std::string::npos);
  pnh.setParam("memory/time_limit", std::nan(""));
  core::EngineConfig nan_config;
  EXPECT_FALSE(readEngineConfig(RosParamSource(pnh), &nan_config).ok());  // validate(): T finite >= 0
}

TEST(RosApiDoc, ValuesCompareAsNumbersOrText) {  // the comparison the check above relies on
  EXPECT_TRUE(sameValue("0.3", "0.3000000000"));
  EXPECT_TRUE(sameValue("20", "20"));
  EXPECT_TRUE(sameValue("toro", "toro"));
  EXPECT_TRUE(sameValue("", ""));
  EXPECT_FALSE(sameValue("0.3", "0.31"));
  EXPECT_FALSE(sameValue("true", "false"));
  EXPECT_FALSE(sameValue("1", "true"));
  EXPECT_FALSE(sameValue("", "0"));
}

}  // namespace
}  // namespace bridge
}  // namespace splam_mm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "ros_api_defaults");
  return RUN_ALL_TESTS();
}
