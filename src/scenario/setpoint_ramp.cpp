#include "vbic/scenario/setpoint_ramp.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vbic::scenario {

SetpointRamp make_setpoint_ramp(const geometry::Posed& X_WA, const geometry::Posed& X_WB, double speed_mps,
                                double angular_speed_radps, double force_from_N, double force_to_N) {
  for (const geometry::Posed* X : {&X_WA, &X_WB}) {
    if (!X->matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(X->linear()))) {
      throw std::invalid_argument("make_setpoint_ramp: poses must be finite rigid motions");
    }
  }
  if (!(std::isfinite(speed_mps) && speed_mps > 0 && std::isfinite(angular_speed_radps) && angular_speed_radps > 0)) {
    throw std::invalid_argument("make_setpoint_ramp: speeds must be finite and > 0");
  }
  if (!std::isfinite(force_from_N) || !std::isfinite(force_to_N)) {
    throw std::invalid_argument("make_setpoint_ramp: forces must be finite");
  }
  const geometry::Twistd xi = geometry::log_se3(geometry::Posed(geometry::inverse(X_WA) * X_WB));
  const double distance = (X_WB.translation() - X_WA.translation()).norm();
  const double duration = std::max({distance / speed_mps, xi.head<3>().norm() / angular_speed_radps, 1e-3});
  SetpointRamp ramp;
  ramp.duration_s = duration;
  ramp.source = [X_WA, xi, duration, force_from_N, force_to_N](double tau) {
    const double s = std::clamp(tau / duration, 0.0, 1.0);
    SetpointSample sample;
    sample.X_WD = X_WA * geometry::exp_se3(geometry::Twistd(s * xi));
    // The geodesic's body twist is constant, ξ / T, while it moves.
    if (tau < duration) sample.V_D = xi / duration;
    sample.desired_force_N = force_from_N + s * (force_to_N - force_from_N);
    return sample;
  };
  return ramp;
}

}  // namespace vbic::scenario
