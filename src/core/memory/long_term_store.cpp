#include "splam_mm/core/memory/long_term_store.h"

namespace splam_mm {
namespace core {

bool WriteBatch::empty() const {
  return new_nodes.empty() && updated_nodes.empty() && removed_nodes.empty() && added_links.empty() &&
         removed_links.empty() && new_words.empty() && new_maps.empty() && statistics.empty() &&
         wm_entered.empty() && wm_left.empty() && map_poses.empty() &&
         !set_global_check;
}

}  // namespace core
}  // namespace splam_mm
