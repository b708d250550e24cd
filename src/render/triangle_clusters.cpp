#include "triangle_clusters.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace vbic::render::detail {
namespace {

// Normals of a run stay within this of its first triangle's, so that its cone is narrow enough
// to lie wholly behind the silhouette for much of a closed mesh.
const double kMaxNormalSpread = std::cos(25.0 * std::numbers::pi / 180.0);
// Facing is trusted only when the camera is off every triangle's plane by this sine of the angle
// (≈ 1.1°), and a triangle's height is at least this share of its distance plus the coordinate
// scale: its projected height is then ≥ 6e-6 · f pixels, against a float error near 1e-4 px.
constexpr double kFacingMarginSine = 0.02;
constexpr double kMinHeightPerDistance = 3e-4;

struct Triangle {
  Eigen::Vector3d a, b, c, normal;
  double height = 0.0;  // twice the area over the longest edge; 0 when degenerate
};

Triangle triangle(const io::TriangleMesh& mesh, const Eigen::Vector3i& t) {
  Triangle tri;
  tri.a = mesh.positions[static_cast<std::size_t>(t[0])].cast<double>();
  tri.b = mesh.positions[static_cast<std::size_t>(t[1])].cast<double>();
  tri.c = mesh.positions[static_cast<std::size_t>(t[2])].cast<double>();
  const Eigen::Vector3d cross = (tri.b - tri.a).cross(tri.c - tri.a);
  const double twice_area = cross.norm();
  const double longest = std::max({(tri.b - tri.a).norm(), (tri.c - tri.b).norm(), (tri.a - tri.c).norm()});
  if (twice_area > 0.0 && longest > 0.0 && std::isfinite(twice_area)) {
    tri.normal = cross / twice_area;
    tri.height = twice_area / longest;
  } else {
    tri.normal = Eigen::Vector3d::Zero();
  }
  return tri;
}

// Bounding sphere (box centre, farthest vertex) and normal cone of triangles [first, first + count).
TriangleCluster finish(const io::TriangleMesh& mesh, int first, int count) {
  TriangleCluster cluster;
  cluster.first_triangle = first;
  cluster.triangle_count = count;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo, normal_sum = Eigen::Vector3d::Zero();
  bool degenerate = false;
  double min_height = kInf;
  std::vector<Triangle> triangles;
  triangles.reserve(static_cast<std::size_t>(count));
  for (int i = first; i < first + count; ++i) {
    triangles.push_back(triangle(mesh, mesh.triangles[static_cast<std::size_t>(i)]));
    const Triangle& t = triangles.back();
    for (const Eigen::Vector3d& p : {t.a, t.b, t.c}) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    degenerate = degenerate || t.height <= 0.0;
    min_height = std::min(min_height, t.height);
    normal_sum += t.normal;
  }
  cluster.centre_T = 0.5 * (lo + hi);
  for (const Triangle& t : triangles) {
    for (const Eigen::Vector3d& p : {t.a, t.b, t.c}) cluster.radius = std::max(cluster.radius, (p - cluster.centre_T).norm());
  }
  cluster.radius *= 1.0 + 1e-9;
  cluster.min_height = min_height;
  if (degenerate || !(normal_sum.norm() > 0.0)) return cluster;
  cluster.cone_axis_T = normal_sum.normalized();
  cluster.cone_cos = 1.0;
  for (const Triangle& t : triangles) cluster.cone_cos = std::min(cluster.cone_cos, t.normal.dot(cluster.cone_axis_T));
  cluster.cone_cos = std::max(cluster.cone_cos - 1e-9, -1.0);  // rounding of the axis
  cluster.cone_sin = std::sqrt(std::max(0.0, 1.0 - cluster.cone_cos * cluster.cone_cos));
  // Half-angles beyond 60° are never behind the silhouette for long; not worth the risk.
  cluster.facing_known = cluster.cone_cos >= 0.5;
  return cluster;
}

}  // namespace

std::vector<TriangleCluster> make_triangle_clusters(const io::TriangleMesh& mesh, int max_triangles) {
  std::vector<TriangleCluster> clusters;
  if (mesh.triangles.empty()) return clusters;
  Eigen::Vector3f lo = mesh.positions.front(), hi = lo;
  for (const Eigen::Vector3f& p : mesh.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Runs stay within a tenth of the mesh's size of where they start: compact enough to leave
  // the view as a whole.
  const double max_reach = 0.1 * static_cast<double>((hi - lo).norm());
  const auto count = static_cast<int>(mesh.triangles.size());
  int first = 0;
  Triangle start = triangle(mesh, mesh.triangles.front());
  for (int i = 1; i < count; ++i) {
    const Triangle t = triangle(mesh, mesh.triangles[static_cast<std::size_t>(i)]);
    const Eigen::Vector3d start_centre = (start.a + start.b + start.c) / 3.0;
    const bool full = i - first >= max_triangles;
    const bool far = std::max({(t.a - start_centre).norm(), (t.b - start_centre).norm(), (t.c - start_centre).norm()}) > max_reach;
    // Degenerate triangles go together: they make their run's facing unknown.
    const bool kind_changes = (t.height > 0.0) != (start.height > 0.0);
    const bool turns = start.height > 0.0 && t.height > 0.0 && t.normal.dot(start.normal) < kMaxNormalSpread;
    if (!(full || far || kind_changes || turns)) continue;
    clusters.push_back(finish(mesh, first, i - first));
    first = i;
    start = t;
  }
  clusters.push_back(finish(mesh, first, count - first));
  return clusters;
}

bool outside_view(const TriangleCluster& cluster, const Eigen::Vector3d& centre_C, const geometry::PinholeIntrinsics& K,
                  const ClipRange& clip) {
  const Eigen::Vector3d& c = centre_C;
  // Far beyond the driver's float error, and a sphere a hair too big costs nothing.
  const double r = cluster.radius + 1e-4 * (c.norm() + cluster.radius) + 1e-9;
  if (c.z() + r < clip.near_m || c.z() - r > clip.far_m) return true;
  // The side planes through the camera centre and the image's outer pixel edges, u = −½ and
  // u = W − ½ (v likewise), with inward unit normals.
  const auto beyond = [&](double a, double b, double x) {  // plane a·x + b·z ≥ 0 inside
    return (a * x + b * c.z()) / std::hypot(a, b) < -r;
  };
  return beyond(K.fx, K.cx + 0.5, c.x()) || beyond(-K.fx, K.width - 0.5 - K.cx, c.x()) ||
         beyond(K.fy, K.cy + 0.5, c.y()) || beyond(-K.fy, K.height - 0.5 - K.cy, c.y());
}

bool faces_away(const TriangleCluster& cluster, const Eigen::Vector3d& eye_T, double coordinate_scale_m) {
  if (!cluster.facing_known) return false;
  const Eigen::Vector3d d = cluster.centre_T - eye_T;  // eye to the sphere's centre
  const double L = d.norm();
  const double reach = L + cluster.radius;  // bounds the eye's distance to every point of the run
  if (!(L > 0.0) || cluster.min_height < kMinHeightPerDistance * (reach + coordinate_scale_m)) return false;
  // A triangle with unit normal n through a point p of the sphere faces away when
  // n·(p − eye) > 0, and n·(p − eye) ≥ n·d − radius ≥ L cos(θ + α) − radius over the cone
  // (θ: angle of d to the axis, α: the half-angle). Ask for a margin of kFacingMarginSine · reach.
  const double cos_theta = std::clamp(cluster.cone_axis_T.dot(d) / L, -1.0, 1.0);
  const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
  const double cos_sum = cos_theta * cluster.cone_cos - sin_theta * cluster.cone_sin;
  return L * cos_sum - cluster.radius > kFacingMarginSine * reach;
}

}  // namespace vbic::render::detail
