#pragma once
/// \file
/// The tool's attitude along a contact path, chosen inside the wrench envelope
/// (control/wrench_envelope.hpp), and the check that the whole path fits before the approach.
///
/// Per sample k the task fixes the contact point, the normal n̂_k and f_d,k; it leaves free
///   - the roll ψ about the tool axis, when the user did not fix it (`curve.roll_deg: free`);
///   - a tilt of the tool axis off −n̂_k by at most `max_tilt_rad` (the force still presses along
///     −n̂, planning/interaction_trajectory.hpp; the bound keeps it well inside the friction cone).
/// The body follows the tool rigidly (R_WB = R_WD R_BEᵀ). A candidate attitude is the nominal
/// frame R_nom,k (from the user's roll) turned by a tilt vector a ∈ ℝ², |a| ≤ max_tilt (an
/// axis-angle about the nominal y and z axes, applied in W after the roll ψ about x̂_D):
///   R(ψ, a) = exp([R_nom (0, a_y, a_z)]×) R_nom Rx(ψ).
/// The choice, on a grid (ψ every 5° over a turn when free, a on a 5 × 5 grid in the disc),
/// maximises min(margin, comfort) − a small cost per degree of deviation from the nominal and
/// per degree of change from the previous sample's choice (a continuation along θ); so the
/// nominal is kept wherever it has `comfort_margin_N`, and no jumps. The chosen (ψ, a) are then
/// smoothed along the path (a moving average over ±`smoothing_samples`), the tilt clipped to the
/// bound, and every sample checked again: the first one whose worst-case rotor margin is below
/// `min_margin_N` makes the path infeasible, with that rotor named.

#include "vbic/control/wrench_envelope.hpp"
#include "vbic/robot/multirotor.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <vector>

namespace vbic::autonomy {

struct ContactAttitudeParams {
  bool roll_free = false;          ///< ψ may turn the tool about its axis
  double max_tilt_rad = 0.0;       ///< tool axis off −n̂, in [0, 30°]
  double friction = 0.3;           ///< μ of the surface, ≥ 0: friction ≤ μ f_d in any tangent direction
  double disturbance_N = 0.0;      ///< norm bound of an unknown force at the centre of mass (e.g. 3 × wind σ), ≥ 0
  double min_margin_N = 0.25;      ///< below this worst-case rotor margin a sample is infeasible
  double comfort_margin_N = 2.0;   ///< the nominal attitude is kept where its margin is at least this (≥ min)
  int smoothing_samples = 5;       ///< half-width of the moving average along the path, 0–1000
  /// The slide as the closed loop flies it (all off by default: the worst case above).
  /// Kinetic friction opposes the sliding, whose direction the path gives: the tool pushes the
  /// surface with μ f_d along ContactSample::slide_direction_W (where given) instead of a bound in
  /// any tangent direction (through the boom the worst direction cost ~1.8 N of margin).
  bool friction_along_path = false;
  double gust_std_N = 0.0;          ///< σ per axis of the wind's gust force at the centre of mass, ≥ 0
  Eigen::VectorXd correction_std_N; ///< σ per rotor of the controller's corrections (WrenchEnvelope::correction_std_N); empty: none
  double sigmas = 3.0;              ///< k σ of the gust and the corrections (added in variance) kept, [0, 10]
};

/// One contact sample: the surface normal (unit, W), f_d (N, ≥ 0), the nominal tool frame R_WD
/// (rotation, x̂ = −n̂) and the acceleration bound of the centre of mass there (m/s², ≥ 0).
struct ContactSample {
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitX();
  double f_d_N = 0.0;
  Eigen::Matrix3d R_WD_nominal = Eigen::Matrix3d::Identity();
  double accel_mps2 = 0.0;
  Eigen::Vector3d slide_direction_W = Eigen::Vector3d::Zero();  ///< unit tangent the tip slides along (zero: unknown)
};

struct ContactAttitudePlan {
  std::vector<Eigen::Matrix3d> R_WD;  ///< per sample, the chosen tool frame
  std::vector<double> margin_N;       ///< its worst-case rotor margin
  std::vector<int> worst_rotor;       ///< the rotor with that margin (0-based)
  std::vector<double> nominal_margin_N;  ///< the nominal frame's margin, for comparison
  std::vector<double> tilt_rad;       ///< angle of x̂_D off −n̂
  std::vector<double> roll_rad;       ///< ψ, the roll about the tool axis from the nominal
  bool deviates = false;              ///< some sample's frame is not the nominal one
  std::optional<std::size_t> first_infeasible;  ///< the first sample below min_margin_N
  int infeasible_rotor = -1;          ///< its worst rotor (0-based)
  bool infeasible_at_upper = false;   ///< that rotor runs into max thrust (else min thrust)
};

/// Throws std::invalid_argument for an empty sample list (or more than 100000 samples), a
/// sample that is not valid (as above), or params out of range; and for a robot description
/// that WrenchEnvelope rejects.
[[nodiscard]] ContactAttitudePlan plan_contact_attitude(const robot::MultirotorDescription& robot,
                                                        const std::vector<ContactSample>& samples,
                                                        const ContactAttitudeParams& params);

}  // namespace vbic::autonomy
