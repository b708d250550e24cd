#include "vbic/geometry/triangle_bvh.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

namespace vbic::geometry {
namespace {

// Why pruning by boxes cannot change the answer. A node is skipped only when its box is
// farther from p than the best distance found so far, with a relative margin, so that every
// triangle in it would compute a strictly larger distance: then neither the least distance nor
// the lowest index among equals can change. That needs each triangle's computed closest point
// inside the triangle's box. Exactly it lies in the triangle; rounding moves it by a few ulps of
// the coordinates (vertex and edge regions) or, in the face region, by the error of the
// barycentric weights, which grows as the triangle thins. Hence: every box is grown by
// kPadEdge of the triangle's longest edge plus kPadCoordinate of its largest coordinate, the
// margin is kPruneMargin, and slivers (area below kSliverArea of the longest edge squared,
// where the weights' error could exceed the growth) stay out of the tree and are tested on
// every query, as brute force would.
constexpr double kPadEdge = 1e-9;
constexpr double kPadCoordinate = 1e-12;
constexpr double kPruneMargin = 1e-9;
constexpr double kSliverArea = 1e-3;
// Leaves of 8 measured best (against 2 and 4) on the bundled targets: fewer nodes to miss in the
// cache, and each triangle's own box spares most exact tests.
constexpr std::uint32_t kLeafSize = 8;
constexpr int kMaxDepth = 64;  // the stack holds at most one entry per level, and halving 2^31 triangles takes 31

template <class Box>
double box_distance_sq(const Eigen::Vector3d& p, const Box& b) {
  double d2 = 0;
  for (int i = 0; i < 3; ++i) {
    const double g = std::max({static_cast<double>(b.lo[i]) - p[i], 0.0, p[i] - static_cast<double>(b.hi[i])});
    d2 += g * g;
  }
  return d2;
}

template <class Box>
Box outward(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Box b;
  for (int i = 0; i < 3; ++i) {
    b.lo[i] = static_cast<float>(lo[i]);
    if (static_cast<double>(b.lo[i]) > lo[i]) b.lo[i] = std::nextafter(b.lo[i], -INFINITY);
    b.hi[i] = static_cast<float>(hi[i]);
    if (static_cast<double>(b.hi[i]) < hi[i]) b.hi[i] = std::nextafter(b.hi[i], INFINITY);
  }
  return b;
}

bool better(const TriangleHit& h, std::size_t index, const TriangleHit& best) {
  return h.distance < best.distance || (h.distance == best.distance && index < best.triangle);
}

// Queries farther out than this would square into infinity (|p|² overflows near 1.3e154): every
// distance is then +inf, and the hierarchy and the loop would disagree on which triangle is
// "closest". Far below that, and far beyond the triangles' own bound, every answer is exact.
constexpr double kMaxQueryCoordinate_m = 1e150;

bool query_ok(const Eigen::Vector3d& p) { return p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxQueryCoordinate_m; }

void check_point(const Eigen::Vector3d& p, const char* what) {
  if (!query_ok(p)) {
    throw std::invalid_argument(std::string(what) + ": point must be finite and within ±1e+150 m (squared distances "
                                "overflow beyond)");
  }
}

}  // namespace

Eigen::Vector3d closest_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denominator = 1.0 / (va + vb + vc);
  const double v = vb * denominator, w = vc * denominator;
  return {1 - v - w, v, w};
}

TriangleHit closest_on_triangle(const Eigen::Vector3d& p, const Triangle3& t) {
  TriangleHit h;
  h.barycentric = closest_barycentric(p, t.a, t.b, t.c);
  const Eigen::Vector3d& w = h.barycentric;
  h.point = w[0] * t.a + w[1] * t.b + w[2] * t.c;
  h.distance = (p - h.point).norm();
  return h;
}

TriangleHit closest_brute_force(std::span<const Triangle3> triangles, const Eigen::Vector3d& p) {
  check_point(p, "closest_brute_force");
  TriangleHit best;
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const TriangleHit h = closest_on_triangle(p, triangles[i]);
    if (h.distance < best.distance) {
      best = h;
      best.triangle = i;
    }
  }
  return best;
}

TriangleBvh::TriangleBvh(std::vector<Triangle3> triangles) {
  if (triangles.empty()) throw std::invalid_argument("TriangleBvh: no triangles");
  if (triangles.size() > (std::size_t{1} << 31)) throw std::invalid_argument("TriangleBvh: more than 2^31 triangles");
  const auto n = static_cast<std::uint32_t>(triangles.size());
  std::vector<Eigen::Vector3d> centroids(n), lo(n), hi(n);
  order_.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const Triangle3& t = triangles[i];
    for (const Eigen::Vector3d* v : {&t.a, &t.b, &t.c}) {
      if (!v->allFinite() || v->cwiseAbs().maxCoeff() > kMaxCoordinate_m) {
        throw std::invalid_argument("TriangleBvh: triangle " + std::to_string(i) +
                                    " has a corner that is not finite or beyond ±1e6 m");
      }
    }
    const double edge = std::max({(t.b - t.a).norm(), (t.c - t.b).norm(), (t.a - t.c).norm()});
    const double coordinate = std::max({t.a.cwiseAbs().maxCoeff(), t.b.cwiseAbs().maxCoeff(), t.c.cwiseAbs().maxCoeff()});
    // A repeated corner is safe: its closest point is then a corner, a point of the edge, or NaN.
    const bool repeated = t.a == t.b || t.b == t.c || t.c == t.a;
    if (!repeated && (t.b - t.a).cross(t.c - t.a).norm() < kSliverArea * edge * edge) {
      slivers_.push_back(i);
      sliver_triangles_.push_back(t);
      continue;
    }
    const double pad = kPadEdge * edge + kPadCoordinate * coordinate;
    lo[i] = t.a.cwiseMin(t.b).cwiseMin(t.c).array() - pad;
    hi[i] = t.a.cwiseMax(t.b).cwiseMax(t.c).array() + pad;
    centroids[i] = (t.a + t.b + t.c) / 3.0;
    order_.push_back(i);
  }
  if (!order_.empty()) {
    nodes_.reserve(2 * order_.size() / kLeafSize + 1);
    build(0, static_cast<std::uint32_t>(order_.size()), centroids, lo, hi);
  }
  leaf_triangles_.reserve(order_.size());
  leaf_boxes_.reserve(order_.size());
  for (const std::uint32_t i : order_) {
    leaf_triangles_.push_back(triangles[i]);
    leaf_boxes_.push_back(outward<Box>(lo[i], hi[i]));
  }
}

// Median split of the centroids along the longest axis of their box: balanced, so the depth
// stays within kMaxDepth whatever the mesh, and good enough for closest-point queries.
std::uint32_t TriangleBvh::build(std::uint32_t begin, std::uint32_t end, const std::vector<Eigen::Vector3d>& centroids,
                                 const std::vector<Eigen::Vector3d>& lo,
                                 const std::vector<Eigen::Vector3d>& hi) {
  const auto self = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Node node;
  Eigen::Vector3d b_lo = lo[order_[begin]], b_hi = hi[order_[begin]];
  Eigen::Vector3d c_lo = centroids[order_[begin]], c_hi = c_lo;
  for (std::uint32_t k = begin + 1; k < end; ++k) {
    const std::uint32_t i = order_[k];
    b_lo = b_lo.cwiseMin(lo[i]);
    b_hi = b_hi.cwiseMax(hi[i]);
    c_lo = c_lo.cwiseMin(centroids[i]);
    c_hi = c_hi.cwiseMax(centroids[i]);
  }
  node.box = outward<Box>(b_lo, b_hi);
  if (end - begin <= kLeafSize) {
    node.first_or_second = begin;
    node.count = end - begin;
    nodes_[self] = node;
    return self;
  }
  int axis = 0;
  (c_hi - c_lo).maxCoeff(&axis);
  const std::uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](std::uint32_t x, std::uint32_t y) { return centroids[x][axis] < centroids[y][axis]; });
  build(begin, mid, centroids, lo, hi);
  node.first_or_second = build(mid, end, centroids, lo, hi);
  nodes_[self] = node;
  return self;
}

void TriangleBvh::closest_in_tree(const Eigen::Vector3d& p, TriangleHit& best) const {
  if (nodes_.empty()) return;
  // The squared distance beyond which a box cannot hold a triangle at least as close as best.
  double limit = best.distance * best.distance * (1 + kPruneMargin);
  struct Entry {
    std::uint32_t node;
    double d2;
  };
  std::array<Entry, kMaxDepth> stack;
  int top = 0;
  std::uint32_t at = 0;
  if (box_distance_sq(p, nodes_[0].box) > limit) return;
  for (;;) {
    const Node& node = nodes_[at];
    if (node.count > 0) {
      for (std::uint32_t k = node.first_or_second; k < node.first_or_second + node.count; ++k) {
        // The triangle's own box first: a few operations against the forty of the exact test.
        if (box_distance_sq(p, leaf_boxes_[k]) > limit) continue;
        const TriangleHit h = closest_on_triangle(p, leaf_triangles_[k]);
        if (better(h, order_[k], best)) {
          best = h;
          best.triangle = order_[k];
          limit = best.distance * best.distance * (1 + kPruneMargin);
        }
      }
    } else {
      // Down the nearer child at once, the farther one kept for later: the best tightens early.
      std::uint32_t near = at + 1, far = node.first_or_second;
      double d_near = box_distance_sq(p, nodes_[near].box), d_far = box_distance_sq(p, nodes_[far].box);
      if (d_far < d_near) {
        std::swap(near, far);
        std::swap(d_near, d_far);
      }
      if (d_near <= limit) {
        if (d_far <= limit) stack[top++] = {far, d_far};
        at = near;
        continue;
      }
    }
    // Back to the nearest box kept that may still hold a closer triangle.
    while (top > 0 && stack[top - 1].d2 > limit) --top;
    if (top == 0) return;
    at = stack[--top].node;
  }
}

TriangleHit TriangleBvh::closest(const Eigen::Vector3d& p) const {
  check_point(p, "TriangleBvh::closest");
  TriangleHit best;
  for (std::size_t k = 0; k < slivers_.size(); ++k) {
    const TriangleHit h = closest_on_triangle(p, sliver_triangles_[k]);
    if (better(h, slivers_[k], best)) {
      best = h;
      best.triangle = slivers_[k];
    }
  }
  closest_in_tree(p, best);
  return best;
}

std::vector<TriangleHit> TriangleBvh::closest(std::span<const Eigen::Vector3d> points, int threads) const {
  if (threads < 1 || threads > 64) throw std::invalid_argument("TriangleBvh::closest: threads must be 1 to 64");
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!query_ok(points[i])) {
      throw std::invalid_argument("TriangleBvh::closest: point " + std::to_string(i) +
                                  " is not finite or beyond ±1e+150 m (squared distances overflow beyond)");
    }
  }
  std::vector<TriangleHit> hits(points.size());
  const auto run = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) hits[i] = closest(points[i]);
  };
  // Threads cost tens of microseconds to start: not worth it for a few thousand queries.
  const std::size_t shares = std::min<std::size_t>(static_cast<std::size_t>(threads), points.size() / 2048 + 1);
  if (shares <= 1) {
    run(0, points.size());
    return hits;
  }
  std::vector<std::jthread> workers;
  const std::size_t step = (points.size() + shares - 1) / shares;
  for (std::size_t s = 1; s < shares; ++s) {
    workers.emplace_back(run, s * step, std::min(points.size(), (s + 1) * step));
  }
  run(0, std::min(points.size(), step));
  for (std::jthread& w : workers) w.join();  // before hits may be moved out
  return hits;
}

}  // namespace vbic::geometry
