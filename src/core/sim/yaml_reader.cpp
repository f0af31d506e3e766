#include "sim/yaml_reader.h"

#include <cmath>

namespace splam_mm {
namespace core {
namespace sim {
namespace {

std::string join(const std::string& field, const std::string& key) {
  if (field.empty()) return key;
  return field + "." + key;
}

bool finite(const YAML::Node& n, double* out) {
  if (!n.IsScalar()) return false;
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v) || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

// [x, y] (m) within +-1000 m.
bool parsePoint(const YAML::Node& n, Eigen::Vector2d* out) {
  double x = 0.0, y = 0.0;
  if (!n.IsSequence() || n.size() != 2 || !finite(n[0], &x) || !finite(n[1], &y)) return false;
  if (std::abs(x) > 1000.0 || std::abs(y) > 1000.0) return false;
  *out = Eigen::Vector2d(x, y);
  return true;
}

// [x_m, y_m, theta_deg] within +-1000 m.
bool parsePose(const YAML::Node& n, Pose2D* out) {
  double v[3];
  if (!n.IsSequence() || n.size() != 3 || !finite(n[0], &v[0]) || !finite(n[1], &v[1]) ||
      !finite(n[2], &v[2]))
    return false;
  if (std::abs(v[0]) > 1000.0 || std::abs(v[1]) > 1000.0) return false;
  *out = Pose2D(v[0], v[1], v[2] * M_PI / 180.0);
  return true;
}

}  // namespace

int YamlReader::line(const YAML::Node& n) const {
  if (!n.IsDefined()) return 0;
  const YAML::Mark m = n.Mark();
  return m.line < 0 ? 0 : m.line + 1;
}

Status YamlReader::errorAtLine(int l, const std::string& field, const std::string& what) const {
  std::string where = source_;
  if (l > 0) where += ":" + std::to_string(l);
  return Status(StatusCode::kInvalidArgument, where + ": " + field + ": " + what);
}

Status YamlReader::error(const YAML::Node& n, const std::string& field,
                         const std::string& what) const {
  return errorAtLine(line(n), field, what);
}

bool YamlReader::scalarDouble(const YAML::Node& n, double* out) const { return finite(n, out); }

Status YamlReader::number(const YAML::Node& map, const char* key, const std::string& field,
                          double* out, bool required, double lo, double hi) const {
  const YAML::Node n = map[key];
  const std::string f = join(field, key);
  if (!n) return required ? error(map, f, "missing field") : Status::Ok();
  double v = 0.0;
  if (!scalarDouble(n, &v)) return error(n, f, "not a finite number");
  if (v < lo || v > hi)
    return error(n, f, "out of range (" + std::to_string(lo) + " .. " + std::to_string(hi) + ")");
  *out = v;
  return Status::Ok();
}

Status YamlReader::integer(const YAML::Node& map, const char* key, const std::string& field,
                           int* out, bool required, int lo, int hi) const {
  double v = *out;
  Status s = number(map, key, field, &v, required, lo, hi);
  if (!s.ok()) return s;
  if (v != std::floor(v)) return error(map[key], join(field, key), "not an integer");
  *out = static_cast<int>(v);
  return Status::Ok();
}

Status YamlReader::boolean(const YAML::Node& map, const char* key, const std::string& field,
                           bool* out, bool required) const {
  const YAML::Node n = map[key];
  const std::string f = join(field, key);
  if (!n) return required ? error(map, f, "missing field") : Status::Ok();
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) return error(n, f, "not a boolean");
  *out = v;
  return Status::Ok();
}

Status YamlReader::string(const YAML::Node& map, const char* key, const std::string& field,
                          std::string* out, bool required) const {
  const YAML::Node n = map[key];
  const std::string f = join(field, key);
  if (!n) return required ? error(map, f, "missing field") : Status::Ok();
  if (!n.IsScalar() || n.Scalar().empty()) return error(n, f, "not a non-empty string");
  *out = n.Scalar();
  return Status::Ok();
}

Status YamlReader::point(const YAML::Node& map, const char* key, const std::string& field,
                         Eigen::Vector2d* out, bool required) const {
  const YAML::Node n = map[key];
  const std::string f = join(field, key);
  if (!n) return required ? error(map, f, "missing field") : Status::Ok();
  double x = 0.0, y = 0.0;
  if (!n.IsSequence() || n.size() != 2 || !scalarDouble(n[0], &x) || !scalarDouble(n[1], &y))
    return error(n, f, "not a point [x, y] of finite numbers");
  if (std::abs(x) > 1000.0 || std::abs(y) > 1000.0) return error(n, f, "out of range (|x|, |y| <= 1000 m)");
  *out = Eigen::Vector2d(x, y);
  return Status::Ok();
}

Status YamlReader::pointList(const YAML::Node& map, const char* key, const std::string& field,
                             std::vector<Eigen::Vector2d>* out, size_t min_points) const {
  const YAML::Node n = map[key];
  const std::string f = join(field, key);
  if (!n) return error(map, f, "missing field");
  if (!n.IsSequence() || n.size() < min_points)
    return error(n, f, "must be a list of at least " + std::to_string(min_points) + " points");
  out->clear();
  for (size_t i = 0; i < n.size(); ++i) {
    Eigen::Vector2d p;
    if (!parsePoint(n[i], &p))
      return error(n[i], f + "[" + std::to_string(i) + "]",
                   "not a point [x, y] of finite numbers within +-1000 m");
    out->push_back(p);
  }
  return Status::Ok();
}

Status YamlReader::pose(const YAML::Node& map, const std::string& key, const std::string& field,
                        Pose2D* out, bool required) const {
  const YAML::Node n = map[key];
  const std::string f = join(field, key);
  if (!n) return required ? error(map, f, "missing field") : Status::Ok();
  if (!parsePose(n, out)) return error(n, f, "not a pose [x_m, y_m, theta_deg] within +-1000 m");
  return Status::Ok();
}

Status YamlReader::poseList(const YAML::Node& map, const std::string& key, const std::string& field,
                            std::vector<Pose2D>* out) const {
  const YAML::Node n = map[key];
  const std::string f = join(field, key);
  if (!n || !n.IsSequence() || n.size() == 0)
    return error(n ? n : map, f, "must be a non-empty list of poses [x_m, y_m, theta_deg]");
  out->clear();
  for (size_t i = 0; i < n.size(); ++i) {
    Pose2D p;
    if (!parsePose(n[i], &p))
      return error(n[i], f + "[" + std::to_string(i) + "]", "not a pose [x_m, y_m, theta_deg]");
    out->push_back(p);
  }
  return Status::Ok();
}

Status YamlReader::color(const YAML::Node& map, const char* key, const std::string& field,
                         std::array<int, 3>* out, bool required) const {
  const YAML::Node n = map[key];
  const std::string f = join(field, key);
  if (!n) return required ? error(map, f, "missing field") : Status::Ok();
  if (!n.IsSequence() || n.size() != 3) return error(n, f, "not a colour [r, g, b]");
  for (int i = 0; i < 3; ++i) {
    double v = 0.0;
    if (!scalarDouble(n[i], &v) || v < 0.0 || v > 255.0)
      return error(n, f, "colour components must be numbers in 0..255");
    (*out)[i] = static_cast<int>(v);
  }
  return Status::Ok();
}

Status YamlReader::numberList(const YAML::Node& map, const char* key, const std::string& field,
                              std::vector<double>* out, double lo, double hi) const {
  const YAML::Node n = map[key];
  const std::string f = join(field, key);
  if (!n) return Status::Ok();
  if (!n.IsSequence()) return error(n, f, "must be a list of numbers [v, ...]");
  const std::string range = " (" + std::to_string(lo) + " .. " + std::to_string(hi) + ")";
  std::vector<double> values;
  for (size_t i = 0; i < n.size(); ++i) {
    double v = 0.0;
    const std::string fi = f + "[" + std::to_string(i) + "]";
    if (!scalarDouble(n[i], &v)) return error(n[i], fi, "not a finite number");
    if (v < lo || v > hi) return error(n[i], fi, "out of range" + range);
    values.push_back(v);
  }
  *out = values;
  return Status::Ok();
}

Status YamlReader::integerSet(const YAML::Node& map, const char* key, const std::string& field,
                              std::vector<int>* out, int lo, int hi) const {
  const YAML::Node n = map[key];
  const std::string f = join(field, key);
  if (!n) return Status::Ok();
  if (!n.IsSequence()) return error(n, f, "must be a list of integers [i, ...]");
  std::vector<int> values;
  for (size_t i = 0; i < n.size(); ++i) {
    double v = 0.0;
    const std::string fi = f + "[" + std::to_string(i) + "]";
    if (!scalarDouble(n[i], &v) || v != std::floor(v)) return error(n[i], fi, "not an integer");
    if (v < lo || v > hi)
      return error(n[i], fi, "out of range (" + std::to_string(lo) + " .. " + std::to_string(hi) + ")");
    for (int u : values) {
      if (u == static_cast<int>(v)) return error(n[i], fi, "duplicate value " + std::to_string(u));
    }
    values.push_back(static_cast<int>(v));
  }
  *out = values;
  return Status::Ok();
}

Status YamlReader::schedule(const YAML::Node& map, const char* key, const std::string& field,
                            std::vector<std::pair<double, bool>>* out) const {
  const YAML::Node n = map[key];
  const std::string f = join(field, key);
  if (!n) return Status::Ok();
  if (!n.IsSequence()) return error(n, f, "must be a list of [time_s, open]");
  double last = -1.0;
  for (size_t i = 0; i < n.size(); ++i) {
    const YAML::Node e = n[i];
    double t = 0.0;
    bool open = false;
    if (!e.IsSequence() || e.size() != 2 || !scalarDouble(e[0], &t) || !e[1].IsScalar() ||
        !YAML::convert<bool>::decode(e[1], open))
      return error(e, f + "[" + std::to_string(i) + "]", "not an event [time_s, open]");
    if (t < 0.0 || t <= last) return error(e, f + "[" + std::to_string(i) + "]", "times must be >= 0 and increasing");
    last = t;
    out->emplace_back(t, open);
  }
  return Status::Ok();
}

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
