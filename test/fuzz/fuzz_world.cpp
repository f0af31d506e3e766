// libFuzzer target: the simulator's world loader (parseWorld: YAML text through yaml-cpp, the field
// readers and validateWorld). An error Status is a pass; a crash, an escaping exception, a
// sanitizer report, a hang or an allocation beyond -rss_limit_mb is a finding. Built and run by
// scripts/fuzz.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "splam_mm/core/sim/world_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace splam_mm::core;
  const std::string text(reinterpret_cast<const char*>(data), size);
  sim::World world;
  // base_dir: photo textures resolve against a folder that does not exist (no file is read).
  const Status st = sim::parseWorld(text, "fuzz.yaml", &world, "/nonexistent_splam_fuzz");
  if (!st.ok() && st.message().empty()) std::abort();  // every error names its cause
  return 0;
}
