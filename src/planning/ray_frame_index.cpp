#include "ray_frame_index.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace vbic::planning::detail {
namespace {

Eigen::Matrix3d ray_frame_rotation(const Eigen::Vector3d& direction) {
  const Eigen::Vector3d n = direction.normalized();
  // Any orthonormal pair across the ray will do; pick the world axis least aligned with n.
  Eigen::Index axis = 0;
  n.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d a1 = n.cross(Eigen::Vector3d::Unit(axis)).normalized();
  const Eigen::Vector3d a2 = n.cross(a1);
  Eigen::Matrix3d R;
  R.row(0) = a1.transpose();
  R.row(1) = a2.transpose();
  R.row(2) = n.transpose();
  return R;
}

// The cell holding grid coordinate v (a position already divided by the cell size), clamped
// to [0, count - 1] *before* the cast: the border cells hold what lies beyond the box, and no
// value, not even a NaN from an overflowed difference, reaches an undefined float-to-int cast.
int clamped_cell(double v, int count) {
  if (!(v >= 1.0)) return 0;  // also NaN
  if (v >= static_cast<double>(count - 1)) return count - 1;
  return static_cast<int>(v);  // truncation is floor for v >= 1
}

// Cells needed along a side of this length, at least 1 (also for a NaN or infinite ratio from
// a degenerate box), capped well below int overflow of nx * ny (the caller bounds it anyway).
int cells_along(double length, double size) {
  constexpr double kMaxCellsAlong = 1 << 30;
  const double cells = std::ceil(length / size);
  if (!(cells > 1.0)) return 1;
  return cells >= kMaxCellsAlong ? static_cast<int>(kMaxCellsAlong) : static_cast<int>(cells);
}

// Points per occupied cell the grid aims for: few enough that a small disc scans little
// beyond itself, enough that a wide one does not spend its time on cell bookkeeping.
constexpr double kPointsPerCell = 32.0;

// The (x, y) box the grid spans: the 0.1 % and 99.9 % quantiles of a strided sample, so a few
// far outliers (kept in the border cells) do not stretch the cells over empty space.
struct Box {
  double x0, y0, w, h;
};
Box robust_box(const std::vector<Eigen::Vector3d>& cloud, const Eigen::Matrix3d& R) {
  const std::size_t n = cloud.size();
  const std::size_t samples = std::min<std::size_t>(n, 8192);
  std::vector<double> xs(samples), ys(samples);
  for (std::size_t k = 0; k < samples; ++k) {
    const Eigen::Vector3d& p = cloud[k * n / samples];
    xs[k] = R.row(0).dot(p);
    ys[k] = R.row(1).dot(p);
  }
  const auto quantile = [](std::vector<double>& v, double q) {
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<std::size_t>(k)];
  };
  Box b{};
  b.x0 = quantile(xs, 0.001);
  b.y0 = quantile(ys, 0.001);
  b.w = quantile(xs, 0.999) - b.x0;
  b.h = quantile(ys, 0.999) - b.y0;
  const double extent = std::max({b.w, b.h, 1e-9});
  // A cloud that is a line (or a point) across the ray still gets a two-dimensional box.
  b.w = std::max(b.w, 1e-3 * extent);
  b.h = std::max(b.h, 1e-3 * extent);
  return b;
}

}  // namespace

RayFrameIndex::RayFrameIndex(const geometry::PointCloud& cloud, const Eigen::Vector3d& direction)
    : R_RW_(ray_frame_rotation(direction)) {
  const std::vector<Eigen::Vector3d>& W = cloud.points;
  const std::size_t n = W.size();
  if (n == 0) {
    cell_start_.assign(2, 0);
    return;
  }
  const Box box = robust_box(W, R_RW_);
  x0_ = box.x0;
  y0_ = box.y0;
  const auto cell_of = [&](const Eigen::Vector3d& p, double size, int nx, int ny) {
    const auto ix = static_cast<std::size_t>(clamped_cell((R_RW_.row(0).dot(p) - x0_) / size, nx));
    const auto iy = static_cast<std::size_t>(clamped_cell((R_RW_.row(1).dot(p) - y0_) / size, ny));
    return iy * static_cast<std::size_t>(nx) + ix;
  };
  // Cell size from the area the cloud covers (not its box, which may be mostly empty): count
  // the cells of a coarse grid that hold a point, then size the cells for kPointsPerCell.
  {
    const double coarse_cells = std::clamp(static_cast<double>(n) / 16.0, 1.0, 4.0e6);
    const double s0 = std::sqrt(box.w * box.h / coarse_cells);
    const int nx0 = cells_along(box.w, s0), ny0 = cells_along(box.h, s0);
    std::vector<char> occupied(static_cast<std::size_t>(nx0) * static_cast<std::size_t>(ny0), 0);
    for (const auto& p : W) occupied[cell_of(p, s0, nx0, ny0)] = 1;
    const double occupied_area = static_cast<double>(std::count(occupied.begin(), occupied.end(), 1)) * s0 * s0;
    // At most about two cells per point, however empty the box.
    const double max_cells = 2.0 * static_cast<double>(n) + 64.0;
    cell_ = std::max({std::sqrt(occupied_area * kPointsPerCell / static_cast<double>(n)),
                      std::sqrt(box.w * box.h / max_cells), box.w / max_cells, box.h / max_cells});
  }
  nx_ = cells_along(box.w, cell_);
  ny_ = cells_along(box.h, cell_);

  // Counting sort of the points by cell, then by rank within each cell.
  const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  std::vector<std::uint32_t> cell(n);
  cell_start_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell[i] = static_cast<std::uint32_t>(cell_of(W[i], cell_, nx_, ny_));
    ++cell_start_[cell[i] + 1];
  }
  std::partial_sum(cell_start_.begin(), cell_start_.end(), cell_start_.begin());
  cloud_index_.resize(n);
  {
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cloud_index_[fill[cell[i]]++] = static_cast<int>(i);
  }
  const auto by_rank = [](int a, int b) {
    const std::uint64_t ra = rank_of(a), rb = rank_of(b);
    return ra != rb ? ra < rb : a < b;
  };
  for (std::size_t c = 0; c < cells; ++c) {
    std::sort(cloud_index_.begin() + cell_start_[c], cloud_index_.begin() + cell_start_[c + 1], by_rank);
  }
  q_.resize(n);
  for (std::size_t k = 0; k < n; ++k) q_[k] = R_RW_ * W[static_cast<std::size_t>(cloud_index_[k])];
}

template <class Visit>
void RayFrameIndex::for_each_span(double x, double y, double radius, Visit&& visit) const {
  if (q_.empty() || !(radius >= 0) || !std::isfinite(x) || !std::isfinite(y)) return;
  const auto clamped = clamped_cell;
  const int iy0 = clamped((y - radius - y0_) / cell_, ny_);
  const int iy1 = clamped((y + radius - y0_) / cell_, ny_);
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (int iy = iy0; iy <= iy1; ++iy) {
    // The row's band in y; the border rows also hold the points beyond the box.
    const double lo = iy == 0 ? -inf : y0_ + iy * cell_;
    const double hi = iy == ny_ - 1 ? inf : y0_ + (iy + 1) * cell_;
    const double dy = y < lo ? lo - y : (y > hi ? y - hi : 0.0);
    if (dy > radius) continue;
    // The half-chord at distance dy; past ~1e154 the squares overflow (inf - inf = NaN), so
    // then without squaring the radius.
    double dx = std::sqrt(radius * radius - dy * dy);
    if (!std::isfinite(dx)) {
      const double t = dy / radius;
      dx = radius * std::sqrt(std::max(0.0, (1.0 - t) * (1.0 + t)));
    }
    const std::size_t row = static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx_);
    visit(row + static_cast<std::size_t>(clamped((x - dx - x0_) / cell_, nx_)),
          row + static_cast<std::size_t>(clamped((x + dx - x0_) / cell_, nx_)));
  }
}

void RayFrameIndex::cylinder(double x, double y, double radius, std::vector<int>& out) const {
  out.clear();
  const double r2 = radius * radius;
  for_each_span(x, y, radius, [&](std::size_t c0, std::size_t c1) {
    for (std::uint32_t k = cell_start_[c0]; k < cell_start_[c1 + 1]; ++k) {
      const double ex = q_[k].x() - x, ey = q_[k].y() - y;
      if (ex * ex + ey * ey <= r2) out.push_back(static_cast<int>(k));
    }
  });
}

void RayFrameIndex::ball(const Eigen::Vector3d& q_R, double radius, std::vector<int>& out) const {
  out.clear();
  const double r2 = radius * radius;
  for_each_span(q_R.x(), q_R.y(), radius, [&](std::size_t c0, std::size_t c1) {
    for (std::uint32_t k = cell_start_[c0]; k < cell_start_[c1 + 1]; ++k) {
      if ((q_[k] - q_R).squaredNorm() <= r2) out.push_back(static_cast<int>(k));
    }
  });
}

void RayFrameIndex::ball_ranked(const Eigen::Vector3d& q_R, double radius, std::uint64_t rank_limit,
                                std::vector<int>& out) const {
  out.clear();
  const double r2 = radius * radius;
  for_each_span(q_R.x(), q_R.y(), radius, [&](std::size_t c0, std::size_t c1) {
    for (std::size_t c = c0; c <= c1; ++c) {
      for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1] && rank(k) < rank_limit; ++k) {
        if ((q_[k] - q_R).squaredNorm() <= r2) out.push_back(static_cast<int>(k));
      }
    }
  });
}

double RayFrameIndex::ball_sample(const Eigen::Vector3d& q_R, double radius, std::size_t cap,
                                  std::vector<int>& out) const {
  constexpr double kRankRange = 4294967296.0;  // ranks are 32-bit
  // The rows' spans bound the ball's count from above (they hold the whole disc at any depth).
  std::size_t bound = 0;
  for_each_span(q_R.x(), q_R.y(), radius,
                [&](std::size_t c0, std::size_t c1) { bound += cell_start_[c1 + 1] - cell_start_[c0]; });
  if (bound <= 4 * cap) {
    // Cheap enough to gather the whole ball: keep the lowest-ranked share of it exactly.
    ball(q_R, radius, out);
    if (out.size() <= cap) return 1.0;
    const double all = static_cast<double>(out.size());
    const auto limit = static_cast<std::uint64_t>(static_cast<double>(cap) / all * kRankRange);
    out.erase(std::remove_if(out.begin(), out.end(), [&](int i) { return rank(static_cast<std::size_t>(i)) >= limit; }),
              out.end());
    return static_cast<double>(out.size()) / all;
  }
  // A dense ball: draw by rank without visiting the rest, from the share the bound allows,
  // widened once if the ball holds far fewer points than the bound (a second sheet across
  // the disc, a partly empty disc).
  double fraction = static_cast<double>(cap) / static_cast<double>(bound);
  ball_ranked(q_R, radius, static_cast<std::uint64_t>(fraction * kRankRange), out);
  if (out.size() < cap / 2) {
    fraction = std::min(1.0, fraction * static_cast<double>(cap) / static_cast<double>(std::max<std::size_t>(out.size(), 1)));
    ball_ranked(q_R, radius, static_cast<std::uint64_t>(fraction * kRankRange), out);
  }
  return fraction;
}

void RayFrameIndex::nearest(const Eigen::Vector3d& q_R, int k, double initial_radius,
                            std::vector<int>& out) const {
  const auto want = static_cast<std::size_t>(std::min<std::size_t>(static_cast<std::size_t>(k), q_.size()));
  double radius = initial_radius > 0 ? initial_radius : 1e-3;
  for (int attempt = 0; attempt < 60; ++attempt, radius *= 1.6) {
    ball(q_R, radius, out);
    if (out.size() >= want) break;
  }
  if (out.size() < want) {  // the ball never grew big enough: fall back to all points
    out.resize(q_.size());
    std::iota(out.begin(), out.end(), 0);
  }
  std::stable_sort(out.begin(), out.end(), [&](int a, int b) {
    return (q_[static_cast<std::size_t>(a)] - q_R).squaredNorm() < (q_[static_cast<std::size_t>(b)] - q_R).squaredNorm();
  });
  out.resize(want);
}

RayFrameIndex::NeighbourDistances RayFrameIndex::neighbour_distances(const Eigen::Vector3d& p, int k) const {
  // The 2D neighbours of a point contain its 3D neighbours unless the surface is seen edge-on
  // or layered; taking the best of 24 keeps the estimate close to the true 3D distances.
  constexpr std::size_t candidates = 24;
  thread_local std::vector<int> disc;
  double radius = cell_;
  for (int attempt = 0; attempt < 40; ++attempt, radius *= 1.5) {
    cylinder(p.x(), p.y(), radius, disc);
    if (disc.size() >= candidates || disc.size() == q_.size()) break;
  }
  const auto d2 = [&](int j) { return (q_[static_cast<std::size_t>(j)] - p).head<2>().squaredNorm(); };
  const std::size_t found = std::min(disc.size(), candidates);  // the point itself among them
  std::partial_sort(disc.begin(), disc.begin() + static_cast<std::ptrdiff_t>(found), disc.end(),
                    [&](int a, int b) { return d2(a) != d2(b) ? d2(a) < d2(b) : a < b; });
  std::vector<double> d;
  d.reserve(found);
  NeighbourDistances out{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  bool self_skipped = false;
  for (std::size_t j = 0; j < found; ++j) {
    const double dj = (q_[static_cast<std::size_t>(disc[j])] - p).norm();
    if (dj == 0 && !self_skipped) {
      self_skipped = true;
      continue;
    }
    d.push_back(dj);
    if (dj > 0) out.nearest = std::min(out.nearest, dj);
  }
  if (k >= 1 && static_cast<std::size_t>(k) <= d.size()) {
    std::nth_element(d.begin(), d.begin() + (k - 1), d.end());
    out.kth = d[static_cast<std::size_t>(k - 1)];
  }
  return out;
}

}  // namespace vbic::planning::detail
