// Pose-graph files: g2o (VERTEX_SE2 / EDGE_SE2), TORO (VERTEX2 / EDGE2, information
// inf_ff inf_fs inf_ss inf_rr inf_fr inf_sr), iSAM text (EDGE2 / ODOMETRY with the upper-triangular
// square-root information sxx sxy sxt syy syt stt), and plain "id x y theta" pose lists.
// Edges between consecutive ids become neighbor links, the others loop closures.
// If a file declares no vertex at all, the poses are chained from its edges (odometry first,
// breadth-first from the smallest id, which sits at the origin); if it declares vertices, an edge
// to an undeclared one is an error. Errors name the file and the line.
// Refused as corrupt (naming the line): a vertex id that is not a decimal integer in [0, INT64_MAX]
// (never clamped); a value that is not a finite number; a pose or measurement translation beyond
// 1e6 m or angle beyond 1e3 rad; an information entry beyond 1e15 in magnitude (sigma below about
// 3e-8 m) or an information matrix that is not symmetric positive definite. The bounds keep chi2 and
// the optimizer's steps within doubles; the real benchmarks stay far below them (translations
// < 200 m, information <= 3.3e8).
#pragma once

#include <string>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/optimization/pose_graph.h"

namespace splam_mm {
namespace core {

enum class GraphFormat { kAuto, kG2o, kToro, kIsam, kPoseList };
const char* graphFormatName(GraphFormat format);

struct GraphReadInfo {
  GraphFormat format = GraphFormat::kAuto;  // the one used
  size_t vertices_read = 0;
  bool chained = false;  // poses were built from the edges
};

Status readPoseGraph(const std::string& path, GraphFormat format, PoseGraph2D* graph,
                     GraphReadInfo* info = nullptr);
/** Writes VERTEX_SE2 and EDGE_SE2 lines (full precision). */
Status writeG2o(const std::string& path, const PoseGraph2D& graph);
/** Fills the poses missing for link ends by composing links breadth-first from known poses (or
 *  from the smallest id at the origin when none is known). */
void chainMissingPoses(PoseGraph2D* graph);

}  // namespace core
}  // namespace splam_mm
