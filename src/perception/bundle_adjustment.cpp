#include "vbic/perception/bundle_adjustment.hpp"

#include <ceres/ceres.h>
#include <ceres/manifold.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

namespace vbic::perception {

namespace {

// Residual of one observation; the BA functor idiom: the measurement held, a templated operator().
struct ReprojectionResidual {
  geometry::PinholeIntrinsics K;
  double bf;
  Eigen::Vector2d uv;
  double u_right;
  double inv_sigma;

  template <typename T>
  bool operator()(const T* pose_CW, const T* p_W, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_CW(pose_CW);
    const Eigen::Map<const Eigen::Vector3<T>> t_CW(pose_CW + 4);
    const Eigen::Map<const Eigen::Vector3<T>> p(p_W);
    const Eigen::Vector3<T> p_C = q_CW * p + t_CW;
    if (!(p_C.z() > T(1e-6))) return false;  // behind the camera: reject the step
    const Eigen::Vector2<T> px = K.project(p_C);
    r[0] = (px.x() - T(uv.x())) * T(inv_sigma);
    r[1] = (px.y() - T(uv.y())) * T(inv_sigma);
    if (u_right >= 0.0) r[2] = (px.x() - T(bf) / p_C.z() - T(u_right)) * T(inv_sigma);
    return true;
  }
};

// The same residual with analytic Jacobians (N = 3 stereo, 2 mono): Ceres' AutoDiff of the
// functor above cost about a third of each local BA. With the pose block (q_x, q_y, q_z, q_w, t)
// and Eigen's q * p = p + 2w (v × p) + 2 v × (v × p) (v the vector part, w the scalar):
// ∂/∂w = 2 (v × p), ∂/∂v = −2w [p]× + 2 ((v·p) I + v pᵀ − 2 p vᵀ), ∂/∂t = I, ∂/∂p = R(q);
// the test checks it against the AutoDiff functor.
template <int N>
class ReprojectionCost final : public ceres::SizedCostFunction<N, 7, 3> {
 public:
  explicit ReprojectionCost(const ReprojectionResidual& r) : r_(r) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* x = parameters[0];
    const Eigen::Map<const Eigen::Quaterniond> q(x);
    const Eigen::Map<const Eigen::Vector3d> t(x + 4);
    const Eigen::Map<const Eigen::Vector3d> p_W(parameters[1]);
    const Eigen::Vector3d p_C = q * p_W + t;
    if (!(p_C.z() > 1e-6)) return false;  // behind the camera: reject the step
    const double iz = 1.0 / p_C.z();
    const double u = r_.K.fx * p_C.x() * iz + r_.K.cx;
    const double s = r_.inv_sigma;
    residuals[0] = (u - r_.uv.x()) * s;
    residuals[1] = (r_.K.fy * p_C.y() * iz + r_.K.cy - r_.uv.y()) * s;
    if constexpr (N == 3) residuals[2] = (u - r_.bf * iz - r_.u_right) * s;
    if (jacobians == nullptr || (jacobians[0] == nullptr && jacobians[1] == nullptr)) return true;
    // d(residual)/d(p_C), N × 3, already divided by σ.
    Eigen::Matrix<double, N, 3> D;
    D.row(0) << r_.K.fx * iz * s, 0.0, -r_.K.fx * p_C.x() * iz * iz * s;
    D.row(1) << 0.0, r_.K.fy * iz * s, -r_.K.fy * p_C.y() * iz * iz * s;
    if constexpr (N == 3) D.row(2) << r_.K.fx * iz * s, 0.0, (-r_.K.fx * p_C.x() + r_.bf) * iz * iz * s;
    if (jacobians[0] != nullptr) {
      const Eigen::Vector3d v = q.vec();
      const double w = q.w();
      Eigen::Matrix3d p_cross;
      p_cross << 0.0, -p_W.z(), p_W.y(), p_W.z(), 0.0, -p_W.x(), -p_W.y(), p_W.x(), 0.0;
      Eigen::Matrix<double, 3, 7> dp;
      dp.leftCols<3>() = -2.0 * w * p_cross +
                         2.0 * (v.dot(p_W) * Eigen::Matrix3d::Identity() + v * p_W.transpose() - 2.0 * p_W * v.transpose());
      dp.col(3) = 2.0 * v.cross(p_W);
      dp.rightCols<3>().setIdentity();
      Eigen::Map<Eigen::Matrix<double, N, 7, Eigen::RowMajor>> J_pose(jacobians[0]);
      J_pose = D * dp;
    }
    if (jacobians[1] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, N, 3, Eigen::RowMajor>> J_point(jacobians[1]);
      J_point = D * q.toRotationMatrix();
    }
    return true;
  }

 private:
  ReprojectionResidual r_;
};

using PoseBlock = std::array<double, 7>;

PoseBlock to_block(const geometry::Posed& X_WC) {
  const geometry::Posed X_CW = X_WC.inverse();
  // Normalised: a rotation matrix a little off orthonormal gives a quaternion off unit length,
  // and q * p in the residual assumes unit length (the cost Ceres minimises and the pose written
  // back would disagree).
  const Eigen::Quaterniond q = Eigen::Quaterniond(X_CW.linear()).normalized();
  return {q.x(), q.y(), q.z(), q.w(), X_CW.translation().x(), X_CW.translation().y(), X_CW.translation().z()};
}

geometry::Posed from_block(const PoseBlock& b) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(b[3], b[0], b[1], b[2]).normalized();
  geometry::Posed X_CW = geometry::Posed::Identity();
  X_CW.linear() = q.toRotationMatrix();
  X_CW.translation() = Eigen::Vector3d(b[4], b[5], b[6]);
  return X_CW.inverse();
}

void check(const BaProblem& p) {
  p.calib.intrinsics.validate();
  for (std::size_t i = 0; i < p.cameras.size(); ++i) {
    if (!p.cameras[i].X_WC.matrix().allFinite()) {
      throw std::invalid_argument("solve_bundle_adjustment: camera " + std::to_string(i) + " has a non-finite pose");
    }
  }
  for (std::size_t i = 0; i < p.points.size(); ++i) {
    if (!p.points[i].p_W.allFinite()) {
      throw std::invalid_argument("solve_bundle_adjustment: point " + std::to_string(i) + " is not finite");
    }
  }
  bool any_fixed_camera = false, any_free_point = false;
  for (const auto& c : p.cameras) any_fixed_camera |= c.fixed;
  for (const auto& x : p.points) any_free_point |= !x.fixed;
  if (any_free_point && !any_fixed_camera) {
    throw std::invalid_argument("solve_bundle_adjustment: free points need at least one fixed camera (the gauge)");
  }
  const int nc = static_cast<int>(p.cameras.size()), np = static_cast<int>(p.points.size());
  for (std::size_t i = 0; i < p.observations.size(); ++i) {
    const BaObservation& o = p.observations[i];
    if (o.camera < 0 || o.camera >= nc || o.point < 0 || o.point >= np) {
      throw std::invalid_argument("solve_bundle_adjustment: observation " + std::to_string(i) +
                                  " refers to camera " + std::to_string(o.camera) + " / point " +
                                  std::to_string(o.point) + ", have " + std::to_string(nc) + " / " +
                                  std::to_string(np));
    }
    if (!(o.sigma_px > 0.0 && std::isfinite(o.sigma_px))) {
      throw std::invalid_argument("solve_bundle_adjustment: observation " + std::to_string(i) +
                                  " has sigma_px " + std::to_string(o.sigma_px) + ", need finite and > 0");
    }
    if (!o.uv.allFinite() || !std::isfinite(o.u_right)) {
      throw std::invalid_argument("solve_bundle_adjustment: observation " + std::to_string(i) +
                                  " has a non-finite uv or u_right");
    }
  }
}

}  // namespace

double observation_chi2(const StereoCalibration& calib, const geometry::Posed& X_WC, const Eigen::Vector3d& p_W,
                        const BaObservation& obs) {
  const Eigen::Vector3d p_C = X_WC.inverse() * p_W;
  if (!(p_C.z() > 1e-6)) return std::numeric_limits<double>::infinity();
  const Eigen::Vector2d px = calib.intrinsics.project(p_C);
  double e = (px - obs.uv).squaredNorm();
  if (obs.is_stereo()) {
    const double er = px.x() - calib.bf() / p_C.z() - obs.u_right;
    e += er * er;
  }
  return e / (obs.sigma_px * obs.sigma_px);
}

void BaOptions::validate() const {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("BaOptions: " + what); };
  if (max_iterations < 0) fail("max_iterations must be >= 0, got " + std::to_string(max_iterations));
  if (!(std::isfinite(huber_stereo) && huber_stereo > 0)) fail("huber_stereo must be finite and > 0, got " + std::to_string(huber_stereo));
  if (!(std::isfinite(huber_mono) && huber_mono > 0)) fail("huber_mono must be finite and > 0, got " + std::to_string(huber_mono));
  if (max_dense_schur_cameras < 0) fail("max_dense_schur_cameras must be >= 0, got " + std::to_string(max_dense_schur_cameras));
  if (num_threads < 1 || num_threads > 256) fail("num_threads must be in [1, 256], got " + std::to_string(num_threads));
}

BaResult solve_bundle_adjustment(BaProblem& problem, const BaOptions& options) {
  options.validate();
  check(problem);
  std::vector<PoseBlock> poses(problem.cameras.size());
  for (std::size_t i = 0; i < poses.size(); ++i) poses[i] = to_block(problem.cameras[i].X_WC);
  std::vector<Eigen::Vector3d> points(problem.points.size());
  for (std::size_t i = 0; i < points.size(); ++i) points[i] = problem.points[i].p_W;

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);
  ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>> pose_manifold;
  std::vector<char> camera_used(poses.size(), 0), point_used(points.size(), 0);
  for (const BaObservation& o : problem.observations) {
    if (!o.enabled) continue;
    const ReprojectionResidual residual{problem.calib.intrinsics, problem.calib.bf(), o.uv, o.u_right, 1.0 / o.sigma_px};
    ceres::CostFunction* cost = nullptr;
    if (options.autodiff) {
      auto* functor = new ReprojectionResidual(residual);
      if (o.is_stereo()) {
        cost = new ceres::AutoDiffCostFunction<ReprojectionResidual, 3, 7, 3>(functor);
      } else {
        cost = new ceres::AutoDiffCostFunction<ReprojectionResidual, 2, 7, 3>(functor);
      }
    } else if (o.is_stereo()) {
      cost = new ReprojectionCost<3>(residual);
    } else {
      cost = new ReprojectionCost<2>(residual);
    }
    ceres::LossFunction* loss = new ceres::HuberLoss(o.is_stereo() ? options.huber_stereo : options.huber_mono);
    double* pose = poses[static_cast<std::size_t>(o.camera)].data();
    double* point = points[static_cast<std::size_t>(o.point)].data();
    ceres_problem.AddResidualBlock(cost, loss, pose, point);
    camera_used[static_cast<std::size_t>(o.camera)] = 1;
    point_used[static_cast<std::size_t>(o.point)] = 1;
  }

  BaResult result;
  int free_cameras = 0, free_points = 0;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!camera_used[i]) continue;
    ceres_problem.SetManifold(poses[i].data(), &pose_manifold);
    if (problem.cameras[i].fixed) {
      ceres_problem.SetParameterBlockConstant(poses[i].data());
    } else {
      ++free_cameras;
    }
    ordering->AddElementToGroup(poses[i].data(), 1);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!point_used[i]) continue;
    if (problem.points[i].fixed) {
      ceres_problem.SetParameterBlockConstant(points[i].data());
    } else {
      ++free_points;
    }
    ordering->AddElementToGroup(points[i].data(), 0);
  }

  if (ceres_problem.NumResidualBlocks() > 0 && free_cameras + free_points > 0) {
    ceres::Solver::Options so;
    so.max_num_iterations = options.max_iterations;
    so.num_threads = options.num_threads;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    if (free_points == 0 || free_cameras == 0) {
      so.linear_solver_type = ceres::DENSE_QR;
      if (free_points > 0) so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    } else if (free_cameras <= options.max_dense_schur_cameras ||
               !(ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ||
                 ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE))) {
      so.linear_solver_type = ceres::DENSE_SCHUR;
      so.linear_solver_ordering = ordering;
    } else {
      so.linear_solver_type = ceres::SPARSE_SCHUR;
      so.linear_solver_ordering = ordering;
    }
    std::string why;
    if (!so.IsValid(&why)) {
      result.message = "invalid solver options: " + why;
      return result;
    }
    ceres::Solver::Summary summary;
    ceres::Solve(so, &ceres_problem, &summary);
    result.iterations = static_cast<int>(summary.iterations.size());
    result.initial_cost = summary.initial_cost;
    result.final_cost = summary.final_cost;
    result.message = summary.message;
    if (!summary.IsSolutionUsable()) {
      result.status = BaStatus::failed;
      result.chi2.assign(problem.observations.size(), std::numeric_limits<double>::infinity());
      return result;  // leave the problem as it was
    }
    result.status = summary.termination_type == ceres::CONVERGENCE ? BaStatus::converged : BaStatus::no_convergence;
  } else {
    result.status = BaStatus::converged;
    result.message = "nothing to optimise";
  }

  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!problem.cameras[i].fixed && camera_used[i]) problem.cameras[i].X_WC = from_block(poses[i]);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!problem.points[i].fixed && point_used[i]) problem.points[i].p_W = points[i];
  }
  result.chi2.resize(problem.observations.size());
  for (std::size_t i = 0; i < problem.observations.size(); ++i) {
    const BaObservation& o = problem.observations[i];
    result.chi2[i] = observation_chi2(problem.calib, problem.cameras[static_cast<std::size_t>(o.camera)].X_WC,
                                      problem.points[static_cast<std::size_t>(o.point)].p_W, o);
  }
  return result;
}

}  // namespace vbic::perception
