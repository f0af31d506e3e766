// YamlReader: typed field access on yaml-cpp nodes with messages "file:line: field: what".
// Private to the core (yaml-cpp stays out of the public headers).
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/geometry/pose2d.h"

namespace splam_mm {
namespace core {
namespace sim {

class YamlReader {
 public:
  explicit YamlReader(std::string source) : source_(std::move(source)) {}

  /** 1-based line of a node (0 when unknown). */
  int line(const YAML::Node& n) const;
  Status error(const YAML::Node& n, const std::string& field, const std::string& what) const;
  Status errorAtLine(int line, const std::string& field, const std::string& what) const;

  // Each reads map[key]; a missing optional key leaves *out unchanged. `field` is the path of the
  // enclosing map, e.g. "walls[3]".
  Status number(const YAML::Node& map, const char* key, const std::string& field, double* out,
                bool required, double lo, double hi) const;
  Status integer(const YAML::Node& map, const char* key, const std::string& field, int* out,
                 bool required, int lo, int hi) const;
  Status boolean(const YAML::Node& map, const char* key, const std::string& field, bool* out,
                 bool required) const;
  Status string(const YAML::Node& map, const char* key, const std::string& field, std::string* out,
                bool required) const;
  /** [x, y] in metres, |x|, |y| <= 1000. */
  Status point(const YAML::Node& map, const char* key, const std::string& field,
               Eigen::Vector2d* out, bool required) const;
  /** [[x, y], ...] with at least min_points entries. */
  Status pointList(const YAML::Node& map, const char* key, const std::string& field,
                   std::vector<Eigen::Vector2d>* out, size_t min_points) const;
  /** [x, y, theta_deg] -> Pose2D (theta in rad). */
  Status pose(const YAML::Node& map, const std::string& key, const std::string& field, Pose2D* out,
              bool required) const;
  Status poseList(const YAML::Node& map, const std::string& key, const std::string& field,
                  std::vector<Pose2D>* out) const;
  /** [r, g, b] each 0..255. */
  Status color(const YAML::Node& map, const char* key, const std::string& field,
               std::array<int, 3>* out, bool required) const;
  /** [v, ...] of finite numbers each in [lo, hi]; a missing key leaves *out unchanged. */
  Status numberList(const YAML::Node& map, const char* key, const std::string& field,
                    std::vector<double>* out, double lo, double hi) const;
  /** [i, ...] of integers each in [lo, hi], no duplicates; a missing key leaves *out unchanged. */
  Status integerSet(const YAML::Node& map, const char* key, const std::string& field,
                    std::vector<int>* out, int lo, int hi) const;
  /** [[time_s, open_bool], ...] in increasing time. */
  Status schedule(const YAML::Node& map, const char* key, const std::string& field,
                  std::vector<std::pair<double, bool>>* out) const;

 private:
  bool scalarDouble(const YAML::Node& n, double* out) const;
  std::string source_;
};

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
