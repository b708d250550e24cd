// The pose graph of a loop closure: a relative-pose error per edge on SE(3) (Ceres, on the
// quaternion × R³ manifold), the keyframes moved, the points with their first keyframe.
#include "loop_closer.hpp"

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <array>

namespace vbic::perception::detail {

namespace {

// Pose block of X_MC: Eigen quaternion (x, y, z, w), translation.
using PoseBlock = std::array<double, 7>;

PoseBlock to_block(const geometry::Posed& X) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(X.linear()).normalized();
  return {q.x(), q.y(), q.z(), q.w(), X.translation().x(), X.translation().y(), X.translation().z()};
}

geometry::Posed from_block(const PoseBlock& b) {
  geometry::Posed X = geometry::Posed::Identity();
  X.linear() = Eigen::Quaterniond(b[3], b[0], b[1], b[2]).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(b[4], b[5], b[6]);
  return X;
}

// Error of a relative-pose edge: E = Z_ij⁻¹ X_i⁻¹ X_j, as (translation / σ_t, 2 vec(q_E) / σ_r).
struct RelativePoseError {
  Eigen::Quaterniond q_ij;
  Eigen::Vector3d t_ij;
  double inv_sigma_t, inv_sigma_r;

  template <typename T>
  bool operator()(const T* xi, const T* xj, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qi(xi), qj(xj);
    const Eigen::Map<const Eigen::Vector3<T>> ti(xi + 4), tj(xj + 4);
    const Eigen::Quaternion<T> q_est = qi.conjugate() * qj;
    const Eigen::Vector3<T> t_est = qi.conjugate() * (tj - ti);
    const Eigen::Quaternion<T> z_inv = q_ij.conjugate().cast<T>();
    const Eigen::Quaternion<T> q_e = z_inv * q_est;
    const Eigen::Vector3<T> t_e = z_inv * (t_est - t_ij.cast<T>());
    const T sign = q_e.w() < T(0) ? T(-1) : T(1);  // q and −q are the same rotation
    for (int a = 0; a < 3; ++a) {
      r[a] = t_e[a] * T(inv_sigma_t);
      r[3 + a] = sign * T(2) * q_e.vec()[a] * T(inv_sigma_r);
    }
    return true;
  }
};

}  // namespace

bool correct_loop_poses(Map& map, const MapperParams& params, int old_kf, int k, const geometry::Posed& X_MK_loop) {
  const int n = map.keyframe_count();
  std::vector<geometry::Posed> X_old(static_cast<std::size_t>(n));
  std::vector<PoseBlock> blocks(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    X_old[static_cast<std::size_t>(i)] = map.keyframe(i).X_MC;
    blocks[static_cast<std::size_t>(i)] = to_block(X_old[static_cast<std::size_t>(i)]);
  }
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>> manifold;
  // σ 1 cm / 0.01 rad for every edge: only the ratio matters, and the loop edge, measured from
  // 60+ inliers, is as trusted as an odometry edge.
  const auto add_edge = [&](int i, int j, const geometry::Posed& Z_ij) {
    auto* cost = new ceres::AutoDiffCostFunction<RelativePoseError, 6, 7, 7>(new RelativePoseError{
        Eigen::Quaterniond(Z_ij.linear()).normalized(), Z_ij.translation(), 100.0, 100.0});
    problem.AddResidualBlock(cost, nullptr, blocks[static_cast<std::size_t>(i)].data(), blocks[static_cast<std::size_t>(j)].data());
  };
  // Edges between consecutive keyframes and between covisible ones (≥ 100 shared points), at the
  // drifted estimates: they keep each stretch's shape while the loop edge closes it.
  int prev = -1;
  for (int i = 0; i < n; ++i) {
    if (map.keyframe(i).bad) continue;
    if (prev >= 0) add_edge(prev, i, X_old[static_cast<std::size_t>(prev)].inverse() * X_old[static_cast<std::size_t>(i)]);
    prev = i;
    for (const auto& [j, shared] : map.covisible_keyframes(i, params.covisible_min_points)) {
      if (j >= i || j == prev || shared < 100 || map.keyframe(j).bad) continue;
      add_edge(j, i, X_old[static_cast<std::size_t>(j)].inverse() * X_old[static_cast<std::size_t>(i)]);
    }
  }
  add_edge(old_kf, k, X_old[static_cast<std::size_t>(old_kf)].inverse() * X_MK_loop);
  for (int i = 0; i < n; ++i) {
    if (map.keyframe(i).bad || !problem.HasParameterBlock(blocks[static_cast<std::size_t>(i)].data())) continue;
    problem.SetManifold(blocks[static_cast<std::size_t>(i)].data(), &manifold);
  }
  // The old side is taken as right: keyframe 0 (the gauge) and the loop's old keyframe fixed.
  for (const int fixed : {0, old_kf}) {
    if (problem.HasParameterBlock(blocks[static_cast<std::size_t>(fixed)].data())) {
      problem.SetParameterBlockConstant(blocks[static_cast<std::size_t>(fixed)].data());
    }
  }
  ceres::Solver::Options options;
  options.max_num_iterations = params.pose_graph_iterations;
  options.linear_solver_type = ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ||
                                       ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)
                                   ? ceres::SPARSE_NORMAL_CHOLESKY
                                   : ceres::DENSE_QR;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable()) return false;
  for (int i = 0; i < n; ++i) {
    if (!map.keyframe(i).bad) map.set_keyframe_pose(i, from_block(blocks[static_cast<std::size_t>(i)]));
  }
  // Points follow the keyframe of their first observation.
  for (int p = 0; p < map.point_count(); ++p) {
    const MapPoint& mp = map.point(p);
    if (mp.bad || mp.observations.empty()) continue;
    const int r = mp.observations.front().first;
    map.set_point_position(p, map.keyframe(r).X_MC * (X_old[static_cast<std::size_t>(r)].inverse() * mp.p_M));
    map.update_view_direction(p);
  }
  return true;
}


}  // namespace vbic::perception::detail
