#include "vbic/planning/interaction_trajectory.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace vbic::planning {
namespace {

constexpr double kUnitTolerance = 1e-6;

std::string num(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

bool is_unit(const Eigen::Vector3d& v) {
  return v.allFinite() && std::abs(v.norm() - 1.0) <= kUnitTolerance;
}

/// [x̂, ŷ, x̂ × ŷ] with ŷ = `y_ref` made orthogonal to x̂; nullopt when y_ref ∥ x̂.
std::optional<Eigen::Matrix3d> from_y_reference(const Eigen::Vector3d& x, const Eigen::Vector3d& y_ref) {
  const Eigen::Vector3d y = y_ref - y_ref.dot(x) * x;
  if (y.norm() < kDegenerateRollSine) return std::nullopt;
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y.normalized();
  R.col(2) = x.cross(R.col(1));
  return R;
}

/// Fixed secondary axis: keep ẑ_D near ẑ_ref = e_x × ŷ_D = (0, −sin ϕ, cos ϕ). At a degenerate
/// normal x̂_D ∥ ŷ_D ⊥ ẑ_ref, so this is well conditioned exactly where the formula is not.
Eigen::Matrix3d from_secondary_axis(const Eigen::Vector3d& x, double roll_rad) {
  const Eigen::Vector3d z_ref(0.0, -std::sin(roll_rad), std::cos(roll_rad));
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(2) = (z_ref - z_ref.dot(x) * x).normalized();
  R.col(1) = R.col(2).cross(x);
  return R;
}

/// Checks the sample inputs and returns the chord length of γ_p at the footpoints.
std::vector<double> checked_arc_length(const std::vector<double>& theta,
                                       const std::vector<Footpoint>& footpoints) {
  if (footpoints.size() < 2 || theta.size() != footpoints.size()) {
    throw std::invalid_argument("InteractionTrajectory: expected >= 2 footpoints and as many "
                                "thetas, got " + std::to_string(footpoints.size()) +
                                " footpoints and " + std::to_string(theta.size()) + " thetas");
  }
  std::vector<Eigen::Vector3d> p(footpoints.size());
  for (std::size_t k = 0; k < footpoints.size(); ++k) {
    const Footpoint& fp = footpoints[k];
    const std::string which = "InteractionTrajectory: footpoint " + std::to_string(k);
    if (!fp.ok()) {
      throw std::invalid_argument(which + ": expected status ok, got status " +
                                  std::string(to_string(fp.status)));
    }
    if (!fp.p_WF.allFinite() || fp.p_WF.cwiseAbs().maxCoeff() > geometry::kMaxCoordinate_m) {
      throw std::invalid_argument(which + ": expected a finite p_WF within ±1e6 m");
    }
    if (!is_unit(fp.n_WF)) {
      throw std::invalid_argument(which + ": expected a unit normal n_WF, got norm " +
                                  num(fp.n_WF.norm()));
    }
    if (!std::isfinite(theta[k]) || (k > 0 && theta[k] < theta[k - 1])) {
      throw std::invalid_argument("InteractionTrajectory: expected finite non-decreasing theta, "
                                  "got theta[" + std::to_string(k) + "] = " + num(theta[k]));
    }
    p[k] = fp.p_WF;
  }
  return cumulative_chord_length(p);
}

}  // namespace

std::optional<Eigen::Matrix3d> desired_rotation(const Eigen::Vector3d& n_W, double roll_rad) {
  if (!is_unit(n_W)) {
    throw std::invalid_argument("desired_rotation: expected a finite unit normal, got norm " +
                                num(n_W.norm()));
  }
  if (!std::isfinite(roll_rad)) {
    throw std::invalid_argument("desired_rotation: expected a finite roll, got " + num(roll_rad));
  }
  const Eigen::Vector3d x = -n_W.normalized();
  const Eigen::Vector3d y_D(0.0, std::cos(roll_rad), std::sin(roll_rad));
  const Eigen::Vector3d z = x.cross(y_D);
  if (z.norm() < kDegenerateRollSine) return std::nullopt;
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(2) = z.normalized();
  R.col(1) = R.col(2).cross(x);
  return R;
}

InteractionTrajectory::InteractionTrajectory(std::vector<double> theta,
                                             const std::vector<Footpoint>& footpoints,
                                             const ThetaProfile& f_d_N,
                                             const ThetaProfile& roll_rad,
                                             const InteractionParams& params)
    : theta_(std::move(theta)),
      stiffness_(params.stiffness_x_N_per_m),
      timing_(checked_arc_length(theta_, footpoints), params.timing) {
  if (!std::isfinite(stiffness_) || stiffness_ <= 0.0) {
    throw std::invalid_argument("InteractionTrajectory: expected stiffness_x_N_per_m finite and > 0 (the normal "
                                "stiffness K_t,x the controller flies with in contact), got " + num(stiffness_));
  }
  if (!f_d_N || !roll_rad) {
    throw std::invalid_argument("InteractionTrajectory: expected force and roll profiles, got "
                                "an empty std::function");
  }
  const std::size_t n = footpoints.size();
  std::vector<std::optional<Eigen::Matrix3d>> R(n);
  std::vector<double> roll(n);
  f_d_.resize(n);
  p_WF_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    f_d_[k] = f_d_N(theta_[k]);
    roll[k] = roll_rad(theta_[k]);
    if (!std::isfinite(f_d_[k]) || f_d_[k] < 0.0) {
      throw std::invalid_argument("InteractionTrajectory: expected f_d(theta) finite and >= 0, "
                                  "got " + num(f_d_[k]) + " at theta " + num(theta_[k]));
    }
    if (!std::isfinite(roll[k])) {
      throw std::invalid_argument("InteractionTrajectory: expected a finite roll, got " +
                                  num(roll[k]) + " at theta " + num(theta_[k]));
    }
    if (!std::isfinite(f_d_[k] / stiffness_)) {
      throw std::invalid_argument("InteractionTrajectory: the offset delta_off = f_d / stiffness_x_N_per_m = " +
                                  num(f_d_[k]) + " / " + num(stiffness_) + " overflows at theta " + num(theta_[k]));
    }
    p_WF_[k] = footpoints[k].p_WF;
    R[k] = desired_rotation(footpoints[k].n_WF, roll[k]);
    if (!R[k]) degenerate_.push_back(k);
  }
  // Degenerate samples borrow the y axis of a neighbour already resolved (see the header).
  const auto first_valid = static_cast<std::size_t>(
      std::find_if(R.begin(), R.end(), [](const auto& r) { return r.has_value(); }) - R.begin());
  const auto resolve = [&](std::size_t k, std::optional<std::size_t> neighbour) {
    const Eigen::Vector3d x = -footpoints[k].n_WF.normalized();
    if (neighbour) R[k] = from_y_reference(x, R[*neighbour]->col(1));
    if (!R[k]) R[k] = from_secondary_axis(x, roll[k]);
  };
  for (std::size_t k = first_valid; k-- > 0;) {
    resolve(k, first_valid < n ? std::optional<std::size_t>(k + 1) : std::nullopt);
  }
  for (std::size_t k = first_valid + 1; k < n; ++k) {
    if (!R[k]) resolve(k, k - 1);
  }
  q_WD_.reserve(n);
  for (const auto& r : R) q_WD_.emplace_back(*r);
}

InteractionTrajectory::InteractionTrajectory(std::vector<double> theta, const std::vector<Footpoint>& footpoints,
                                             const ThetaProfile& f_d_N, const std::vector<Eigen::Matrix3d>& R_WD,
                                             const InteractionParams& params)
    : InteractionTrajectory(std::move(theta), footpoints, f_d_N, constant_profile(0.0), params) {
  const double k_t = params.stiffness_tangential_N_per_m;
  if (!std::isfinite(k_t) || k_t <= 0.0) {
    throw std::invalid_argument("InteractionTrajectory: expected stiffness_tangential_N_per_m finite and > 0 "
                                "with given rotations, got " + num(k_t));
  }
  if (R_WD.size() != footpoints.size()) {
    throw std::invalid_argument("InteractionTrajectory: expected one R_WD per footpoint (" +
                                std::to_string(footpoints.size()) + "), got " + std::to_string(R_WD.size()));
  }
  const std::size_t n = footpoints.size();
  n_WF_.resize(n);
  o_D_.resize(n);
  degenerate_.clear();
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Matrix3d& R = R_WD[k];
    if (!R.allFinite() || !(R.transpose() * R).isIdentity(1e-6) || std::abs(R.determinant() - 1.0) > 1e-6) {
      throw std::invalid_argument("InteractionTrajectory: R_WD[" + std::to_string(k) + "] is not a rotation matrix");
    }
    n_WF_[k] = footpoints[k].n_WF.normalized();
    const Eigen::Vector3d push_D = R.transpose() * -n_WF_[k];  // the force's direction, in D
    if (push_D.x() <= 1e-6) {
      throw std::invalid_argument("InteractionTrajectory: R_WD[" + std::to_string(k) +
                                  "]'s tool axis is 90 degrees or more off the normal");
    }
    o_D_[k] = f_d_[k] * Eigen::Vector3d(push_D.x() / stiffness_, push_D.y() / k_t, push_D.z() / k_t);
    q_WD_[k] = Eigen::Quaterniond(R);
  }
}

Eigen::Matrix3d InteractionTrajectory::sample_R_WD(std::size_t k) const {
  if (k >= q_WD_.size()) {
    throw std::invalid_argument("InteractionTrajectory::sample_R_WD: expected k < " +
                                std::to_string(q_WD_.size()) + ", got " + std::to_string(k));
  }
  return q_WD_[k].toRotationMatrix();
}

DesiredState InteractionTrajectory::at(double t) const {
  if (!std::isfinite(t)) {
    throw std::invalid_argument("InteractionTrajectory::at: expected a finite t, got " + num(t));
  }
  DesiredState out;
  out.t = std::clamp(t, 0.0, duration());
  const double s = timing_.arc_length_at(out.t);
  const double index = timing_.fractional_index_of_arc_length(s);
  const std::size_t last = size() - 1;
  const std::size_t k = std::min(static_cast<std::size_t>(index), last == 0 ? 0 : last - 1);
  const std::size_t k1 = std::min(k + 1, last);
  const double u = index - static_cast<double>(k);  // 1 at the very end, else in [0, 1)
  const auto lerp = [u](const auto& a, const auto& b) { return a + u * (b - a); };

  const Eigen::Quaterniond q = q_WD_[k].slerp(u, q_WD_[k1]);
  const Eigen::Matrix3d R_WD = q.toRotationMatrix();
  out.arc_length = s - timing_.arc_length_table().front();
  out.theta = lerp(theta_[k], theta_[k1]);
  out.f_d = lerp(f_d_[k], f_d_[k1]);
  out.delta_off = out.f_d / stiffness_;               // (8)
  out.p_WF = lerp(p_WF_[k], p_WF_[k1]);
  if (!o_D_.empty()) return at_given_rotations(out, k, k1, u, R_WD);
  out.n_W = -R_WD.col(0);                             // x̂_D = −n̂_p
  out.X_WD.linear() = R_WD;
  out.X_WD.translation() = out.p_WF - out.delta_off * out.n_W;  // (7)

  // Twist: R(u) = R_k exp(u ω̂_k) for ω_k = log(R_kᵀ R_k+1), so ω_W = R_k ω_k u̇, and
  // ṗ_WD = u̇ (Δp_WF − Δδ n̂) − δ (ω_W × n̂) since dn̂/dt = ω_W × n̂.
  const auto& s_table = timing_.arc_length_table();
  const double ds = s_table[k1] - s_table[k];
  const double u_dot = ds > 0.0 ? timing_.speed_at(out.t) / ds : 0.0;
  Eigen::Quaterniond q_rel = q_WD_[k].conjugate() * q_WD_[k1];
  if (q_rel.w() < 0.0) q_rel.coeffs() *= -1.0;  // the short way, as slerp takes
  const Eigen::AngleAxisd aa(q_rel);
  const Eigen::Vector3d w_W = q_WD_[k] * (aa.angle() * aa.axis()) * u_dot;
  const double d_delta = (f_d_[k1] - f_d_[k]) / stiffness_;
  out.V_WD_W.head<3>() = w_W;
  out.V_WD_W.tail<3>() = u_dot * (p_WF_[k1] - p_WF_[k] - d_delta * out.n_W) -
                         out.delta_off * w_W.cross(out.n_W);

  out.F_D.tail<3>() = Eigen::Vector3d(out.f_d, 0.0, 0.0);
  out.F_D_W.tail<3>() = out.f_d * R_WD.col(0);
  return out;
}

DesiredState InteractionTrajectory::at_given_rotations(DesiredState out, std::size_t k, std::size_t k1, double u,
                                                       const Eigen::Matrix3d& R_WD) const {
  const Eigen::Vector3d n_mix = n_WF_[k] + u * (n_WF_[k1] - n_WF_[k]);
  out.n_W = n_mix.norm() > 1e-9 ? Eigen::Vector3d(n_mix.normalized()) : n_WF_[k];
  const Eigen::Vector3d o_D = o_D_[k] + u * (o_D_[k1] - o_D_[k]);
  out.delta_off = out.f_d / stiffness_;
  out.X_WD.linear() = R_WD;
  out.X_WD.translation() = out.p_WF + R_WD * o_D;
  const auto& s_table = timing_.arc_length_table();
  const double ds = s_table[k1] - s_table[k];
  const double u_dot = ds > 0.0 ? timing_.speed_at(out.t) / ds : 0.0;
  Eigen::Quaterniond q_rel = q_WD_[k].conjugate() * q_WD_[k1];
  if (q_rel.w() < 0.0) q_rel.coeffs() *= -1.0;
  const Eigen::AngleAxisd aa(q_rel);
  const Eigen::Vector3d w_W = q_WD_[k] * (aa.angle() * aa.axis()) * u_dot;
  out.V_WD_W.head<3>() = w_W;
  out.V_WD_W.tail<3>() = u_dot * (p_WF_[k1] - p_WF_[k] + R_WD * (o_D_[k1] - o_D_[k])) + w_W.cross(R_WD * o_D);
  out.F_D_W.tail<3>() = -out.f_d * out.n_W;
  out.F_D.tail<3>() = R_WD.transpose() * out.F_D_W.tail<3>();
  return out;
}

}  // namespace vbic::planning
