// config/*.yaml against the code: every value of each file a launch loads equals the default the
// nodelets' parameter readers start from (the Config structs' and *NodeletParams' in-class values),
// unless listed below as an intentional override, and every key of the file is read by one of
// the nodelets that load it. The files are read without a ROS master through the bridge's own
// readers (a ParamSource over the YAML tree), so the key -> field mapping is the adapters' one.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "splam_mm/bridge/param_source.h"
#include "splam_mm/bridge/params.h"
#include "splam_mm/bridge/planning_params.h"

namespace splam_mm {
namespace bridge {
namespace {

std::string configDir() { return std::string(SPLAM_SOURCE_DIR) + "/config/"; }

std::string text(bool v) { return v ? "true" : "false"; }
std::string text(int v) { return std::to_string(v); }
std::string text(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}
std::string text(const std::string& v) { return "'" + v + "'"; }
std::string text(const std::vector<std::string>& v) {
  std::string s = "[";
  for (const std::string& e : v) s += (s.size() > 1 ? ", " : "") + e;
  return s + "]";
}

template <typename T>
const char* typeName();
template <> const char* typeName<bool>() { return "bool"; }
template <> const char* typeName<int>() { return "int"; }
template <> const char* typeName<double>() { return "double"; }
template <> const char* typeName<std::string>() { return "string"; }
template <> const char* typeName<std::vector<std::string>>() { return "list of strings"; }

template <typename T>
bool same(const T& a, const T& b) { return a == b; }
// float fields go through a double: 0.3f vs 0.3 is the same value.
bool same(double a, double b) { return std::fabs(a - b) <= 1e-6 * std::max({1.0, std::fabs(a), std::fabs(b)}); }

/** One reader's look-up of a key: the default it started from and what the file gave. */
struct Lookup {
  std::string default_value;
  bool in_file = false;
  bool equal = true;
  bool error = false;      // the file's value is not of the parameter's type
  std::string file_value;  // or the conversion error
};

/** A YAML tree as a parameter source ("a/b/c" = nested maps), recording every look-up. */
class YamlSource : public ParamSource {
 public:
  explicit YamlSource(const YAML::Node& root) : root_(root) {}
  void read(const std::string& name, bool* value) const override { lookup(name, value); }
  void read(const std::string& name, int* value) const override { lookup(name, value); }
  void read(const std::string& name, double* value) const override { lookup(name, value); }
  void read(const std::string& name, std::string* value) const override { lookup(name, value); }
  void read(const std::string& name, std::vector<std::string>* value) const override { lookup(name, value); }
  const std::multimap<std::string, Lookup>& lookups() const { return lookups_; }

 private:
  YAML::Node find(const YAML::Node& node, const std::string& name) const {
    const size_t slash = name.find('/');
    if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node child = node[name.substr(0, slash)];
    if (!child || slash == std::string::npos) return child;
    return find(child, name.substr(slash + 1));
  }
  template <typename T>
  void lookup(const std::string& name, T* value) const {
    Lookup l;
    l.default_value = text(*value);
    const YAML::Node n = find(root_, name);
    if (n && !n.IsNull()) {
      l.in_file = true;
      try {
        const T v = n.as<T>();
        l.file_value = text(v);
        l.equal = same(v, *value);
        *value = v;
      } catch (const YAML::Exception& e) {
        l.equal = false;
        l.error = true;
        l.file_value = "not a " + std::string(typeName<T>()) + ": " + e.what();
      }
    }
    lookups_.emplace(name, l);
  }
  YAML::Node root_;
  mutable std::multimap<std::string, Lookup> lookups_;
};

void leafKeys(const YAML::Node& node, const std::string& prefix, std::set<std::string>* keys) {
  if (!node.IsMap()) {
    keys->insert(prefix);
    return;
  }
  for (const auto& kv : node) {
    leafKeys(kv.second, prefix.empty() ? kv.first.as<std::string>() : prefix + "/" + kv.first.as<std::string>(), keys);
  }
}

/** Keys whose value differs from the code's default on purpose, and why. */
using Overrides = std::map<std::string, std::string>;

/** Every problem of a file: a value that is not the readers' default (and not an override), an
 *  override that is the default after all, a key no reader looks up. Empty: consistent. */
std::vector<std::string> problems(const YAML::Node& root, const YamlSource& source, const Overrides& overrides) {
  std::vector<std::string> out;
  for (const auto& kv : source.lookups()) {
    const Lookup& l = kv.second;
    if (!l.in_file) continue;
    const bool overridden = overrides.count(kv.first) > 0;
    if (l.error) {
      out.push_back(kv.first + ": file value " + l.file_value);
    } else if (!l.equal && !overridden) {
      out.push_back(kv.first + ": file " + l.file_value + ", code default " + l.default_value);
    } else if (l.equal && overridden) {
      out.push_back(kv.first + ": listed as an override (" + overrides.at(kv.first) +
                    ") but equals the code default " + l.default_value);
    }
  }
  std::set<std::string> keys;
  leafKeys(root, "", &keys);
  for (const std::string& k : keys) {
    if (!source.lookups().count(k)) out.push_back(k + ": in the file, read by no nodelet that loads it");
  }
  return out;
}

/** Parameters a reader looks up that the file does not list (the file is the users' reference),
 *  except those in `absent` (set by launch args, with a reason there). */
std::vector<std::string> missing(const YamlSource& source, const std::set<std::string>& absent) {
  std::vector<std::string> out;
  for (const auto& kv : source.lookups()) {
    if (!kv.second.in_file && !absent.count(kv.first) && (out.empty() || out.back() != kv.first)) {
      out.push_back(kv.first);
    }
  }
  return out;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += "\n  " + l;
  return s;
}

/** What the Slam nodelet reads (slam_nodelet.cpp onInit, SlamMapOutputs::readParams). */
void readAsSlamNodelet(const YamlSource& source) {
  SlamNodeletParams p;
  readSlamNodeletParams(source, &p);
  core::EngineConfig engine;
  EXPECT_TRUE(readEngineConfig(source, &engine).ok());
  MapOutputParams maps;
  EXPECT_TRUE(readMapOutputParams(source, &maps).ok());
}

/** What the four nodelets that load config/planning.yaml read (splam_mm_nodelets.launch). */
void readAsPlanningNodelets(const YamlSource& source) {
  TopologicalPlannerNodeletParams tp;
  readTopologicalNodeletParams(source, &tp);
  core::TopologicalPlannerConfig planner;
  core::PathFollowerConfig follower;
  EXPECT_TRUE(readTopologicalConfig(source, &planner, &follower).ok());
  MetricPlannerNodeletParams mp;
  readMetricNodeletParams(source, &mp);
  core::MetricControllerConfig controller;
  core::LocalCostmapConfig local;
  EXPECT_TRUE(readMetricConfig(source, &controller, &local).ok());
  ObstacleDetectionNodeletParams op;
  readObstacleDetectionNodeletParams(source, &op);
  core::GroundSegmentationConfig ground;
  EXPECT_TRUE(readGroundSegmentationConfig(source, &ground).ok());
  PatrolNodeletParams pp;
  readPatrolNodeletParams(source, &pp);
}

TEST(ConfigYaml, SlamYamlIsTheSlamNodeletDefaults) {
  const YAML::Node root = YAML::LoadFile(configDir() + "slam.yaml");
  const YamlSource source(root);
  readAsSlamNodelet(source);
  EXPECT_GT(source.lookups().size(), 80u);  // the readers ran
  const std::vector<std::string> p = problems(root, source, Overrides{});
  EXPECT_TRUE(p.empty()) << "config/slam.yaml:" << joined(p);
  const std::vector<std::string> m = missing(source, {});
  EXPECT_TRUE(m.empty()) << "read by the Slam nodelet, missing from config/slam.yaml:" << joined(m);
}

TEST(ConfigYaml, PlanningYamlIsThePlanningNodeletsDefaults) {
  const YAML::Node root = YAML::LoadFile(configDir() + "planning.yaml");
  const YamlSource source(root);
  readAsPlanningNodelets(source);
  EXPECT_GT(source.lookups().size(), 60u);
  const std::vector<std::string> p = problems(root, source, Overrides{});
  EXPECT_TRUE(p.empty()) << "config/planning.yaml:" << joined(p);
  // The patrol's list and autostart come from the launch args `waypoints` and `autostart_patrol`
  // (they are commented in the file).
  const std::vector<std::string> m = missing(source, {"waypoints", "autostart"});
  EXPECT_TRUE(m.empty()) << "read by a planning nodelet, missing from config/planning.yaml:" << joined(m);
}

// The check itself: a drifted value, a wrong type, an unknown key and a stale override are caught.
TEST(ConfigYaml, ProblemsAreFound) {
  const YAML::Node root = YAML::Load(
      "map_frame: map\n"
      "tf_rate: 25.0\n"                      // drifted (default 20)
      "memory: {stm_size: 20.5, time_limit: 0.2}\n"  // stm_size is an int
      "icp: {iterations: 50, no_such_key: 1}\n"
      "odom_frame: odom\n");                 // listed as an override below, but the default
  const YamlSource source(root);
  readAsSlamNodelet(source);
  const std::vector<std::string> p = problems(root, source, Overrides{{"odom_frame", "test"}});
  ASSERT_EQ(p.size(), 4u) << joined(p);
  std::set<std::string> keys;
  for (const std::string& line : p) keys.insert(line.substr(0, line.find(':')));
  EXPECT_EQ(keys, (std::set<std::string>{"tf_rate", "memory/stm_size", "icp/no_such_key", "odom_frame"}));
  // An override listed with its reason is accepted.
  EXPECT_EQ(problems(root, source, Overrides{{"tf_rate", "test"}, {"memory/stm_size", "test"},
                                             {"odom_frame", "test"}}).size(), 3u);  // not the type error
  // Keys read but not in the file: base_frame is one, map_frame is not.
  const std::vector<std::string> m = missing(source, {});
  EXPECT_NE(std::find(m.begin(), m.end(), "base_frame"), m.end());
  EXPECT_EQ(std::find(m.begin(), m.end(), "map_frame"), m.end());
}

}  // namespace
}  // namespace bridge
}  // namespace splam_mm
