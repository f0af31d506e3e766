// BlockSparseLower (the exact back end's in-place Hessian assembly) against a dense assembly of
// the same blocks, with repeated pairs, both pair orientations and a fixed (-1) variable.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Dense>

#include "optimization/block_sparse.h"

using splam_mm::core::optimization::BlockSparseLower;

namespace {

template <int B>
void checkAgainstDense(unsigned seed) {
  using Block = Eigen::Matrix<double, B, B>;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(-1, 9);
  const int blocks = 10;
  std::vector<std::pair<int, int>> pairs;
  for (int k = 0; k < 40; ++k) pairs.push_back({pick(rng), pick(rng)});
  pairs.push_back({3, 7});
  pairs.push_back({7, 3});  // the same block from the other side
  BlockSparseLower<B> h(blocks, pairs);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(B * blocks, B * blocks);
  for (size_t e = 0; e < pairs.size(); ++e) {
    const int a = pairs[e].first, b = pairs[e].second;
    const Block da = Block::Random(), off = Block::Random();
    if (a >= 0) {
      const Block sym = da * da.transpose();
      h.addDiagonal(a, sym);
      dense.block<B, B>(B * a, B * a) += sym;
    }
    if (a >= 0 && b >= 0 && a != b) {  // off is block (max, min)
      h.addOffDiagonal(e, std::min(a, b), off);
      dense.block<B, B>(B * std::max(a, b), B * std::min(a, b)) += off;
    }
  }
  const Eigen::MatrixXd sparse = Eigen::MatrixXd(h.matrix());
  const Eigen::MatrixXd lower = dense.template triangularView<Eigen::Lower>();
  EXPECT_LT((sparse - lower).cwiseAbs().maxCoeff(), 1e-12);
  for (int s = 0; s < h.size(); ++s) EXPECT_EQ(h.matrix().valuePtr()[h.diagonalIndex(s)], lower(s, s));
  h.setZero();
  EXPECT_EQ(Eigen::MatrixXd(h.matrix()).cwiseAbs().maxCoeff(), 0.0);
}

TEST(BlockSparseLower, MatchesDenseAssembly2x2) { checkAgainstDense<2>(1); }
TEST(BlockSparseLower, MatchesDenseAssembly3x3) { checkAgainstDense<3>(2); }

}  // namespace
