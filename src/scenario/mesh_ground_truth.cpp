#include "vbic/scenario/mesh_ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vbic::scenario {

MeshGroundTruth::MeshGroundTruth(const io::TriangleMesh& mesh, const geometry::Posed& X_WT) {
  mesh.validate();
  if (!X_WT.matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(X_WT.linear()))) {
    throw std::invalid_argument("MeshGroundTruth: X_WT must be a finite rigid motion");
  }
  const bool has_normals = mesh.normals.size() == mesh.positions.size();
  triangles_.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& f : mesh.triangles) {
    Triangle t;
    t.a = X_WT * mesh.positions[f[0]].cast<double>();
    t.b = X_WT * mesh.positions[f[1]].cast<double>();
    t.c = X_WT * mesh.positions[f[2]].cast<double>();
    const Eigen::Vector3d face = (t.b - t.a).cross(t.c - t.a).normalized();
    if (has_normals) {
      t.na = X_WT.linear() * mesh.normals[f[0]].cast<double>();
      t.nb = X_WT.linear() * mesh.normals[f[1]].cast<double>();
      t.nc = X_WT.linear() * mesh.normals[f[2]].cast<double>();
    } else {
      t.na = t.nb = t.nc = face;
    }
    t.centre = (t.a + t.b + t.c) / 3.0;
    t.radius = std::max({(t.a - t.centre).norm(), (t.b - t.centre).norm(), (t.c - t.centre).norm()});
    triangles_.push_back(t);
  }
  std::vector<geometry::Triangle3> soup;
  soup.reserve(triangles_.size());
  for (const Triangle& t : triangles_) soup.push_back({t.a, t.b, t.c});
  bvh_ = std::make_unique<geometry::TriangleBvh>(std::move(soup));
}

ClosestPoint MeshGroundTruth::from_hit(const geometry::TriangleHit& hit) const {
  ClosestPoint c;
  c.distance_m = hit.distance;
  if (hit.triangle == geometry::TriangleHit::kNone) return c;  // only degenerate triangles: as the loop did
  const Triangle& t = triangles_[hit.triangle];
  const Eigen::Vector3d& w = hit.barycentric;
  c.p_W = hit.point;
  c.n_W = (w[0] * t.na + w[1] * t.nb + w[2] * t.nc).normalized();
  return c;
}

ClosestPoint MeshGroundTruth::closest(const Eigen::Vector3d& p_W) const {
  if (!p_W.allFinite()) throw std::invalid_argument("MeshGroundTruth::closest: point must be finite");
  return from_hit(bvh_->closest(p_W));
}

std::vector<ClosestPoint> MeshGroundTruth::closest(std::span<const Eigen::Vector3d> p_W, int threads) const {
  const std::vector<geometry::TriangleHit> hits = bvh_->closest(p_W, threads);
  std::vector<ClosestPoint> out;
  out.reserve(hits.size());
  for (const geometry::TriangleHit& h : hits) out.push_back(from_hit(h));
  return out;
}

ClosestPoint MeshGroundTruth::closest_brute_force(const Eigen::Vector3d& p_W) const {
  if (!p_W.allFinite()) throw std::invalid_argument("MeshGroundTruth::closest_brute_force: point must be finite");
  ClosestPoint best;
  best.distance_m = std::numeric_limits<double>::infinity();
  for (const Triangle& t : triangles_) {
    if ((p_W - t.centre).norm() - t.radius >= best.distance_m) continue;  // cannot be closer
    const Eigen::Vector3d w = geometry::closest_barycentric(p_W, t.a, t.b, t.c);
    const Eigen::Vector3d q = w[0] * t.a + w[1] * t.b + w[2] * t.c;
    const double d = (p_W - q).norm();
    if (d < best.distance_m) {
      best.distance_m = d;
      best.p_W = q;
      best.n_W = (w[0] * t.na + w[1] * t.nb + w[2] * t.nc).normalized();
    }
  }
  return best;
}

}  // namespace vbic::scenario
