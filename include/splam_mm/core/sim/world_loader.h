// Loading a world file (YAML, config/worlds/*.yaml). Every error names the file, the line and the
// field, e.g. "office.yaml:42: walls[3]: zero-length wall (from == to)". Format: config/worlds/README.md.
#pragma once

#include <string>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/sim/world.h"

namespace splam_mm {
namespace core {
namespace sim {

/** Reads and validates a world file. On error *world is left in an unspecified state. */
Status loadWorldFile(const std::string& path, World* world);

/** The same from text; `source` names it in messages. Relative photo paths resolve against
 *  `base_dir` (empty: the current directory). */
Status parseWorld(const std::string& yaml_text, const std::string& source, World* world,
                  const std::string& base_dir = "");

/** Checks geometry and references (also run by the loader): zero-length or self-intersecting
 *  walls, unknown textures, speeds and sizes out of range. */
Status validateWorld(const World& world);

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
