#pragma once
// Rendered scan sequences of the bundled targets and their ground truth, shared by the
// perception tests: an arc of camera poses around a target, stereo or RGB-D frames rendered
// in-process, the closest distance of map points to the true mesh, and the trajectory error.

#include "vbic/geometry/pinhole_camera.hpp"
#include "vbic/io/scene_file.hpp"
#include "vbic/io/triangle_mesh.hpp"
#include "vbic/perception/feature_mapper.hpp"
#include "vbic/render/camera_rig.hpp"
#include "vbic/render/osmesa_renderer.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <unordered_map>
#include <vector>

namespace vbic::perception::testing {

// Camera poses on a horizontal arc of `sweep_deg` around the vertical through `p_W_centre`, at
// `distance_m` from it, starting from the direction `towards_W` (rotated about world z), with a
// gentle vertical wave so that the motion is not planar; all looking at the centre.
inline std::vector<geometry::Posed> arc_poses(const Eigen::Vector3d& p_W_centre, const Eigen::Vector3d& towards_W,
                                              double distance_m, double sweep_deg, int frames) {
  std::vector<geometry::Posed> poses;
  const Eigen::Vector3d dir = towards_W.normalized();
  for (int i = 0; i < frames; ++i) {
    const double s = frames > 1 ? static_cast<double>(i) / (frames - 1) : 0.0;
    const double a = (s - 0.5) * sweep_deg * std::numbers::pi / 180.0;
    const Eigen::Vector3d d = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) * dir;
    const Eigen::Vector3d p_WC = p_W_centre + distance_m * d + Eigen::Vector3d(0, 0, 0.08 * std::sin(2.0 * std::numbers::pi * s));
    poses.push_back(geometry::look_at_camera_pose(p_WC, p_W_centre));
  }
  return poses;
}

struct SceneData {
  std::unique_ptr<render::Renderer> renderer;
  std::vector<io::TriangleMesh> meshes;   // in W
};

inline SceneData load_scene(const std::string& name) {
  const io::SceneDescription scene = io::load_scene_file("data/scenes/" + name + ".yaml");
  render::RendererParams params;
  params.background_rgb = scene.background_rgb;
  params.light.direction_W = scene.light.direction_W;
  params.light.ambient_rgb = Eigen::Vector3f::Constant(static_cast<float>(scene.light.ambient));
  params.light.diffuse_rgb = Eigen::Vector3f::Constant(static_cast<float>(scene.light.diffuse));
  SceneData out;
  out.renderer = render::make_osmesa_renderer(params);
  for (const io::SceneTarget& t : scene.targets) {
    io::TriangleMesh mesh = io::load_mesh(t.mesh);
    (void)out.renderer->add_mesh(mesh, t.X_WT);
    for (auto& p : mesh.positions) p = (t.X_WT * p.cast<double>()).cast<float>();
    out.meshes.push_back(std::move(mesh));
  }
  return out;
}

// Distance from points to the closest triangle of a mesh, exact up to `max_distance_m` (+∞ beyond):
// triangles are hashed into a voxel grid by their bounding box grown by max_distance_m.
class MeshDistance {
 public:
  explicit MeshDistance(const io::TriangleMesh& mesh, double max_distance_m = 0.02)
      : mesh_(&mesh), cell_(max_distance_m), max_(max_distance_m) {
    for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max()), hi = -lo;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d p = mesh.positions[static_cast<std::size_t>(mesh.triangles[t][k])].cast<double>();
        lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      }
      const Eigen::Vector3i a = key(lo.array() - max_), b = key(hi.array() + max_);
      for (int x = a.x(); x <= b.x(); ++x)
        for (int y = a.y(); y <= b.y(); ++y)
          for (int z = a.z(); z <= b.z(); ++z) grid_[hash({x, y, z})].push_back(t);
    }
  }

  [[nodiscard]] double distance(const Eigen::Vector3d& p) const {
    const auto it = grid_.find(hash(key(p)));
    double best = std::numeric_limits<double>::infinity();
    if (it == grid_.end()) return best;
    for (const int t : it->second) {
      const auto& tri = mesh_->triangles[static_cast<std::size_t>(t)];
      const Eigen::Vector3d q = closest_on_triangle(p, vertex(tri[0]), vertex(tri[1]), vertex(tri[2]));
      best = std::min(best, (p - q).norm());
    }
    return best <= max_ ? best : std::numeric_limits<double>::infinity();
  }

  // Ericson, Real-Time Collision Detection, 5.1.5.
  static Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                             const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return a;
    const Eigen::Vector3d bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
    const Eigen::Vector3d cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
    const double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
  }

 private:
  [[nodiscard]] Eigen::Vector3d vertex(int i) const { return mesh_->positions[static_cast<std::size_t>(i)].cast<double>(); }
  [[nodiscard]] Eigen::Vector3i key(const Eigen::Vector3d& p) const {
    return (p / cell_).array().floor().cast<int>();
  }
  static long long hash(const Eigen::Vector3i& k) {
    return (static_cast<long long>(k.x()) * 73856093LL) ^ (static_cast<long long>(k.y()) * 19349663LL) ^
           (static_cast<long long>(k.z()) * 83492791LL);
  }
  const io::TriangleMesh* mesh_;
  double cell_, max_;
  std::unordered_map<long long, std::vector<int>> grid_;
};

struct ScanMetrics {
  int frames = 0, frames_ok = 0, frames_lost = 0, keyframes = 0, points = 0;
  double ate_rmse_m = std::numeric_limits<double>::quiet_NaN();
  double ate_aligned_rmse_m = std::numeric_limits<double>::quiet_NaN();
  double max_position_error_m = 0.0;
  double median_map_error_m = std::numeric_limits<double>::quiet_NaN();
  double fraction_within_1cm = 0.0;
  double seconds_per_frame = 0.0;
};

// Trajectory and map errors of a finished mapper against the true camera poses X_WC (frame i of
// the mapper is truth i) and the true meshes in W. The map frame M is the first camera's.
inline ScanMetrics evaluate(const FeatureMapper& mapper, const std::vector<geometry::Posed>& truth_X_WC,
                            const std::vector<io::TriangleMesh>& meshes_W) {
  ScanMetrics m;
  const std::vector<TrajectoryPose> trajectory = mapper.trajectory();
  m.frames = static_cast<int>(trajectory.size());
  m.keyframes = static_cast<int>(mapper.keyframes().size());
  const geometry::Posed X_WM = truth_X_WC.front();
  Eigen::Matrix3Xd est(3, 0), gt(3, 0);
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    if (trajectory[i].status == TrackingStatus::lost) ++m.frames_lost;
    if (trajectory[i].status != TrackingStatus::ok) continue;
    ++m.frames_ok;
    const Eigen::Vector3d p_true = (X_WM.inverse() * truth_X_WC[i]).translation();
    const Eigen::Vector3d p_est = trajectory[i].X_MC.translation();
    sum_sq += (p_est - p_true).squaredNorm();
    m.max_position_error_m = std::max(m.max_position_error_m, (p_est - p_true).norm());
    est.conservativeResize(3, est.cols() + 1), gt.conservativeResize(3, gt.cols() + 1);
    est.col(est.cols() - 1) = p_est, gt.col(gt.cols() - 1) = p_true;
  }
  if (m.frames_ok > 0) m.ate_rmse_m = std::sqrt(sum_sq / m.frames_ok);
  if (m.frames_ok >= 3) {
    const Eigen::Matrix4d T = Eigen::umeyama(est, gt, false);
    const Eigen::Matrix3Xd aligned = (T.topLeftCorner<3, 3>() * est).colwise() + T.topRightCorner<3, 1>();
    m.ate_aligned_rmse_m = std::sqrt((aligned - gt).colwise().squaredNorm().mean());
  }
  std::vector<MeshDistance> distances;
  for (const auto& mesh : meshes_W) distances.emplace_back(mesh);
  std::vector<double> errors;
  for (const MappedPoint& p : mapper.map_points()) {
    const Eigen::Vector3d p_W = X_WM * p.p_M;
    double d = std::numeric_limits<double>::infinity();
    for (const auto& md : distances) d = std::min(d, md.distance(p_W));
    errors.push_back(d);
  }
  m.points = static_cast<int>(errors.size());
  if (!errors.empty()) {
    std::sort(errors.begin(), errors.end());
    m.median_map_error_m = errors[errors.size() / 2];
    m.fraction_within_1cm =
        static_cast<double>(std::upper_bound(errors.begin(), errors.end(), 0.01) - errors.begin()) / errors.size();
  }
  return m;
}

}  // namespace vbic::perception::testing
