#include "splam_mm/core/memory/memory_config.h"

#include <cmath>

namespace splam_mm {
namespace core {
namespace {

Status invalid(const std::string& name, const std::string& rule) {
  return Status(StatusCode::kInvalidArgument, "parameter " + name + " must be " + rule);
}

bool finiteNonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

const char* transferRuleName(TransferRule rule) {
  return rule == TransferRule::kReference ? "reference" : "proportional";
}

Status parseTransferRule(const std::string& name, TransferRule* rule) {
  if (name == "proportional") {
    *rule = TransferRule::kProportional;
  } else if (name == "reference") {
    *rule = TransferRule::kReference;
  } else {
    return Status(StatusCode::kInvalidArgument,
                  "memory/transfer_rule: unknown rule '" + name + "' (proportional, reference)");
  }
  return Status::Ok();
}

Status MemoryConfig::validate() const {
  if (stm_size < 1) return invalid("memory/stm_size", ">= 1");
  if (!finiteNonNegative(time_limit)) return invalid("memory/time_limit", "a finite number >= 0 (s)");
  if (max_retrieved < 0) return invalid("memory/max_retrieved", ">= 0");
  if (!(path_immunization_ratio >= 0.0 && path_immunization_ratio <= 1.0)) {
    return invalid("memory/path_immunization_ratio", "in [0, 1]");
  }
  if (!(similarity_threshold >= 0.0 && similarity_threshold <= 1.0)) {
    return invalid("memory/similarity_threshold", "in [0, 1]");
  }
  if (!(std::isfinite(proximity_radius) && proximity_radius > 0.0)) {
    return invalid("proximity/radius", "a finite number > 0 (m)");
  }
  if (!finiteNonNegative(min_translation)) return invalid("memory/min_translation", ">= 0 (m)");
  if (!finiteNonNegative(min_rotation)) return invalid("memory/min_rotation", ">= 0 (rad)");
  if (transfer_rule != TransferRule::kProportional && transfer_rule != TransferRule::kReference) {
    return invalid("memory/transfer_rule", "proportional or reference");
  }
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
