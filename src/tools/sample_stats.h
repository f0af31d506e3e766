// The order statistic the tools print as median / p90 / p99 / max: one rule for all of them.
#pragma once

#include <algorithm>
#include <vector>

namespace splam_mm {
namespace tools {

/** The q-quantile (0 <= q <= 1) of v: its sorted sample at index round(q (n - 1)); 0 when empty. */
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace tools
}  // namespace splam_mm
