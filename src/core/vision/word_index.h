// WordIndex (internal): the FLANN nearest-neighbor index behind the Vocabulary. Points are
// descriptor rows of `dim` bytes; ids are given in insertion order from 0 since the last build().
// The index owns copies of the rows (FLANN keeps pointers to them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "splam_mm/core/vision/vocabulary.h"

namespace splam_mm {
namespace core {
namespace vision_internal {

struct Neighbor2 {
  static constexpr size_t kNone = static_cast<size_t>(-1);
  size_t id[2] = {kNone, kNone};
  double distance[2] = {0.0, 0.0};  // true distances (L2, or Hamming bits)
};

class WordIndex {
 public:
  virtual ~WordIndex() = default;
  /** Replaces the whole index by `rows` points (ids 0..rows-1). rows may be 0. */
  virtual void build(const uint8_t* data, size_t rows) = 0;
  /** Appends points incrementally (no rebuild); ids continue from the last one. */
  virtual void add(const uint8_t* data, size_t rows) = 0;
  virtual void remove(size_t id) = 0;
  /** Two nearest (not removed) points of each query. */
  virtual void knn2(const uint8_t* queries, size_t rows, std::vector<Neighbor2>* out) const = 0;
  /** The stored row of a point (removed ones included until the next build); null if unknown. */
  virtual const uint8_t* row(size_t id) const = 0;
  /** Points inserted since the last build, removed ones included. */
  virtual size_t points() const = 0;
  virtual size_t memoryBytes() const = 0;
};

std::unique_ptr<WordIndex> makeWordIndex(const VocabularyConfig& config, int dim);
/** Brute-force (exact, no random draws) index for the config's descriptor kind. */
std::unique_ptr<WordIndex> makeExactWordIndex(const VocabularyConfig& config, int dim);

}  // namespace vision_internal
}  // namespace core
}  // namespace splam_mm
