// Internal interface of the optimizer back ends: a dense-indexed problem of one connected component.
#pragma once

#include <vector>

#include "splam_mm/core/optimization/graph_optimizer.h"

namespace splam_mm {
namespace core {
namespace optimization {

struct Problem {
  std::vector<NodeId> ids;     // index -> node id
  std::vector<Pose2D> poses;   // initial guess, by index
  int root = 0;                // index of the fixed node
  struct Edge {
    int i = 0, j = 0;          // indices of link.from / link.to
    const Link* link = nullptr;
  };
  std::vector<Edge> edges;
};

struct BackendResult {
  std::vector<Pose2D> poses;
  int iterations = 0;
};

Status runToro(const Problem& problem, const OptimizerConfig& config, BackendResult* result);
Status runExact(const Problem& problem, const OptimizerConfig& config, BackendResult* result);

/** Poses composed along the BFS spanning tree from the root (root keeps its pose). */
std::vector<Pose2D> spanningTreePoses(const Problem& problem);

}  // namespace optimization
}  // namespace core
}  // namespace splam_mm
