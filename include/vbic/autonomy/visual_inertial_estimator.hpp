#pragma once
/// \file
/// The state source for closing the loop on vision (the paper's future work, Sec. VI): a
/// strapdown integration of the IMU at the physics rate, corrected by the camera's pose
/// estimates when they arrive (at the camera rate, after a latency). A complementary filter:
/// each pose measured at time t_m is compared with the estimate the filter had at t_m (kept in
/// a short history), and the difference corrects the present state: position and velocity by a
/// second-order law of natural frequency ω and damping ζ, attitude by a first-order one.
/// Known biases (a rest calibration, imu_rest_calibration.hpp) are subtracted from every
/// sample. What remains of the acceleration error in B is estimated online by a third,
/// integrating state: a residual accelerometer bias, or gravity seen through a small attitude
/// error (g · 0.1° = 0.017 m/s²). Without it a constant residual b leaves b / ω² of position
/// error and, worse for a controller that damps on the estimate, a steady velocity error 2ζω
/// times that: in contact the damping then pushes as if the tool were moving into the surface.
/// The three corrections are the gains of (s² + 2ζωs + ω²)(s + ω_b). A gyro bias β leaves
/// about β T / k_θ of attitude error.

#include "vbic/geometry/se3.hpp"
#include "vbic/robot/body_state.hpp"
#include "vbic/robot/imu_sample.hpp"

#include <deque>

namespace vbic::autonomy {

struct VisualInertialParams {
  double position_frequency_radps = 3.0;  ///< ω of the position/velocity correction
  double position_damping = 0.9;          ///< ζ
  double attitude_gain = 0.3;             ///< share of the attitude difference applied per pose
  /// ω_b of the residual acceleration estimate (rad/s; 0 = not estimated). Slower than ω, so
  /// that a manoeuvre is not taken for a bias: 0.5 rad/s settles in about 10 s.
  double bias_frequency_radps = 0.5;
  double gravity_mps2 = 9.81;
  double history_s = 1.0;                 ///< the longest latency a pose may arrive with

  /// Throws std::invalid_argument naming the first field that is not finite or out of its range.
  void validate() const;
};

class VisualInertialEstimator {
 public:
  /// Starts at `initial` (the take-off state the robot knows). Throws std::invalid_argument for
  /// invalid params, a non-finite time or state, or an X_WB that is not a rigid motion.
  VisualInertialEstimator(const robot::BodyState& initial, double t_s, const VisualInertialParams& params = {});

  /// Biases subtracted from every later sample (zero until set). Throws for non-finite ones.
  void set_imu_biases(const Eigen::Vector3d& gyro_B, const Eigen::Vector3d& accel_B);
  /// Integrates one IMU sample over dt (s). Throws std::invalid_argument, keeping the state, for a
  /// non-finite sample, dt not finite and > 0, or a step whose state overflows.
  void propagate(const robot::ImuSample& imu, double dt_s);
  /// A pose of the body measured for time `t_measured_s` (≤ now), `period_s` after the previous
  /// one. Older than the history: ignored (returns false). Throws std::invalid_argument, keeping
  /// the state, for a pose that is not a finite rigid motion, a non-finite time, a period not
  /// finite and > 0, or a correction that overflows.
  bool correct(double t_measured_s, const geometry::Posed& X_WB_measured, double period_s);

  [[nodiscard]] robot::BodyState estimate() const;
  /// The residual accelerometer bias estimated so far, in B (m/s²), on top of the known one.
  [[nodiscard]] const Eigen::Vector3d& residual_accel_bias_B() const { return residual_accel_bias_B_; }
  [[nodiscard]] double time_s() const { return now_.t; }

 private:
  struct Entry {
    double t = 0;
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero(), v_W = Eigen::Vector3d::Zero();
    Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
    Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();
  };
  VisualInertialParams params_;
  Entry now_;
  std::deque<Entry> history_;
  Eigen::Vector3d gyro_bias_B_ = Eigen::Vector3d::Zero(), accel_bias_B_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d residual_accel_bias_B_ = Eigen::Vector3d::Zero();
};

}  // namespace vbic::autonomy
