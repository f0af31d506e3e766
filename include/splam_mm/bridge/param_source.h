// Where the bridge's parameter readers get their values: the node's private parameters
// (RosParamSource) or, in the tests, a YAML file read without a ROS master (test/bridge/
// test_config_yaml.cpp checks config/*.yaml against the Config defaults through the same readers).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <ros/node_handle.h>

#include "splam_mm/core/common/status.h"

namespace splam_mm {
namespace bridge {

/** Reads `name` into *value when the parameter is set; the value already there is the default. */
class ParamSource {
 public:
  virtual ~ParamSource() = default;
  virtual void read(const std::string& name, bool* value) const = 0;
  virtual void read(const std::string& name, int* value) const = 0;
  virtual void read(const std::string& name, double* value) const = 0;
  virtual void read(const std::string& name, std::string* value) const = 0;
  virtual void read(const std::string& name, std::vector<std::string>* value) const = 0;
};

/** The parameters of a node handle (a nodelet's private one). A parameter that is set but of
 *  another type (a string for a number, 2.5 for an int, ...) keeps the default and is recorded:
 *  status() names each one, so that the nodelet refuses to start instead of silently running on
 *  the default (nh.param alone returns the default for a wrong type). */
class RosParamSource : public ParamSource {
 public:
  explicit RosParamSource(const ros::NodeHandle& nh) : nh_(nh) {}
  void read(const std::string& name, bool* value) const override { get(name, value, "a bool"); }
  void read(const std::string& name, int* value) const override { get(name, value, "an int"); }
  void read(const std::string& name, double* value) const override { get(name, value, "a number"); }
  void read(const std::string& name, std::string* value) const override { get(name, value, "a string"); }
  void read(const std::string& name, std::vector<std::string>* value) const override {
    get(name, value, "a list of strings");
  }
  /** Ok, or kInvalidArgument naming each parameter of a wrong type: "~a has the wrong type
   *  (expected a number); ~b ...". */
  core::Status status() const {
    if (errors_.empty()) return core::Status::Ok();
    std::string out;
    for (const std::string& e : errors_) out += (out.empty() ? "" : "; ") + e;
    return core::Status(core::StatusCode::kInvalidArgument, out);
  }

 private:
  // roscpp converts on its own (2.5 to an int parameter becomes 3): the stored type is checked first.
  static bool typeFits(const XmlRpc::XmlRpcValue& v, const bool*) { return v.getType() == XmlRpc::XmlRpcValue::TypeBoolean; }
  static bool typeFits(const XmlRpc::XmlRpcValue& v, const int*) { return v.getType() == XmlRpc::XmlRpcValue::TypeInt; }
  static bool typeFits(const XmlRpc::XmlRpcValue& v, const double*) {
    return v.getType() == XmlRpc::XmlRpcValue::TypeDouble || v.getType() == XmlRpc::XmlRpcValue::TypeInt;
  }
  static bool typeFits(const XmlRpc::XmlRpcValue& v, const std::string*) { return v.getType() == XmlRpc::XmlRpcValue::TypeString; }
  static bool typeFits(const XmlRpc::XmlRpcValue& v, const std::vector<std::string>*) {
    return v.getType() == XmlRpc::XmlRpcValue::TypeArray;  // the elements: getParam below
  }
  template <typename T>
  void get(const std::string& name, T* value, const char* expected) const {
    XmlRpc::XmlRpcValue raw;
    if (!nh_.getParam(name, raw)) return;  // not set: the default stays
    T v{};
    if (typeFits(raw, value) && nh_.getParam(name, v)) *value = v;
    else errors_.push_back("~" + name + " has the wrong type (expected " + expected + ")");
  }
  const ros::NodeHandle& nh_;
  mutable std::vector<std::string> errors_;
};

/** Sees every parameter read through readParam: its name (relative to the node handle) and the
 *  value readParam leaves, i.e. the Config default when the parameter is unset (bool as true/false,
 *  numbers as %.10g, floats as %.7g). For tests and tools: the check of docs/ros_api.md's defaults
 *  (test/docs/test_ros_api_defaults.cpp). None by default; not synchronized: set it before
 *  reading, clear it (an empty function) after. */
using ParamObserver = std::function<void(const std::string& name, const std::string& value)>;
void setParamObserver(ParamObserver observer);

namespace detail {
const ParamObserver& paramObserver();
std::string paramText(bool v);
std::string paramText(int v);
std::string paramText(double v);
std::string paramText(const std::string& v);
}  // namespace detail

template <typename T>
void readParam(const ParamSource& source, const std::string& name, T* value) {
  source.read(name, value);
  if (detail::paramObserver()) detail::paramObserver()(name, detail::paramText(*value));
}
inline void readParam(const ParamSource& source, const std::string& name, std::vector<std::string>* value) {
  source.read(name, value);
}
/** Through a double (ROS parameters have no float); observed with a float's digits. */
void readParam(const ParamSource& source, const std::string& name, float* value);

}  // namespace bridge
}  // namespace splam_mm
