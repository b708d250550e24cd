#include "vbic/control/spatial_spring.hpp"

#include <Eigen/Eigenvalues>

#include <stdexcept>
#include <string>

namespace vbic::control {
namespace {

void check(const Eigen::Matrix3d& K, const char* name, bool psd) {
  if (!K.allFinite()) throw std::invalid_argument(std::string("SpringStiffness: ") + name + " has a non-finite entry");
  if ((K - K.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + K.cwiseAbs().maxCoeff())) {
    throw std::invalid_argument(std::string("SpringStiffness: ") + name + " must be symmetric");
  }
  if (psd) {
    const double lowest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(K).eigenvalues()[0];
    if (lowest < -1e-9 * (1.0 + K.cwiseAbs().maxCoeff())) {
      throw std::invalid_argument(std::string("SpringStiffness: ") + name +
                                  " must be positive semi-definite, smallest eigenvalue " + std::to_string(lowest));
    }
  }
}

}  // namespace

SpringStiffness SpringStiffness::diagonal(const Eigen::Vector3d& k_t, const Eigen::Vector3d& k_o) {
  SpringStiffness k;
  k.K_t = k_t.asDiagonal();
  k.K_o = k_o.asDiagonal();
  k.validate();
  return k;
}

void SpringStiffness::validate() const {
  check(K_o, "K_o", true);
  check(K_t, "K_t", true);
  check(K_c, "K_c", false);
}

}  // namespace vbic::control
