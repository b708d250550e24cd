#pragma once
/// \file
/// The force loop (issue 17 §2): the measured contact force along the tool, fed back to track
/// f_d by moving the spring's setpoint along x_D, with the energy tank paying for every joule
/// the move puts into the spring.
///
/// The paper sets the force through the setpoint's offset alone, δ_off = f_d / K_t,x (eq. (7)):
/// exact only when nothing else pushes (a gust at the centre of mass presses the tool with the
/// gust's normal part, which the soft normal spring cannot tell from the surface). The loop
/// adds a correction f_c, integrated from the sensor's error,
///   ḟ_c = ω_f (f_d − f̄_m),   f_c ∈ [−f_c,max, f_c,max],
/// with f̄_m the measured force through a first-order low-pass at 2 ω_f: the loop's gain must
/// be well below 1 at the contact's own mode (the 2.5 kg body on a 10⁴ N/m surface rings near
/// 10 Hz, lightly damped), and a pure integrator at 3 Hz amplified it (force RMS 0.09 → 0.14 N on
/// the leaning board); the pole an octave above the crossover leaves ~60° of phase margin.
/// and presses it through the spring: D' = D · Trans(δ x̂_D), δ = f_c / K_xx. With the tool held
/// by the surface the force is then f = K_xx (δ_off + δ) + (disturbance), so the error obeys
/// ė = −ω_f e − (disturbance rate): a first-order loop of bandwidth ω_f, zero steady-state
/// error under a constant disturbance.
///
/// Why the damper does not follow δ: with the damper relative to the setpoint, its reference
/// moving at δ̇ presses with K_d δ̇ at once, a proportional force feedback of gain ω_f K_d / K_xx
/// straight through the contact's resonance; the loop's bandwidth would be capped at K_xx / K_d
/// (3 rad/s with the interaction gains). The damper keeps D's own motion as its reference.
///
/// Why it is passive: δ moves in steps, once per tick, and each step changes the spring's
/// energy at the elongation the controller sees by ΔV = V(X_D'⁺E) − V(X_D'E), which the tank
/// pays in full before the step is taken (or receives, when ΔV < 0). A step the tank cannot
/// pay is not taken. Nothing else of the loop touches the robot: the spring, the damper and
/// the tank's other ports are those of tank_limited_impedance.hpp. When the setpoint does not
/// ask for tracking (free flight, the press ramp, the retreat) f_c relaxes to 0 with
/// `release_time_s`, paid the same way.

#include "vbic/control/energy_tank.hpp"
#include "vbic/control/impedance_controller.hpp"
#include "vbic/geometry/se3.hpp"

namespace vbic::control {

struct ForceFeedbackParams {
  bool enabled = false;            ///< off: the setpoint is used as given (the paper's eq. (7) alone)
  double bandwidth_hz = 3.0;       ///< ω_f / 2π, in (0, 20] Hz
  double max_correction_N = 5.0;   ///< |f_c| bound (anti-windup), in (0, 100] N
  double release_time_s = 0.2;     ///< f_c's decay time when not tracking, in (0, 10] s
  /// Throws std::invalid_argument naming the first value out of range.
  void validate() const;
};

/// What the force loop knows at a tick: f_d, the sensor's pressing force along the tool
/// (−f_x of the wrench on the tool, in E), and whether the setpoint asks for tracking.
struct ForceReading {
  double desired_N = 0.0;
  double measured_N = 0.0;
  bool track = false;
};

struct ForceFeedbackStep {
  double correction_N = 0.0;  ///< f_c = K_xx δ after the step
  double offset_m = 0.0;      ///< δ along x_D after the step
  double paid_J = 0.0;        ///< the tank's payment for the step (negative: returned to it)
  double spilled_J = 0.0;     ///< of what it returned, what a full tank could not keep
  bool refused = false;       ///< the tank could not pay: δ kept
};

class ForceFeedback {
 public:
  /// Throws std::invalid_argument for invalid params.
  explicit ForceFeedback(const ForceFeedbackParams& params = {});

  /// One tick of length dt (s): integrates the error (or relaxes), and moves δ if `tank` can pay
  /// for the spring energy the move adds at the tool pose X_WE (as the controller sees it) with
  /// D at X_WD and `gains`' stiffness. Disabled: does nothing. Throws std::invalid_argument for
  /// non-finite input, dt not > 0, or (enabled) a stiffness along x_D that is not > 0.
  ForceFeedbackStep step(const ForceReading& force, const geometry::Posed& X_WE, const geometry::Posed& X_WD,
                         const ImpedanceGains& gains, EnergyTank& tank, double dt);

  /// D' = D · Trans(δ x̂): X_WD itself (bit for bit) while δ is 0.
  [[nodiscard]] geometry::Posed corrected(const geometry::Posed& X_WD) const;
  /// The twist of D' riding rigidly on D (in D' = D's axes): (ω; v + ω × δ x̂). Unchanged while δ is 0.
  [[nodiscard]] geometry::Twistd corrected_twist(const geometry::Twistd& V_D) const;
  /// δ (m). It is the state: a gain switch keeps it (the switch pays for the spring's energy at
  /// D'), so the correction's force becomes K_xx,new δ.
  [[nodiscard]] double offset_m() const { return offset_m_; }
  [[nodiscard]] const ForceFeedbackParams& params() const { return params_; }

 private:
  ForceFeedbackParams params_;
  double offset_m_ = 0.0;
  double filtered_N_ = 0.0;  ///< f̄_m
  bool started_ = false;
};

}  // namespace vbic::control
