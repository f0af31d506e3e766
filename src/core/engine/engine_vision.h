// Internal: the engine's appearance part (features, vocabulary, Bayes filter) and timing helpers.
#pragma once

#include <chrono>

#include "splam_mm/core/engine.h"

namespace splam_mm {
namespace core {

struct Engine::Vision {
  explicit Vision(const EngineConfig& c) : features(c.features), detector(c.loop_closure) {}
  FeatureExtractor features;
  LoopClosureDetector detector;
};

using Clock = std::chrono::steady_clock;
inline double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

/** The ids a node is linked to (for the Bayes filter's neighbours). */
inline std::vector<NodeId> linkedIds(const Node& n) {
  std::vector<NodeId> out;
  for (const auto& kv : n.links) out.push_back(kv.first);
  return out;
}

/** JPEG of an 8-bit image (quality 90); false on failure. */
bool encodeJpeg(const ImageU8& image, std::vector<uint8_t>* bytes);

}  // namespace core
}  // namespace splam_mm
