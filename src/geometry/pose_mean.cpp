#include "vbic/geometry/pose_mean.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include <Eigen/Eigenvalues>

#include <stdexcept>
#include <string>

namespace vbic::geometry {

Posed chordal_mean(const std::vector<Posed>& samples) {
  if (samples.empty()) throw std::invalid_argument("chordal_mean: no samples");
  Eigen::Matrix3d R_sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d p_sum = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (!samples[k].matrix().allFinite()) {
      throw std::invalid_argument("chordal_mean: sample " + std::to_string(k) + " is not finite");
    }
    // Far beyond any scene, and where the sum of the positions could overflow.
    if (samples[k].translation().cwiseAbs().maxCoeff() > kMaxCoordinate_m) {
      throw std::invalid_argument("chordal_mean: sample " + std::to_string(k) +
                                  " has a position beyond the coordinate bound; expected |x|, |y|, |z| <= 1e6 m");
    }
    R_sum += samples[k].linear();
    p_sum += samples[k].translation();
  }
  const double n = static_cast<double>(samples.size());
  // The nearest rotation to M is its polar factor M (MᵀM)^(-1/2) when det M > 0, which holds
  // while the rotations stay within 90° of each other; past that the mean means nothing.
  const Eigen::Matrix3d M = R_sum / n;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M.transpose() * M);
  if (!(M.determinant() > 0.0) || !(eig.eigenvalues().minCoeff() > 1e-12)) {
    throw std::invalid_argument("chordal_mean: the rotations are too spread out to have a mean");
  }
  const Eigen::Matrix3d inverse_sqrt =
      eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  return make_pose(Eigen::Matrix3d(M * inverse_sqrt), Eigen::Vector3d(p_sum / n));
}

}  // namespace vbic::geometry
