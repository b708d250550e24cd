#include "vbic/autonomy/setpoint_ramp.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::autonomy {

namespace {

void require_rigid(const geometry::Posed& X_WA, const geometry::Posed& X_WB, const char* who) {
  for (const geometry::Posed* X : {&X_WA, &X_WB}) {
    if (!X->matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(X->linear()))) {
      throw std::invalid_argument(std::string(who) + ": poses must be finite rigid motions");
    }
    if (X->translation().cwiseAbs().maxCoeff() > geometry::kMaxCoordinate_m) {
      throw std::invalid_argument(std::string(who) + ": poses must be within ±1e6 m (geometry::kMaxCoordinate_m)");
    }
  }
}

// The sources are called with the trajectory clock: a NaN there would be a NaN pose.
void require_finite_tau(double tau, const char* who) {
  if (!std::isfinite(tau)) throw std::invalid_argument(std::string(who) + ": the trajectory time must be finite");
}

}  // namespace

SetpointRamp make_setpoint_ramp(const geometry::Posed& X_WA, const geometry::Posed& X_WB, double speed_mps,
                                double angular_speed_radps, double force_from_N, double force_to_N) {
  require_rigid(X_WA, X_WB, "make_setpoint_ramp");
  if (!(std::isfinite(speed_mps) && speed_mps > 0 && std::isfinite(angular_speed_radps) && angular_speed_radps > 0)) {
    throw std::invalid_argument("make_setpoint_ramp: speeds must be finite and > 0");
  }
  if (!std::isfinite(force_from_N) || !std::isfinite(force_to_N)) {
    throw std::invalid_argument("make_setpoint_ramp: forces must be finite");
  }
  const geometry::Twistd xi = geometry::log_se3(geometry::Posed(geometry::inverse(X_WA) * X_WB));
  const double distance = (X_WB.translation() - X_WA.translation()).norm();
  const double duration = std::max({distance / speed_mps, xi.head<3>().norm() / angular_speed_radps, 1e-3});
  if (!std::isfinite(duration)) {
    throw std::invalid_argument("make_setpoint_ramp: the duration overflows (speed_mps " + std::to_string(speed_mps) +
                                ", angular_speed_radps " + std::to_string(angular_speed_radps) + ")");
  }
  SetpointRamp ramp;
  ramp.duration_s = duration;
  ramp.source = [X_WA, xi, duration, force_from_N, force_to_N](double tau) {
    require_finite_tau(tau, "make_setpoint_ramp");
    const double s = std::clamp(tau / duration, 0.0, 1.0);
    planning::SetpointSample sample;
    sample.X_WD = X_WA * geometry::exp_se3(geometry::Twistd(s * xi));
    // The geodesic's body twist is constant, ξ / T, while it moves.
    if (tau < duration) sample.V_D = xi / duration;
    sample.desired_force_N = force_from_N + s * (force_to_N - force_from_N);
    return sample;
  };
  return ramp;
}

SetpointRamp make_press_ramp(const geometry::Posed& X_WA, const geometry::Posed& X_WB, double rise_s, double lag_s,
                             double force_from_N, double force_to_N) {
  require_rigid(X_WA, X_WB, "make_press_ramp");
  if (!(std::isfinite(rise_s) && rise_s > 0)) throw std::invalid_argument("make_press_ramp: rise_s must be finite and > 0");
  if (!(std::isfinite(lag_s) && lag_s >= 0)) throw std::invalid_argument("make_press_ramp: lag_s must be finite and >= 0");
  if (!(std::isfinite(force_from_N) && std::isfinite(force_to_N) && force_to_N > 0 && force_from_N >= 0 &&
        force_from_N <= force_to_N)) {
    throw std::invalid_argument("make_press_ramp: expected 0 <= force_from_N <= force_to_N, force_to_N > 0, got " +
                                std::to_string(force_from_N) + ", " + std::to_string(force_to_N));
  }
  const geometry::Twistd xi = geometry::log_se3(geometry::Posed(geometry::inverse(X_WA) * X_WB));
  const double T = rise_s, c = lag_s, r = force_from_N / force_to_N;
  // h = r + (1 − r) g, the pressing force as a share of force_to_N, and its derivatives on
  // [0, T] (at T the left limits σ's closed form needs); beyond T, h = 1.
  const auto h = [T, r](double t, int derivative) {
    if (t > T) return derivative == 0 ? 1.0 : 0.0;
    const double u = std::max(t, 0.0) / T;
    switch (derivative) {
      case 0: return r + (1 - r) * u * u * (3 - 2 * u);
      case 1: return (1 - r) * 6 * u * (1 - u) / T;
      case 2: return (1 - r) * (6 - 12 * u) / (T * T);
      default: return (1 - r) * -12 / (T * T * T);
    }
  };
  // c σ' + σ = h in closed form: the polynomial particular solution σ_p = h − c h' + c² h'' − c³ h'''
  // (h is cubic), plus the decay that starts σ at 0.
  const auto particular = [h, c](double t) { return h(t, 0) - c * h(t, 1) + c * c * h(t, 2) - c * c * c * h(t, 3); };
  const double start_offset = particular(0.0);
  const double sigma_T = c > 0 ? particular(T) - start_offset * std::exp(-T / c) : 1.0;
  // A rise far shorter than the lag (1e-300 s against 1 s) makes h's derivatives overflow.
  if (!(std::isfinite(start_offset) && std::isfinite(sigma_T) && std::isfinite(T + 5 * c))) {
    throw std::invalid_argument("make_press_ramp: rise_s " + std::to_string(rise_s) + " against lag_s " +
                                std::to_string(lag_s) + " overflows the force profile");
  }
  const auto sigma = [=](double t) {
    if (c == 0) return h(t, 0);
    if (t <= T) return particular(t) - start_offset * std::exp(-t / c);
    return 1.0 + (sigma_T - 1.0) * std::exp(-(t - T) / c);
  };
  SetpointRamp ramp;
  ramp.duration_s = T + 5 * c;
  ramp.source = [=](double tau) {
    require_finite_tau(tau, "make_press_ramp");
    const double t = std::max(tau, 0.0);
    const double s = sigma(t);
    const double ds = c > 0 ? (h(t, 0) - s) / c : h(t, 1);
    planning::SetpointSample sample;
    sample.X_WD = X_WA * geometry::exp_se3(geometry::Twistd(s * xi));
    sample.V_D = ds * xi;  // along one geodesic the body twist is ξ times the rate of σ
    sample.desired_force_N = force_to_N * h(t, 0);
    return sample;
  };
  return ramp;
}

}  // namespace vbic::autonomy
