#include "vbic/scenario/mesh_ground_truth.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace vbic::scenario {
namespace {

// Closest point on triangle abc to p, as barycentric weights (Ericson, Real-Time Collision
// Detection, 5.1.5: Voronoi regions of vertices, edges and the face).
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

}  // namespace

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
}

ClosestPoint MeshGroundTruth::closest(const Eigen::Vector3d& p_W) const {
  if (!p_W.allFinite()) throw std::invalid_argument("MeshGroundTruth::closest: point must be finite");
  ClosestPoint best;
  best.distance_m = std::numeric_limits<double>::infinity();
  for (const Triangle& t : triangles_) {
    if ((p_W - t.centre).norm() - t.radius >= best.distance_m) continue;  // cannot be closer
    const Eigen::Vector3d w = closest_barycentric(p_W, t.a, t.b, t.c);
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
