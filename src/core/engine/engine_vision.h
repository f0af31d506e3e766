// Internal: the engine's appearance part (features, vocabulary, Bayes filter).
#pragma once

#include "splam_mm/core/engine.h"

namespace splam_mm {
namespace core {

struct Engine::Vision {
  explicit Vision(const EngineConfig& c) : features(c.features), detector(c.loop_closure) {}
  FeatureExtractor features;
  LoopClosureDetector detector;
};

/** JPEG of an 8-bit image (quality 90); false on failure. */
bool encodeJpeg(const ImageU8& image, std::vector<uint8_t>* bytes);

}  // namespace core
}  // namespace splam_mm
