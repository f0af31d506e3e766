// MemoryConfig: parameters of the STM / WM / LTM memory (DESIGN.md §2; defaults: the paper's Table 1).
#pragma once

#include <string>

#include "splam_mm/core/common/status.h"

namespace splam_mm {
namespace core {

/** How many WM nodes an iteration over T transfers (`memory/transfer_rule`). */
enum class TransferRule {
  /** transferCount(): a share of WM proportional to the overshoot of the WM-dependent time. */
  kProportional = 0,
  /** RTAB-Map's Memory::forget(): the nodes that entered WM in the iteration plus one, so WM
   *  shrinks by one node per iteration over T; a one-off overshoot (another process taking the
   *  CPU) costs a few nodes, not a share of the map. */
  kReference,
};
const char* transferRuleName(TransferRule rule);
/** "proportional" or "reference". */
Status parseTransferRule(const std::string& name, TransferRule* rule);

struct MemoryConfig {
  /** S (`memory/stm_size`): nodes kept in STM. */
  int stm_size = 20;
  /** T (`memory/time_limit`, s): iterations longer than this transfer WM nodes to LTM; 0 disables. */
  double time_limit = 0.2;
  /** M (`memory/max_retrieved`): nodes brought back from LTM per iteration. */
  int max_retrieved = 2;
  /** O (`memory/path_immunization_ratio`): share of WM that planned-path nodes may immunize. */
  double path_immunization_ratio = 0.25;
  /** Y (`memory/similarity_threshold`): similarity with the previous node that adds to its weight. */
  double similarity_threshold = 0.3;
  /** R (`proximity/radius`, m): planned-path nodes within R of the robot are immunized. */
  double proximity_radius = 4.0;
  /** `memory/graph_reduction`: merge nodes with loop links when they leave STM (DESIGN.md §5). */
  bool graph_reduction = false;
  /** `memory/transfer_rule`: see TransferRule. */
  TransferRule transfer_rule = TransferRule::kProportional;
  /** `memory/min_translation` (m) / `memory/min_rotation` (rad): odometry changes at or below both
   *  count as "not moving" and the new node is discarded. */
  double min_translation = 0.0;
  double min_rotation = 0.0;

  Status validate() const;
};

}  // namespace core
}  // namespace splam_mm
