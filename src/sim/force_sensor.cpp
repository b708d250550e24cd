#include "vbic/sim/force_sensor.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vbic::sim {

void ForceSensorParams::validate() const {
  const auto check = [](double v, double hi, const char* name) {
    if (!(std::isfinite(v) && v >= 0 && v <= hi)) {
      throw std::invalid_argument(std::string("ForceSensorParams: expected ") + name + " in [0, " + std::to_string(hi) +
                                  "], got " + std::to_string(v));
    }
  };
  check(noise_std_N, 100.0, "noise_std_N");
  check(bias_std_N, 100.0, "bias_std_N");
  check(bandwidth_hz, 1e5, "bandwidth_hz");
}

ForceSensor::ForceSensor(const ForceSensorParams& params) : params_(params), rng_(params.seed) {
  params_.validate();
  if (params_.bias_std_N > 0) {
    for (int i = 0; i < 3; ++i) bias_N_[i] = params_.bias_std_N * normal_(rng_);
  }
}

geometry::Wrenchd ForceSensor::measure(const geometry::Wrenchd& W_E_true, double dt_s) {
  if (!W_E_true.allFinite()) throw std::invalid_argument("ForceSensor::measure: the true wrench must be finite");
  if (!(std::isfinite(dt_s) && dt_s > 0)) throw std::invalid_argument("ForceSensor::measure: dt_s must be finite and > 0");
  if (params_.ideal()) return W_E_true;
  if (!started_ || params_.bandwidth_hz == 0) {
    filtered_ = W_E_true;
  } else {
    // Exact discretisation of dy/dt = 2π f_c (u − y) with u held over the period.
    const double a = 1.0 - std::exp(-2.0 * std::numbers::pi * params_.bandwidth_hz * dt_s);
    filtered_ += a * (W_E_true - filtered_);
  }
  started_ = true;
  geometry::Wrenchd reading = filtered_;
  for (int i = 0; i < 3; ++i) reading[3 + i] += bias_N_[i] + params_.noise_std_N * normal_(rng_);
  return reading;
}

}  // namespace vbic::sim
