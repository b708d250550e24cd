#include "vbic/control/force_feedback.hpp"

#include "vbic/control/spatial_spring.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vbic::control {
namespace {

void require_in(double value, double lo, double hi, const char* name) {
  if (!(std::isfinite(value) && value > lo && value <= hi)) {
    throw std::invalid_argument(std::string("ForceFeedbackParams: expected ") + name + " in (" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "], got " + std::to_string(value));
  }
}

// The measured force's low-pass sits this many times above the loop's bandwidth.
constexpr double kFilterOverBandwidth = 2.0;

// Below this the correction is gone: δ snaps to 0, so that the setpoint is again the source's own.
constexpr double kNegligibleCorrectionN = 1e-9;

// The spring's energy with D moved by δ along its x axis, at the elongation X_DE.
double spring_energy_at_offset(const geometry::Posed& X_DE, double offset_m, const SpringStiffness& stiffness) {
  geometry::Posed X_DpE = X_DE;
  X_DpE.translation().x() -= offset_m;  // X_D'E = Trans(−δ x̂) X_DE
  return spring_energy(X_DpE, stiffness);
}

}  // namespace

void ForceFeedbackParams::validate() const {
  require_in(bandwidth_hz, 0.0, 20.0, "bandwidth_hz");
  require_in(max_correction_N, 0.0, 100.0, "max_correction_N");
  require_in(release_time_s, 0.0, 10.0, "release_time_s");
}

ForceFeedback::ForceFeedback(const ForceFeedbackParams& params) : params_(params) { params_.validate(); }

ForceFeedbackStep ForceFeedback::step(const ForceReading& force, const geometry::Posed& X_WE, const geometry::Posed& X_WD,
                                      const ImpedanceGains& gains, EnergyTank& tank, double dt) {
  if (!params_.enabled) return {};
  if (!(std::isfinite(dt) && dt > 0)) throw std::invalid_argument("ForceFeedback::step: dt must be finite and > 0");
  if (!std::isfinite(force.desired_N) || !std::isfinite(force.measured_N)) {
    throw std::invalid_argument("ForceFeedback::step: the desired and measured forces must be finite");
  }
  if (!X_WE.matrix().allFinite() || !X_WD.matrix().allFinite()) {
    throw std::invalid_argument("ForceFeedback::step: X_WE and X_WD must be finite");
  }
  const double k = gains.stiffness.K_t(0, 0);
  if (!(std::isfinite(k) && k > 0)) {
    throw std::invalid_argument("ForceFeedback::step: the stiffness along x_D must be > 0, got " + std::to_string(k));
  }
  const double bound_m = params_.max_correction_N / k;
  const double omega = 2.0 * std::numbers::pi * params_.bandwidth_hz;
  filtered_N_ = started_ ? filtered_N_ + (1.0 - std::exp(-kFilterOverBandwidth * omega * dt)) * (force.measured_N - filtered_N_)
                         : force.measured_N;
  started_ = true;
  double next = force.track ? offset_m_ + omega * (force.desired_N - filtered_N_) * dt / k
                            : offset_m_ * std::exp(-dt / params_.release_time_s);
  next = std::clamp(next, -bound_m, bound_m);
  if (std::abs(next) * k < kNegligibleCorrectionN) next = 0.0;
  ForceFeedbackStep out;
  if (next != offset_m_) {
    // The spring's energy the move adds at the elongation the controller sees, paid up front.
    const geometry::Posed X_DE = geometry::inverse(X_WD) * X_WE;
    const double added_J = spring_energy_at_offset(X_DE, next, gains.stiffness) -
                           spring_energy_at_offset(X_DE, offset_m_, gains.stiffness);
    if (!std::isfinite(added_J)) throw std::invalid_argument("ForceFeedback::step: the spring's energy is not finite");
    if (added_J > 0 && tank.energy_J() - added_J < tank.params().min_J) {
      out.refused = true;
    } else {
      out.spilled_J = tank.step(0.0, added_J, 1.0).spilled_W;  // a one-off transfer of added_J joules
      out.paid_J = added_J;
      offset_m_ = next;
    }
  }
  out.offset_m = offset_m_;
  out.correction_N = k * offset_m_;
  return out;
}

geometry::Posed ForceFeedback::corrected(const geometry::Posed& X_WD) const {
  if (offset_m_ == 0.0) return X_WD;
  geometry::Posed X = X_WD;
  X.translation() += offset_m_ * X_WD.linear().col(0);
  return X;
}

geometry::Twistd ForceFeedback::corrected_twist(const geometry::Twistd& V_D) const {
  if (offset_m_ == 0.0) return V_D;
  geometry::Twistd V = V_D;
  V.tail<3>() += V_D.head<3>().cross(Eigen::Vector3d(offset_m_, 0.0, 0.0));
  return V;
}

}  // namespace vbic::control
