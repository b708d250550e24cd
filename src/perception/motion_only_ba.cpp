// Motion-only bundle adjustment: a frame's pose against fixed map points, with ORB-SLAM2's
// outlier rounds.
#include "pose_search.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vbic::perception::detail {

namespace {

// One observation of motion-only BA: a fixed map point and the feature it was matched to.
struct PoseObservation {
  Eigen::Vector3d p_M;
  Eigen::Vector2d uv;
  double u_right = -1.0;  // < 0: mono
  double inv_sigma = 1.0;
  bool enabled = true;
};

// Motion-only bundle adjustment of X_CM: the cost of solve_bundle_adjustment with one free camera
// (residuals (u_L, v[, u_R]) / σ, Huber on each observation's squared norm, ρ(s) = s for
// s ≤ δ², 2δ√s − δ² beyond) minimised by Levenberg–Marquardt on the 6 pose parameters with
// analytic Jacobians. A pose update is p_C ← exp(ω) p_C + v; no Ceres problem to build for a
// problem this small, which is most of the tracking's time otherwise.
class PoseOptimizer {
 public:
  PoseOptimizer(const StereoCalibration& calib, const BaOptions& ba) : K_(calib.intrinsics), bf_(calib.bf()), ba_(ba) {}

  // Squared residual in σ units (χ², no kernel); +∞ behind the camera.
  [[nodiscard]] double chi2(const geometry::Posed& X_CM, const PoseObservation& o) const {
    double r[3];
    int n = 0;
    return residual(X_CM, o, r, n, nullptr) ? r[0] * r[0] + r[1] * r[1] + (n == 3 ? r[2] * r[2] : 0.0)
                                            : std::numeric_limits<double>::infinity();
  }

  // Optimises X_CM over the enabled observations, at most `iterations` LM steps.
  void optimize(geometry::Posed& X_CM, const std::vector<PoseObservation>& obs, int iterations) const {
    double lambda = 1e-4;
    double cost = total_cost(X_CM, obs);
    if (!std::isfinite(cost)) return;
    for (int it = 0; it < iterations; ++it) {
      Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
      for (const PoseObservation& o : obs) {
        if (!o.enabled) continue;
        double r[3];
        int n = 0;
        Eigen::Matrix<double, 3, 6> J;
        if (!residual(X_CM, o, r, n, &J)) continue;
        const double s = r[0] * r[0] + r[1] * r[1] + (n == 3 ? r[2] * r[2] : 0.0);
        const double delta = n == 3 ? ba_.huber_stereo : ba_.huber_mono;
        const double w = s <= delta * delta ? 1.0 : delta / std::sqrt(s);  // ρ'(s): IRLS weight
        for (int k = 0; k < n; ++k) {
          H.noalias() += w * J.row(k).transpose() * J.row(k);
          g.noalias() += w * J.row(k).transpose() * r[k];
        }
      }
      bool improved = false;
      for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
        Eigen::Matrix<double, 6, 6> A = H;
        A.diagonal() += lambda * H.diagonal().cwiseMax(1e-9);
        const Eigen::Matrix<double, 6, 1> step = -A.ldlt().solve(g);
        if (!step.allFinite()) {
          lambda *= 10.0;
          continue;
        }
        const geometry::Posed candidate = apply(X_CM, step);
        const double c = total_cost(candidate, obs);
        if (c < cost) {
          improved = true;
          const double gain = cost - c;
          X_CM = candidate;
          cost = c;
          lambda = std::max(1e-9, lambda / 10.0);
          if (gain <= 1e-10 * cost || step.norm() < 1e-10) return;  // converged
        } else {
          lambda *= 10.0;
        }
      }
      if (!improved) return;  // no step lowers the cost: at a minimum
    }
  }

 private:
  // Residuals (2 or 3, in σ units) and, if J is given, their Jacobian for the update (ω, v).
  bool residual(const geometry::Posed& X_CM, const PoseObservation& o, double* r, int& n,
                Eigen::Matrix<double, 3, 6>* J) const {
    const Eigen::Vector3d p = X_CM * o.p_M;
    if (!(p.z() > 1e-6)) return false;
    const double iz = 1.0 / p.z();
    const double u = K_.fx * p.x() * iz + K_.cx, v = K_.fy * p.y() * iz + K_.cy;
    n = o.u_right >= 0.0 ? 3 : 2;
    r[0] = (u - o.uv.x()) * o.inv_sigma;
    r[1] = (v - o.uv.y()) * o.inv_sigma;
    if (n == 3) r[2] = (u - bf_ * iz - o.u_right) * o.inv_sigma;
    if (J) {
      // d(u, v, u_R)/dp_C, then dp_C/d(ω, v) = [−[p_C]×, I].
      Eigen::Matrix3d dproj;
      dproj << K_.fx * iz, 0.0, -K_.fx * p.x() * iz * iz,  //
          0.0, K_.fy * iz, -K_.fy * p.y() * iz * iz,       //
          K_.fx * iz, 0.0, (-K_.fx * p.x() + bf_) * iz * iz;
      Eigen::Matrix<double, 3, 6> dp;
      dp.leftCols<3>() << 0.0, p.z(), -p.y(),  //
          -p.z(), 0.0, p.x(),                  //
          p.y(), -p.x(), 0.0;
      dp.rightCols<3>().setIdentity();
      *J = o.inv_sigma * dproj * dp;
    }
    return true;
  }

  [[nodiscard]] double total_cost(const geometry::Posed& X_CM, const std::vector<PoseObservation>& obs) const {
    double cost = 0.0;
    for (const PoseObservation& o : obs) {
      if (!o.enabled) continue;
      double r[3];
      int n = 0;
      if (!residual(X_CM, o, r, n, nullptr)) return std::numeric_limits<double>::infinity();
      const double s = r[0] * r[0] + r[1] * r[1] + (n == 3 ? r[2] * r[2] : 0.0);
      const double delta = n == 3 ? ba_.huber_stereo : ba_.huber_mono;
      cost += s <= delta * delta ? s : 2.0 * delta * std::sqrt(s) - delta * delta;
    }
    return cost;
  }

  static geometry::Posed apply(const geometry::Posed& X_CM, const Eigen::Matrix<double, 6, 1>& step) {
    const Eigen::Vector3d w = step.head<3>();
    const double angle = w.norm();
    const Eigen::Matrix3d R = angle > 0.0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                          : Eigen::Matrix3d::Identity();
    geometry::Posed out = geometry::Posed::Identity();
    out.linear() = orthonormal(R * X_CM.linear());
    out.translation() = R * X_CM.translation() + step.tail<3>();
    return out;
  }

 public:
  // Re-orthonormalised through a unit quaternion. Poses are chained every frame (the motion
  // model's X_last · velocity, the velocity from X_last⁻¹ X_MC, Isometry inverses that assume an
  // exact rotation), and without this a rounding-level error doubled every frame: 1e-16 at the
  // start, 1e-2 forty frames on, with a visibly wrong pose.
  static Eigen::Matrix3d orthonormal(const Eigen::Matrix3d& R) {
    return Eigen::Quaterniond(R).normalized().toRotationMatrix();
  }

 private:
  geometry::PinholeIntrinsics K_;
  double bf_;
  BaOptions ba_;
};

}  // namespace

int optimize_pose(const Map& map, const StereoCalibration& calib, const MapperParams& params, const Frame& frame,
                  geometry::Posed& X_MC, std::vector<int>& point_of_feature) {
  std::vector<PoseObservation> obs;
  std::vector<int> feature_of_obs;
  for (int f = 0; f < static_cast<int>(point_of_feature.size()); ++f) {
    const int p = point_of_feature[static_cast<std::size_t>(f)];
    if (p < 0) continue;
    const Feature& feature = frame.features[static_cast<std::size_t>(f)];
    PoseObservation o;
    o.p_M = map.point(p).p_M;
    o.uv = feature.uv;
    o.u_right = feature.has_stereo() ? feature.u_right : -1.0;
    o.inv_sigma = 1.0 / (frame.level_scale.empty() ? 1.0 : frame.level_scale[static_cast<std::size_t>(feature.octave)]);
    obs.push_back(o);
    feature_of_obs.push_back(f);
  }
  if (static_cast<int>(obs.size()) < params.min_inliers) return 0;
  // ORB-SLAM2's scheme: optimise, reclassify every observation by χ² (outliers may come back
  // once the pose is better), optimise again without the outliers.
  const PoseOptimizer optimizer(calib, params.ba);
  geometry::Posed X_CM = X_MC.inverse();
  X_CM.linear() = PoseOptimizer::orthonormal(X_CM.linear());
  for (int round = 0; round < 3; ++round) {
    optimizer.optimize(X_CM, obs, 10);
    for (PoseObservation& o : obs) o.enabled = optimizer.chi2(X_CM, o) <= (o.u_right >= 0.0 ? 7.815 : 5.991);
  }
  int inliers = 0;
  for (std::size_t k = 0; k < obs.size(); ++k) {
    if (obs[k].enabled) {
      ++inliers;
    } else {
      point_of_feature[static_cast<std::size_t>(feature_of_obs[k])] = -1;
    }
  }
  X_MC = X_CM.inverse();
  return inliers;
}

}  // namespace vbic::perception::detail
