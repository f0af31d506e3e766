#include "splam_mm/core/laser/correlative_matcher.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace splam_mm {
namespace core {
namespace {

Status invalid(const std::string& m) { return Status(StatusCode::kInvalidArgument, m); }

bool allFinite(const LaserScan2D& s) {
  return std::all_of(s.points.begin(), s.points.end(), [](const Eigen::Vector2f& p) { return p.allFinite(); });
}

// Likelihood grid over a box of the reference frame.
struct Grid {
  double x0 = 0, y0 = 0, res = 0.05;
  int w = 0, h = 0;
  std::vector<float> v;
  float at(int ix, int iy) const { return ix < 0 || iy < 0 || ix >= w || iy >= h ? 0.f : v[iy * w + ix]; }
};

// The grid covers the moving points placed at the guess, grown by the window and the kernel;
// reference points outside it cannot be reached and are ignored.
Grid buildGrid(const LaserScan2D& ref, const std::vector<Eigen::Vector2d>& moving, const Pose2D& guess,
               const CorrelativeConfig& c) {
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& p : moving) {
    // Any rotation of the window keeps the point within |p| of the guess's position.
    const Eigen::Vector2d q = guess.transformPoint(p);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const double reach = std::sin(std::min(c.window_rotation, M_PI / 2)) *
                       std::max_element(moving.begin(), moving.end(), [](const Eigen::Vector2d& a,
                                                                          const Eigen::Vector2d& b) {
                         return a.squaredNorm() < b.squaredNorm();
                       })->norm();
  const double margin = c.window_translation + reach + 3.0 * c.sigma + c.resolution;
  Grid g;
  g.res = c.resolution;
  g.x0 = lo.x() - margin;
  g.y0 = lo.y() - margin;
  g.w = static_cast<int>(std::ceil((hi.x() - lo.x() + 2 * margin) / g.res)) + 1;
  g.h = static_cast<int>(std::ceil((hi.y() - lo.y() + 2 * margin) / g.res)) + 1;
  g.v.assign(static_cast<size_t>(g.w) * g.h, 0.f);
  const int k = static_cast<int>(std::ceil(3.0 * c.sigma / g.res));
  const double inv2s2 = 1.0 / (2.0 * c.sigma * c.sigma);
  for (const auto& pf : ref.points) {
    const double px = pf.x(), py = pf.y();
    const int cx = static_cast<int>(std::floor((px - g.x0) / g.res));
    const int cy = static_cast<int>(std::floor((py - g.y0) / g.res));
    if (cx < -k || cy < -k || cx >= g.w + k || cy >= g.h + k) continue;
    for (int iy = std::max(0, cy - k); iy <= std::min(g.h - 1, cy + k); ++iy) {
      for (int ix = std::max(0, cx - k); ix <= std::min(g.w - 1, cx + k); ++ix) {
        const double dx = g.x0 + (ix + 0.5) * g.res - px, dy = g.y0 + (iy + 0.5) * g.res - py;
        const float val = static_cast<float>(std::exp(-(dx * dx + dy * dy) * inv2s2));
        float& cell = g.v[iy * g.w + ix];
        cell = std::max(cell, val);
      }
    }
  }
  return g;
}

std::vector<Eigen::Vector2d> subsample(const LaserScan2D& s, int max_points) {
  std::vector<Eigen::Vector2d> out;
  const size_t n = s.points.size();
  const size_t step = std::max<size_t>(1, (n + max_points - 1) / max_points);
  for (size_t i = 0; i < n; i += step) out.push_back(s.points[i].cast<double>());
  return out;
}

constexpr int kBlock = 4;  // fine offsets per coarse block side (branch and bound)

// P(x, y) = max of the grid over the kBlock x kBlock cells from (x, y): an upper bound of any
// fine offset of a block, for every point (Olson's multi-resolution bound).
struct Pooled {
  int w = 0, h = 0;  // indices -kBlock+1 .. w-1 of the grid, stored shifted
  std::vector<float> v;
  float at(int ix, int iy) const {
    ix += kBlock - 1;
    iy += kBlock - 1;
    return ix < 0 || iy < 0 || ix >= w || iy >= h ? 0.f : v[iy * w + ix];
  }
};

Pooled pool(const Grid& g) {
  Pooled p;
  p.w = g.w + kBlock - 1;
  p.h = g.h + kBlock - 1;
  std::vector<float> rows(static_cast<size_t>(p.w) * g.h, 0.f);
  for (int y = 0; y < g.h; ++y) {
    for (int x = 0; x < p.w; ++x) {
      float m = 0.f;
      for (int d = 0; d < kBlock; ++d) m = std::max(m, g.at(x - (kBlock - 1) + d, y));
      rows[y * p.w + x] = m;
    }
  }
  p.v.assign(static_cast<size_t>(p.w) * p.h, 0.f);
  for (int y = 0; y < p.h; ++y) {
    for (int x = 0; x < p.w; ++x) {
      float m = 0.f;
      for (int d = 0; d < kBlock; ++d) {
        const int yy = y - (kBlock - 1) + d;
        if (yy >= 0 && yy < g.h) m = std::max(m, rows[yy * p.w + x]);
      }
      p.v[y * p.w + x] = m;
    }
  }
  return p;
}

struct Rotation {
  double theta = 0.0;
  std::vector<int> cx, cy;  // grid cell of every point at offset 0
};

struct Block {
  double upper = 0.0;
  int r = 0, ox = 0, oy = 0;  // rotation index, first fine offset of the block
};

}  // namespace

Status CorrelativeConfig::validate() const {
  if (mode < 0 || mode > 2) return invalid("proximity/correlative/mode must be 0, 1 or 2");
  if (!(window_translation >= 0.0 && window_translation <= 10.0)) {
    return invalid("proximity/correlative/window_translation must be in [0, 10] m");
  }
  if (!(window_rotation >= 0.0 && window_rotation <= M_PI)) {
    return invalid("proximity/correlative/window_rotation must be in [0, pi] rad");
  }
  if (!(resolution >= 0.005)) return invalid("proximity/correlative/resolution must be >= 0.005 m");
  if (!(angular_step > 0.0)) return invalid("proximity/correlative/angular_step must be > 0");
  if (!(sigma > 0.0)) return invalid("proximity/correlative/sigma must be > 0");
  if (max_points < 3) return invalid("proximity/correlative/max_points must be >= 3");
  if (!(min_score >= 0.0 && min_score <= 1.0)) return invalid("proximity/correlative/min_score must be in [0, 1]");
  if (!(ambiguity_radius >= 0.0) || !(max_ambiguity > 0.0 && max_ambiguity <= 1.0)) {
    return invalid("proximity/correlative/ambiguity_radius must be >= 0 and max_ambiguity in (0, 1]");
  }
  return Status::Ok();
}

namespace {

struct Search {
  const Grid& g;
  const std::vector<Rotation>& rots;
  int nt;
  double angular_step;
  int scored = 0;
  double fine(const Rotation& R, int ox, int oy) {
    ++scored;
    double sum = 0.0;
    for (size_t i = 0; i < R.cx.size(); ++i) sum += g.at(R.cx[i] + ox, R.cy[i] + oy);
    return sum;
  }
};

// The points' cells at offset 0 for each rotation guess.theta + r * step, r in [-nr, nr].
std::vector<Rotation> rotations(const std::vector<Eigen::Vector2d>& pts, const Pose2D& guess, const Grid& g, int nr,
                                double step) {
  std::vector<Rotation> rots;
  for (int r = -nr; r <= nr; ++r) {
    Rotation R;
    R.theta = guess.theta + r * step;
    const Pose2D rot(guess.x, guess.y, R.theta);
    for (const auto& p : pts) {
      const Eigen::Vector2d q = rot.transformPoint(p);
      R.cx.push_back(static_cast<int>(std::floor((q.x() - g.x0) / g.res)));
      R.cy.push_back(static_cast<int>(std::floor((q.y() - g.y0) / g.res)));
    }
    rots.push_back(std::move(R));
  }
  return rots;
}

std::vector<Block> rankBlocks(const Grid& g, const std::vector<Rotation>& rots, int nt) {
  const Pooled p = pool(g);
  std::vector<Block> blocks;
  for (size_t r = 0; r < rots.size(); ++r) {
    for (int oy = -nt; oy <= nt; oy += kBlock) {
      for (int ox = -nt; ox <= nt; ox += kBlock) {
        Block b;
        b.r = static_cast<int>(r);
        b.ox = ox;
        b.oy = oy;
        for (size_t i = 0; i < rots[r].cx.size(); ++i) b.upper += p.at(rots[r].cx[i] + ox, rots[r].cy[i] + oy);
        blocks.push_back(b);
      }
    }
  }
  std::stable_sort(blocks.begin(), blocks.end(), [](const Block& a, const Block& b) { return a.upper > b.upper; });
  return blocks;
}

}  // namespace

// Branch and bound over kBlock x kBlock blocks of offsets: blocks in decreasing upper bound, each
// evaluated at full resolution until the bound cannot beat the best; then the ambiguity test
// evaluates far offsets only in blocks whose bound exceeds max_ambiguity * best.
Status CorrelativeMatcher::match(const LaserScan2D& reference, const LaserScan2D& moving, const Pose2D& guess,
                                 CorrelativeResult* result) const {
  Status s = config_.validate();
  if (!s.ok()) return s;
  if (!guess.isFinite()) return invalid("correlative matcher: guess is not finite");
  if (!allFinite(reference) || !allFinite(moving)) return invalid("correlative matcher: NaN/Inf scan points");
  if (reference.points.empty() || moving.points.empty()) return invalid("correlative matcher: empty scan");
  const std::vector<Eigen::Vector2d> pts = subsample(moving, config_.max_points);
  const Grid g = buildGrid(reference, pts, guess, config_);
  const int nt = static_cast<int>(std::floor(config_.window_translation / g.res + 1e-9));
  const int nr = static_cast<int>(std::floor(config_.window_rotation / config_.angular_step + 1e-9));
  const std::vector<Rotation> rots = rotations(pts, guess, g, nr, config_.angular_step);
  const std::vector<Block> blocks = rankBlocks(g, rots, nt);
  Search search{g, rots, nt, config_.angular_step};
  CorrelativeResult out;
  double best = -1.0, best_cost = 1e300;
  int best_ox = 0, best_oy = 0;
  for (const Block& b : blocks) {
    if (b.upper < best - 1e-9) break;
    for (int oy = b.oy; oy < b.oy + kBlock && oy <= nt; ++oy) {
      for (int ox = b.ox; ox < b.ox + kBlock && ox <= nt; ++ox) {
        const double sum = search.fine(rots[b.r], ox, oy);
        // Ties go to the pose nearest the guess (deterministic whatever the order).
        const double cost = std::hypot(ox, oy) * g.res + std::abs((b.r - nr) * config_.angular_step);
        if (sum > best + 1e-9 || (sum > best - 1e-9 && cost < best_cost)) {
          best = sum;
          best_cost = cost;
          out.transform = Pose2D(guess.x + ox * g.res, guess.y + oy * g.res, rots[b.r].theta);
          best_ox = ox;
          best_oy = oy;
        }
      }
    }
  }
  double second = 0.0;  // exact up to max_ambiguity * best, a lower bound above it
  for (const Block& b : blocks) {
    if (b.upper <= config_.max_ambiguity * best || second > config_.max_ambiguity * best) break;
    for (int oy = b.oy; oy < b.oy + kBlock && oy <= nt; ++oy) {
      for (int ox = b.ox; ox < b.ox + kBlock && ox <= nt; ++ox) {
        if (std::hypot(ox - best_ox, oy - best_oy) * g.res <= config_.ambiguity_radius) continue;
        second = std::max(second, search.fine(rots[b.r], ox, oy));
      }
    }
  }
  out.poses_scored = search.scored;
  out.score = best / static_cast<double>(pts.size());
  out.ambiguity = best > 0.0 ? second / best : 1.0;
  out.matched = out.score >= config_.min_score && out.ambiguity <= config_.max_ambiguity;
  *result = out;
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
