#pragma once
/// \file
/// Desired pose X_WD(t) and wrench along the projected curve (Sec. II-D, eqs. (7), (8)).

#include "vbic/planning/footpoint.hpp"
#include "vbic/planning/timing.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

namespace vbic::planning {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// A scalar profile over the curve parameter θ: f_d(θ) (N) or ϕ_des(θ) (rad).
using ThetaProfile = std::function<double(double theta)>;

/// A profile that ignores θ.
[[nodiscard]] inline ThetaProfile constant_profile(double value) {
  return [value](double /*theta*/) { return value; };
}

/// Below this ‖x̂_D × ŷ_D‖ (the sine of the angle between them) R_WD is treated as degenerate.
inline constexpr double kDegenerateRollSine = 1e-6;

/// R_WD of Sec. II-D for the unit outward normal n_W and roll ϕ:
///   x̂_D = −n_W, ŷ_D = (0, cos ϕ, sin ϕ), ẑ_D = x̂_D × ŷ_D / ‖·‖, R_WD = [x̂_D, ẑ_D × x̂_D, ẑ_D].
/// Its y column is ŷ_D made orthogonal to x̂_D. The formula presumes the tool faces roughly
/// along +x of W: for x̂_D · e_x < 0 it gives ẑ_D · (e_x × ŷ_D) < 0, i.e. the robot upside
/// down (ϕ = 0, x̂_D = −e_x gives ẑ_D = −e_z). Returns std::nullopt when
/// ‖x̂_D × ŷ_D‖ < kDegenerateRollSine (n_W ∥ ŷ_D: the roll leaves ẑ_D undefined).
/// Throws std::invalid_argument for a non-finite roll or a normal that is not finite and unit
/// (|‖n‖ − 1| > 1e-6).
[[nodiscard]] std::optional<Eigen::Matrix3d> desired_rotation(const Eigen::Vector3d& n_W,
                                                              double roll_rad);

struct InteractionParams {
  /// K_t,x, the spring's translational stiffness along x̂_D, N/m (> 0): δ_off = f_d/K_t,x (8).
  /// Required, and it must be the stiffness the controller flies with in contact (e.g.
  /// scenario::normal_stiffness_N_per_m(gains)): any other value presses with another force.
  /// No default, so that two defaults cannot disagree.
  double stiffness_x_N_per_m = std::numeric_limits<double>::quiet_NaN();
  TimingParams timing;
  /// K_t,y = K_t,z, the tangential stiffness in contact, N/m (> 0). Read only by the
  /// constructor that is given the sample rotations (a tool tilted off the normal), where the
  /// offset must press along the normal through an anisotropic spring.
  double stiffness_tangential_N_per_m = std::numeric_limits<double>::quiet_NaN();
};

/// The desired state at one instant. Frames: W world, D desired end-effector frame,
/// F the contact point on the surface (γ_p). Wrenches and twists are (angular; linear).
struct DesiredState {
  double t = 0.0;            ///< s
  double theta = 0.0;        ///< curve parameter, interpolated linearly in arc length
  double arc_length = 0.0;   ///< distance travelled along γ_p, m
  double f_d = 0.0;          ///< desired normal force, N
  double delta_off = 0.0;    ///< δ_off = f_d / K_t,x, m (8)
  Eigen::Vector3d p_WF = Eigen::Vector3d::Zero();  ///< γ_p(t), m
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitX();  ///< n̂_p(t) = −x̂_D, unit, outward
  Eigen::Isometry3d X_WD = Eigen::Isometry3d::Identity();  ///< p_WD = γ_p − δ_off n̂_p (7)
  /// Twist of D in W, expressed in W: (ω_WD; v_WDo), v = dp_WD/dt. Analytic derivative of the
  /// interpolation below; it jumps at samples (piecewise-linear path) and is 0 at rest.
  Vector6d V_WD_W = Vector6d::Zero();
  /// Wrench the end-effector should exert on the surface, applied at Do: f_d along x̂_D (into
  /// the surface), no moment. F_D is expressed in D, F_D_W the same wrench expressed in W.
  Vector6d F_D = Vector6d::Zero();
  Vector6d F_D_W = Vector6d::Zero();
};

/// X_WD(t) and the desired wrench along the footpoints of a projected curve.
///
/// Construction computes, per sample k: R_WD,k = desired_rotation(n_WF,k, ϕ(θ_k)) and
/// δ_off,k = f_d(θ_k)/K_t,x. Timing follows the chord length of the footpoints p_WF,k
/// (PathTiming, starting and ending at rest). Between samples, p_WF, δ_off, f_d and θ are
/// linear in arc length and R_WD is the slerp of the sample rotations; n̂_p(t) := −x̂_D(t)
/// and p_WD(t) = p_WF(t) − δ_off(t) n̂_p(t), so the pose is continuous and eq. (7) holds at
/// every t, while the R_WD formula holds exactly at the samples.
///
/// Degenerate roll (n_WF,k ∥ ŷ_D, see desired_rotation): the sample takes its y axis from the
/// previous sample's y axis made orthogonal to x̂_D,k (the next valid sample's, for a leading
/// run); if there is none, from the fixed secondary axis ẑ_ref = (0, −sin ϕ, cos ϕ) = e_x × ŷ_D,
/// made orthogonal to x̂_D and taken as ẑ_D: the formula's limit when x̂_D turns onto ±ŷ_D about
/// ẑ_ref from the side x̂_D · e_x > 0 (a wall yawing away). So the pose stays
/// continuous where the normal touches the singular direction; a path whose normal passes
/// *through* it still gets the formula's 180° roll flip on the far side (the formula itself is
/// discontinuous there and no continuous frame field avoids all singular normals). Such samples
/// are listed by degenerate_samples(); choose ϕ_des(θ) to keep away from them.
///
/// Immutable after construction; safe to share across threads.
class InteractionTrajectory {
 public:
  /// `theta[k]` is the curve parameter of `footpoints[k]` (same size ≥ 2, finite,
  /// non-decreasing). Throws std::invalid_argument when a footpoint is not ok, has a position
  /// that is not finite or beyond ±1e6 m (geometry::kMaxCoordinate_m) or a normal that is not
  /// unit (|‖n‖ − 1| > 1e-6), when f_d(θ_k) is negative or non-finite, f_d / K_t,x overflows,
  /// ϕ(θ_k) is non-finite, a profile is empty, or the params are invalid.
  InteractionTrajectory(std::vector<double> theta, const std::vector<Footpoint>& footpoints,
                        const ThetaProfile& f_d_N, const ThetaProfile& roll_rad,
                        const InteractionParams& params);

  /// The same with the sample rotations R_WD,k given (e.g. chosen inside the wrench envelope,
  /// autonomy/contact_attitude.hpp): the tool axis x̂_D,k may deviate from −n̂_k (by less than
  /// 90°). Then n̂_p(t) is the footpoints' normal interpolated (not −x̂_D), and the offset is the
  /// one through which the spring K = diag(K_t,x, K_t,y, K_t,y) in D presses f_d along −n̂:
  /// p_WD = γ_p + R_WD o_D, o_D = f_d K⁻¹ R_WDᵀ (−n̂) (linear in arc length between samples);
  /// with x̂_D = −n̂ this is eq. (7). F_D is f_d along −n̂. Throws as the constructor above, and
  /// for a size mismatch, a matrix that is not a rotation, a tool axis 90° or more off the
  /// normal, or a tangential stiffness that is not finite and > 0.
  InteractionTrajectory(std::vector<double> theta, const std::vector<Footpoint>& footpoints,
                        const ThetaProfile& f_d_N, const std::vector<Eigen::Matrix3d>& R_WD,
                        const InteractionParams& params);

  [[nodiscard]] double duration() const { return timing_.duration(); }
  [[nodiscard]] const PathTiming& timing() const { return timing_; }
  [[nodiscard]] std::size_t size() const { return theta_.size(); }

  /// The desired state at t (clamped to [0, duration()]; non-finite t throws).
  [[nodiscard]] DesiredState at(double t) const;
  [[nodiscard]] Eigen::Isometry3d X_WD(double t) const { return at(t).X_WD; }

  /// R_WD at sample k (k < size()).
  [[nodiscard]] Eigen::Matrix3d sample_R_WD(std::size_t k) const;
  /// Samples whose rotation used the degenerate-roll fallback, ascending.
  [[nodiscard]] const std::vector<std::size_t>& degenerate_samples() const { return degenerate_; }

 private:
  [[nodiscard]] DesiredState at_given_rotations(DesiredState out, std::size_t k, std::size_t k1, double u,
                                                const Eigen::Matrix3d& R_WD) const;

  std::vector<double> theta_;
  std::vector<Eigen::Vector3d> p_WF_;
  std::vector<Eigen::Quaterniond> q_WD_;
  std::vector<double> f_d_;
  double stiffness_;
  std::vector<std::size_t> degenerate_;
  std::vector<Eigen::Vector3d> n_WF_;   ///< given rotations only: the footpoints' normals
  std::vector<Eigen::Vector3d> o_D_;    ///< given rotations only: the offsets in D
  PathTiming timing_;
};

}  // namespace vbic::planning
