#pragma once
/// \file
/// Exact closest points on a triangle soup, through a bounding-volume hierarchy of axis-aligned
/// boxes. The answer is the one a loop over every triangle gives: the least distance as
/// `closest_on_triangle` computes it, and of the triangles at that very distance the one of
/// lowest index. The hierarchy only decides which triangles need not be looked at.

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace vbic::geometry {

/// A triangle's corners, in the order that gives its barycentric weights their meaning.
struct Triangle3 {
  Eigen::Vector3d a, b, c;
};

/// The closest point of one triangle, or of a whole soup.
struct TriangleHit {
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::size_t triangle = kNone;                               ///< index into the soup; kNone: no distance (all degenerate)
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();      ///< weights of a, b, c
  Eigen::Vector3d point = Eigen::Vector3d::Zero();            ///< w_a a + w_b b + w_c c
  double distance = std::numeric_limits<double>::infinity();  ///< |p - point|
};

/// Closest point on triangle abc to p, as barycentric weights of a, b, c (Ericson, Real-Time
/// Collision Detection, 5.1.5: Voronoi regions of the vertices, edges and face). For a
/// degenerate triangle the weights may be NaN. Inputs are not checked: this is the inner loop.
[[nodiscard]] Eigen::Vector3d closest_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// The closest point on `t` to p and its distance, with `triangle` left kNone. Every closest
/// point in this library is computed here, so that the hierarchy and the brute-force loop agree
/// to the last bit. Inputs are not checked: this is the inner loop.
[[nodiscard]] TriangleHit closest_on_triangle(const Eigen::Vector3d& p, const Triangle3& t);

/// The reference the hierarchy is tested against: every triangle in index order, keeping the
/// first at the least distance (a NaN distance, from a degenerate triangle, is never kept).
/// No triangles: kNone. Throws std::invalid_argument for a point that is not finite or beyond
/// ±1e150 m (where squared distances overflow).
[[nodiscard]] TriangleHit closest_brute_force(std::span<const Triangle3> triangles, const Eigen::Vector3d& p);

class TriangleBvh {
 public:
  /// Throws std::invalid_argument for no triangles, a non-finite corner, a coordinate beyond
  /// ±1e6 m (kMaxCoordinate_m of point_cloud.hpp) or more than 2^31 triangles.
  explicit TriangleBvh(std::vector<Triangle3> triangles);

  /// Equal, field by field and bit by bit, to closest_brute_force over the triangles given.
  /// Throws std::invalid_argument for a point that is not finite or beyond ±1e150 m.
  [[nodiscard]] TriangleHit closest(const Eigen::Vector3d& p) const;

  /// `closest` of every point, in order, on up to `threads` threads (1 to 64; each takes a
  /// contiguous share, so the answer does not depend on the count). Throws
  /// std::invalid_argument for a bad thread count or a point that is not finite or beyond
  /// ±1e150 m (naming its index).
  [[nodiscard]] std::vector<TriangleHit> closest(std::span<const Eigen::Vector3d> points, int threads = 1) const;

  [[nodiscard]] std::size_t size() const { return order_.size(); }
  /// Nodes of the hierarchy, and the slivers kept out of it (for tests and benchmarks).
  [[nodiscard]] std::size_t node_count() const { return nodes_.size(); }
  [[nodiscard]] std::size_t sliver_count() const { return slivers_.size(); }

 private:
  // Boxes in float, rounded outwards (so they still hold the double boxes): half the memory,
  // and the queries' cost is mostly cache misses on nodes.
  struct Box {
    float lo[3], hi[3];
  };
  // An inner node's children are nodes_[self + 1] and nodes_[second]; a leaf holds
  // leaf_triangles_[first, first + count).
  struct alignas(32) Node {
    Box box;
    std::uint32_t first_or_second = 0;
    std::uint32_t count = 0;  // 0 for an inner node
  };
  std::uint32_t build(std::uint32_t begin, std::uint32_t end, const std::vector<Eigen::Vector3d>& centroids,
                      const std::vector<Eigen::Vector3d>& lo, const std::vector<Eigen::Vector3d>& hi);
  void closest_in_tree(const Eigen::Vector3d& p, TriangleHit& best) const;

  std::vector<Triangle3> leaf_triangles_;  // in leaf order, for locality
  std::vector<Box> leaf_boxes_;            // each leaf triangle's own (grown) box
  std::vector<std::uint32_t> order_;       // leaf_triangles_[k] is triangle order_[k] of the soup
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> slivers_;     // soup indices tested on every query (see .cpp)
  std::vector<Triangle3> sliver_triangles_;
};

}  // namespace vbic::geometry
