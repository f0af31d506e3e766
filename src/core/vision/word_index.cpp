#include "vision/word_index.h"

#include <cmath>
#include <cstring>
#include <limits>

#include <flann/flann.hpp>

namespace splam_mm {
namespace core {
namespace vision_internal {
namespace {

template <typename Distance>
class FlannWordIndex : public WordIndex {
 public:
  using Result = typename Distance::ResultType;
  FlannWordIndex(const flann::IndexParams& params, int dim, int checks, uint32_t seed, bool squared,
                 int trees)
      : params_(params),
        dim_(dim),
        checks_(checks),
        seed_(seed),
        squared_(squared),
        trees_(trees) {}

  void build(const uint8_t* data, size_t rows) override {
    index_.reset();
    blocks_.clear();
    rows_.clear();
    points_ = 0;
    if (rows == 0) return;
    uint8_t* block = copyBlock(data, rows);
    flann::seed_random(seed_);
    index_.reset(new flann::Index<Distance>(flann::Matrix<uint8_t>(block, rows, dim_), params_));
    index_->buildIndex();
    points_ = rows;
  }

  void add(const uint8_t* data, size_t rows) override {
    if (rows == 0) return;
    if (!index_) {
      build(data, rows);
      return;
    }
    uint8_t* block = copyBlock(data, rows);
    index_->addPoints(flann::Matrix<uint8_t>(block, rows, dim_), 0.f);  // never rebuild here
    points_ += rows;
  }

  void remove(size_t id) override {
    if (index_ && id < points_) index_->removePoint(id);
  }

  void knn2(const uint8_t* queries, size_t rows, std::vector<Neighbor2>* out) const override {
    out->assign(rows, Neighbor2());
    if (!index_ || rows == 0) return;
    std::vector<size_t> ids(rows * 2, Neighbor2::kNone);
    std::vector<Result> dists(rows * 2, std::numeric_limits<Result>::max());
    flann::Matrix<size_t> im(ids.data(), rows, 2);
    flann::Matrix<Result> dm(dists.data(), rows, 2);
    flann::SearchParams sp(checks_);
    index_->knnSearch(flann::Matrix<uint8_t>(const_cast<uint8_t*>(queries), rows, dim_), im, dm, 2,
                      sp);
    for (size_t q = 0; q < rows; ++q) {
      for (int k = 0; k < 2; ++k) {
        const size_t id = ids[q * 2 + k];
        if (id >= points_) continue;
        (*out)[q].id[k] = id;
        const double d = static_cast<double>(dists[q * 2 + k]);
        (*out)[q].distance[k] = squared_ ? std::sqrt(std::max(0.0, d)) : d;
      }
    }
  }

  size_t points() const override { return points_; }
  const uint8_t* row(size_t id) const override { return id < rows_.size() ? rows_[id] : nullptr; }

  size_t memoryBytes() const override {
    // Descriptor rows, FLANN's per-point bookkeeping (pointers, ids) and about two 40-byte tree
    // nodes per point and tree: an estimate.
    return points_ * (dim_ + 5 * sizeof(void*) + 2 * sizeof(size_t) + trees_ * 2 * 40);
  }

 private:
  uint8_t* copyBlock(const uint8_t* data, size_t rows) {
    blocks_.emplace_back(new uint8_t[rows * dim_]);
    uint8_t* block = blocks_.back().get();
    std::memcpy(block, data, rows * dim_);
    for (size_t i = 0; i < rows; ++i) rows_.push_back(block + i * dim_);
    return block;
  }

  flann::IndexParams params_;
  int dim_;
  int checks_;
  uint32_t seed_;
  bool squared_;
  int trees_;
  std::unique_ptr<flann::Index<Distance>> index_;
  std::vector<std::unique_ptr<uint8_t[]>> blocks_;
  std::vector<const uint8_t*> rows_;  // by id
  size_t points_ = 0;
};

}  // namespace

std::unique_ptr<WordIndex> makeWordIndex(const VocabularyConfig& config, int dim) {
  if (config.kind == DescriptorKind::kFloat && config.float_index == FloatIndexType::kKMeans) {
    // k-means++ initial centers: std::rand only, seeded before each build (FLANN_CENTERS_RANDOM
    // draws them with std::random_device). cb_index as FLANN's default.
    return std::unique_ptr<WordIndex>(new FlannWordIndex<flann::L2<uint8_t>>(
        flann::KMeansIndexParams(config.kmeans_branching, config.kmeans_iterations,
                                 flann::FLANN_CENTERS_KMEANSPP, 0.2f),
        dim, config.search_checks, config.seed, true, 1));
  }
  if (config.kind == DescriptorKind::kFloat) {
    return std::unique_ptr<WordIndex>(new FlannWordIndex<flann::L2<uint8_t>>(
        flann::KDTreeIndexParams(config.kd_trees), dim, config.search_checks, config.seed, true,
        config.kd_trees));
  }
  if (config.binary_index == BinaryIndexType::kHierarchical) {
    // Random centers drawn with std::rand, seeded before each build (deterministic for a seed).
    return std::unique_ptr<WordIndex>(new FlannWordIndex<flann::Hamming<uint8_t>>(
        flann::HierarchicalClusteringIndexParams(config.kmeans_branching, flann::FLANN_CENTERS_RANDOM,
                                                 config.kd_trees, 100),
        dim, config.search_checks, config.seed, false, config.kd_trees));
  }
  if (config.binary_index == BinaryIndexType::kLsh) {
    return std::unique_ptr<WordIndex>(new FlannWordIndex<flann::Hamming<uint8_t>>(
        flann::LshIndexParams(12, 20, 2), dim, config.search_checks, config.seed, false, 0));
  }
  return std::unique_ptr<WordIndex>(new FlannWordIndex<flann::Hamming<uint8_t>>(
      flann::LinearIndexParams(), dim, flann::FLANN_CHECKS_UNLIMITED, config.seed, false, 0));
}

std::unique_ptr<WordIndex> makeExactWordIndex(const VocabularyConfig& config, int dim) {
  if (config.kind == DescriptorKind::kFloat) {
    return std::unique_ptr<WordIndex>(new FlannWordIndex<flann::L2<uint8_t>>(
        flann::LinearIndexParams(), dim, flann::FLANN_CHECKS_UNLIMITED, config.seed, true, 0));
  }
  return std::unique_ptr<WordIndex>(new FlannWordIndex<flann::Hamming<uint8_t>>(
      flann::LinearIndexParams(), dim, flann::FLANN_CHECKS_UNLIMITED, config.seed, false, 0));
}

}  // namespace vision_internal
}  // namespace core
}  // namespace splam_mm
