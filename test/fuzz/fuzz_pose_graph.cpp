// libFuzzer target: the pose-graph reader (readPoseGraph) with format detection and with each
// format forced (g2o, TORO, iSAM, pose list). An error Status is a pass; a crash, a sanitizer
// report, a hang or an allocation beyond -rss_limit_mb is a finding, and so is an accepted graph
// with a non-finite pose or information entry (the header promises they are refused). Built and run
// by scripts/fuzz.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "fuzz_util.h"
#include "splam_mm/core/optimization/pose_graph_io.h"

namespace {

void checkGraph(const splam_mm::core::PoseGraph2D& g) {
  for (const auto& kv : g.poses) {
    const auto& p = kv.second;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta)) std::abort();
  }
  for (const auto& l : g.links) {
    if (!l.information.allFinite()) std::abort();
    if (!g.poses.count(l.from) || !g.poses.count(l.to)) std::abort();  // every link end has a pose
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace splam_mm::core;
  static const splam_mm_fuzz::TempInput input("graph", ".g2o");
  if (!input.write(data, size)) return 0;
  for (GraphFormat f : {GraphFormat::kAuto, GraphFormat::kG2o, GraphFormat::kToro,
                        GraphFormat::kIsam, GraphFormat::kPoseList}) {
    PoseGraph2D graph;
    GraphReadInfo info;
    const Status st = readPoseGraph(input.path(), f, &graph, &info);
    if (!st.ok()) {
      if (st.message().empty()) std::abort();  // every error names its cause
      continue;
    }
    checkGraph(graph);
  }
  return 0;
}
