#include "ray_frame_index.hpp"

#include <Eigen/Geometry>
#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace vbic::planning::detail {
namespace {

// nanoflann's dataset adaptor over the (x, y) of the ray-frame points.
struct XYAdaptor {
  const std::vector<Eigen::Vector3d>* q;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return q->size(); }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*q)[i][static_cast<int>(dim)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox& /*bb*/) const { return false; }
};

using Tree2 = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, XYAdaptor>,
                                                  XYAdaptor, 2, int>;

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

}  // namespace

struct RayFrameIndex::Tree {
  XYAdaptor adaptor;
  Tree2 tree;
  explicit Tree(const std::vector<Eigen::Vector3d>& q)
      : adaptor{&q}, tree(2, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    tree.buildIndex();
  }
};

RayFrameIndex::RayFrameIndex(const geometry::PointCloud& cloud, const Eigen::Vector3d& direction)
    : R_RW_(ray_frame_rotation(direction)) {
  q_.resize(cloud.points.size());
  for (std::size_t i = 0; i < q_.size(); ++i) q_[i] = R_RW_ * cloud.points[i];
  tree_ = std::make_unique<Tree>(q_);
}

RayFrameIndex::~RayFrameIndex() = default;

void RayFrameIndex::cylinder(double x, double y, double radius, std::vector<int>& out) const {
  out.clear();
  thread_local std::vector<std::pair<int, double>> hits;
  hits.clear();
  const double query[2] = {x, y};
  nanoflann::RadiusResultSet<double, int> result(radius * radius, hits);
  tree_->tree.findNeighbors(result, query, nanoflann::SearchParams(32, 0.0F, false));
  out.reserve(hits.size());
  for (const auto& h : hits) out.push_back(h.first);
  std::sort(out.begin(), out.end());  // deterministic order, independent of the tree layout
}

void RayFrameIndex::ball(const Eigen::Vector3d& q_R, double radius, std::vector<int>& out) const {
  cylinder(q_R.x(), q_R.y(), radius, out);
  const double r2 = radius * radius;
  out.erase(std::remove_if(out.begin(), out.end(),
                           [&](int i) { return (q_[static_cast<std::size_t>(i)] - q_R).squaredNorm() > r2; }),
            out.end());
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
    for (std::size_t i = 0; i < q_.size(); ++i) out[i] = static_cast<int>(i);
  }
  std::stable_sort(out.begin(), out.end(), [&](int a, int b) {
    return (q_[static_cast<std::size_t>(a)] - q_R).squaredNorm() < (q_[static_cast<std::size_t>(b)] - q_R).squaredNorm();
  });
  out.resize(want);
}

RayFrameIndex::NeighbourDistances RayFrameIndex::neighbour_distances(int i, int k) const {
  // The 2D neighbours of a point contain its 3D neighbours unless the surface is seen edge-on
  // or layered; taking the best of 24 keeps the estimate close to the true 3D distances.
  constexpr std::size_t candidates = 24;
  int idx[candidates];
  double d2[candidates];
  const Eigen::Vector3d& p = q_[static_cast<std::size_t>(i)];
  const double query[2] = {p.x(), p.y()};
  const std::size_t found = tree_->tree.knnSearch(query, candidates, idx, d2);
  std::vector<double> d;
  d.reserve(found);
  NeighbourDistances out{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  for (std::size_t j = 0; j < found; ++j) {
    if (idx[j] == i) continue;
    d.push_back((q_[static_cast<std::size_t>(idx[j])] - p).norm());
    if (d.back() > 0) out.nearest = std::min(out.nearest, d.back());
  }
  if (k >= 1 && static_cast<std::size_t>(k) <= d.size()) {
    std::nth_element(d.begin(), d.begin() + (k - 1), d.end());
    out.kth = d[static_cast<std::size_t>(k - 1)];
  }
  return out;
}

}  // namespace vbic::planning::detail
