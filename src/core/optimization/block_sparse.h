// Internal: a symmetric block-sparse matrix (lower triangle, compressed columns) whose pattern is
// built once from the constraint list and whose values are written in place at precomputed
// positions (no triplets, no searches while assembling).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <algorithm>
#include <utility>
#include <vector>

namespace splam_mm {
namespace core {
namespace optimization {

template <int B>
class BlockSparseLower {
 public:
  using Block = Eigen::Matrix<double, B, B>;

  /** `blocks` variables of size B; pairs (a, b) per constraint, -1 or a == b for no off-diagonal block. */
  BlockSparseLower(int blocks, const std::vector<std::pair<int, int>>& pairs) : blocks_(blocks) {
    std::vector<std::vector<int>> rows(blocks);  // per column block, the row blocks below the diagonal
    for (const auto& pr : pairs) {
      if (pr.first < 0 || pr.second < 0 || pr.first == pr.second) continue;
      rows[std::min(pr.first, pr.second)].push_back(std::max(pr.first, pr.second));
    }
    for (auto& r : rows) {
      std::sort(r.begin(), r.end());
      r.erase(std::unique(r.begin(), r.end()), r.end());
    }
    const int n = B * blocks;
    std::vector<int> outer(n + 1, 0);
    for (int c = 0; c < blocks; ++c) {
      for (int ci = 0; ci < B; ++ci) outer[B * c + ci + 1] = outer[B * c + ci] + (B - ci) + B * static_cast<int>(rows[c].size());
    }
    m_.resize(n, n);
    m_.resizeNonZeros(outer[n]);
    std::copy(outer.begin(), outer.end(), m_.outerIndexPtr());
    int* inner = m_.innerIndexPtr();
    for (int c = 0; c < blocks; ++c) {
      for (int ci = 0; ci < B; ++ci) {
        int k = outer[B * c + ci];
        for (int ri = ci; ri < B; ++ri) inner[k++] = B * c + ri;
        for (int r : rows[c])
          for (int ri = 0; ri < B; ++ri) inner[k++] = B * r + ri;
      }
    }
    setZero();
    offset_.assign(pairs.size(), -1);
    for (size_t e = 0; e < pairs.size(); ++e) {
      const int a = pairs[e].first, b = pairs[e].second;
      if (a < 0 || b < 0 || a == b) continue;
      const auto& r = rows[std::min(a, b)];
      offset_[e] = static_cast<int>(std::lower_bound(r.begin(), r.end(), std::max(a, b)) - r.begin());
    }
  }

  Eigen::SparseMatrix<double>& matrix() { return m_; }
  void setZero() { std::fill(m_.valuePtr(), m_.valuePtr() + m_.nonZeros(), 0.0); }
  /** Position in valuePtr() of the diagonal entry of scalar column s. */
  int diagonalIndex(int s) const { return m_.outerIndexPtr()[s]; }
  int size() const { return B * blocks_; }

  /** Adds the lower triangle of m to diagonal block v. */
  void addDiagonal(int v, const Block& m) {
    double* val = m_.valuePtr();
    for (int ci = 0; ci < B; ++ci) {
      const int k = m_.outerIndexPtr()[B * v + ci];
      for (int ri = ci; ri < B; ++ri) val[k + ri - ci] += m(ri, ci);
    }
  }
  /** Adds m to the off-diagonal block (row max(a, b), column min(a, b)) of constraint e. */
  void addOffDiagonal(size_t e, int column_block, const Block& m) {
    double* val = m_.valuePtr();
    for (int ci = 0; ci < B; ++ci) {
      const int k = m_.outerIndexPtr()[B * column_block + ci] + (B - ci) + B * offset_[e];
      for (int ri = 0; ri < B; ++ri) val[k + ri] += m(ri, ci);
    }
  }

 private:
  int blocks_;
  Eigen::SparseMatrix<double> m_;
  std::vector<int> offset_;  // per constraint, the rank of its row block in its column block
};

}  // namespace optimization
}  // namespace core
}  // namespace splam_mm
