#include "vbic/autonomy/contact_attitude.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vbic::autonomy {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::size_t kMaxSamples = 100000;
constexpr double kDeviationCostNPerDeg = 0.005;  // N of margin traded per degree off the nominal
constexpr double kChangeCostNPerDeg = 0.01;      // ... per degree of change from the previous sample

struct Choice {
  double psi = 0.0;
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
};

bool is_rotation(const Eigen::Matrix3d& R) {
  return R.allFinite() && (R.transpose() * R).isIdentity(1e-6) && std::abs(R.determinant() - 1.0) < 1e-6;
}

Eigen::Matrix3d frame(const Eigen::Matrix3d& R_nom, const Choice& c) {
  const Eigen::Vector3d axis_W = R_nom * Eigen::Vector3d(0.0, c.a.x(), c.a.y());
  const double angle = axis_W.norm();
  const Eigen::Matrix3d tilt =
      angle > 0 ? Eigen::AngleAxisd(angle, axis_W / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
  return tilt * R_nom * Eigen::AngleAxisd(c.psi, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

}  // namespace

ContactAttitudePlan plan_contact_attitude(const robot::MultirotorDescription& robot, const std::vector<ContactSample>& samples,
                                          const ContactAttitudeParams& p) {
  if (samples.empty() || samples.size() > kMaxSamples) {
    throw std::invalid_argument("plan_contact_attitude: expected 1 to 100000 samples, got " + std::to_string(samples.size()));
  }
  const auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!in(p.max_tilt_rad, 0.0, 30.0 * kDeg)) throw std::invalid_argument("plan_contact_attitude: expected max_tilt_rad in [0, 30 deg]");
  if (!in(p.friction, 0.0, 10.0)) throw std::invalid_argument("plan_contact_attitude: expected friction in [0, 10]");
  if (!in(p.disturbance_N, 0.0, 1e6)) throw std::invalid_argument("plan_contact_attitude: expected disturbance_N in [0, 1e6] N");
  if (!in(p.min_margin_N, -1e6, 1e6) || !in(p.comfort_margin_N, p.min_margin_N, 1e6)) {
    throw std::invalid_argument("plan_contact_attitude: expected finite min_margin_N <= comfort_margin_N");
  }
  if (!in(p.gust_std_N, 0.0, 1e6) || !in(p.sigmas, 0.0, 10.0)) {
    throw std::invalid_argument("plan_contact_attitude: expected gust_std_N in [0, 1e6] N and sigmas in [0, 10]");
  }
  if (p.correction_std_N.size() > 0 &&
      (p.correction_std_N.size() != static_cast<Eigen::Index>(robot.rotors.size()) || !p.correction_std_N.allFinite() ||
       p.correction_std_N.minCoeff() < 0)) {
    throw std::invalid_argument("plan_contact_attitude: expected correction_std_N empty or one finite σ >= 0 per rotor");
  }
  if (p.smoothing_samples < 0 || p.smoothing_samples > 1000) {
    throw std::invalid_argument("plan_contact_attitude: expected smoothing_samples in [0, 1000]");
  }
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const ContactSample& s = samples[k];
    const std::string which = "plan_contact_attitude: sample " + std::to_string(k);
    if (!s.n_W.allFinite() || std::abs(s.n_W.norm() - 1.0) > 1e-6) throw std::invalid_argument(which + ": expected a unit normal");
    if (!in(s.f_d_N, 0.0, 1e6)) throw std::invalid_argument(which + ": expected f_d_N in [0, 1e6] N");
    if (!in(s.accel_mps2, 0.0, 1e3)) throw std::invalid_argument(which + ": expected accel_mps2 in [0, 1000]");
    if (!s.slide_direction_W.allFinite() ||
        (!s.slide_direction_W.isZero(0.0) && (std::abs(s.slide_direction_W.norm() - 1.0) > 1e-6 ||
                                               std::abs(s.slide_direction_W.dot(s.n_W)) > 1e-3))) {
      throw std::invalid_argument(which + ": expected slide_direction_W zero or a unit vector tangent to the surface");
    }
    if (!is_rotation(s.R_WD_nominal) || (s.R_WD_nominal.col(0) + s.n_W).norm() > 1e-3) {
      throw std::invalid_argument(which + ": expected R_WD_nominal a rotation whose x axis is -n_W");
    }
  }
  const control::WrenchEnvelope envelope(robot);
  const Eigen::Matrix3d R_BE = robot.tool.X_BE.linear();
  const auto check = [&](const ContactSample& s, const Eigen::Matrix3d& R_WD) {
    control::EnvelopeUncertainty u;
    u.force_at_com_N = p.disturbance_N + robot.mass_kg * s.accel_mps2;
    u.friction_N = p.friction * s.f_d_N;
    u.gust_std_N = p.gust_std_N;
    u.correction_std_N = p.correction_std_N;
    u.sigmas = p.sigmas;
    Eigen::Vector3d f_W = -s.f_d_N * s.n_W;
    if (p.friction_along_path && !s.slide_direction_W.isZero(0.0)) {
      f_W += p.friction * s.f_d_N * s.slide_direction_W;  // the tool drags the surface along
      u.friction_N = 0.0;
    }
    return envelope.check(R_WD * R_BE.transpose(), f_W, s.n_W, u);
  };
  // The grid of candidates.
  std::vector<double> psis{0.0};
  if (p.roll_free) {
    for (int d = -175; d <= 180; d += 5) {
      if (d != 0) psis.push_back(d * kDeg);
    }
  }
  std::vector<Eigen::Vector2d> tilts{Eigen::Vector2d::Zero()};
  if (p.max_tilt_rad > 0) {
    for (int i = -2; i <= 2; ++i) {
      for (int j = -2; j <= 2; ++j) {
        const Eigen::Vector2d a = Eigen::Vector2d(i, j) * (p.max_tilt_rad / 2.0);
        if ((i || j) && a.norm() <= p.max_tilt_rad * (1 + 1e-9)) tilts.push_back(a);
      }
    }
  }
  const std::size_t n = samples.size();
  ContactAttitudePlan plan;
  std::vector<Choice> chosen(n);
  for (std::size_t k = 0; k < n; ++k) {
    double best = -INFINITY;
    for (const double psi : psis) {
      for (const Eigen::Vector2d& a : tilts) {
        const Choice c{psi, a};
        const double margin = check(samples[k], frame(samples[k].R_WD_nominal, c)).worst_margin_N;
        const double deviation_deg = (std::abs(psi) + a.norm()) / kDeg;
        double score = std::min(margin, p.comfort_margin_N) - kDeviationCostNPerDeg * deviation_deg;
        if (k > 0) {
          const double dpsi = std::remainder(psi - chosen[k - 1].psi, 2 * std::numbers::pi);
          score -= kChangeCostNPerDeg * (std::abs(dpsi) + (a - chosen[k - 1].a).norm()) / kDeg;
        }
        if (score > best) {
          best = score;
          chosen[k] = c;
        }
      }
    }
  }
  // Smoothing along the path: ψ unwrapped, then a moving average of (ψ, a).
  for (std::size_t k = 1; k < n; ++k) {
    chosen[k].psi = chosen[k - 1].psi + std::remainder(chosen[k].psi - chosen[k - 1].psi, 2 * std::numbers::pi);
  }
  const auto w = static_cast<std::ptrdiff_t>(p.smoothing_samples);
  plan.R_WD.resize(n);
  plan.margin_N.resize(n);
  plan.worst_rotor.resize(n);
  plan.nominal_margin_N.resize(n);
  plan.tilt_rad.resize(n);
  plan.roll_rad.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    Choice c;
    int count = 0;
    for (std::ptrdiff_t j = static_cast<std::ptrdiff_t>(k) - w; j <= static_cast<std::ptrdiff_t>(k) + w; ++j) {
      if (j < 0 || j >= static_cast<std::ptrdiff_t>(n)) continue;
      c.psi += chosen[static_cast<std::size_t>(j)].psi;
      c.a += chosen[static_cast<std::size_t>(j)].a;
      ++count;
    }
    c.psi /= count;
    c.a /= count;
    if (c.a.norm() > p.max_tilt_rad) c.a *= p.max_tilt_rad / c.a.norm();
    const bool nominal = c.psi == 0.0 && c.a.isZero(0.0);
    plan.R_WD[k] = nominal ? samples[k].R_WD_nominal : frame(samples[k].R_WD_nominal, c);
    plan.deviates = plan.deviates || !nominal;
    const control::EnvelopeCheck e = check(samples[k], plan.R_WD[k]);
    plan.margin_N[k] = e.worst_margin_N;
    plan.worst_rotor[k] = e.worst_rotor;
    plan.nominal_margin_N[k] = check(samples[k], samples[k].R_WD_nominal).worst_margin_N;
    plan.tilt_rad[k] = std::acos(std::clamp(-plan.R_WD[k].col(0).dot(samples[k].n_W), -1.0, 1.0));
    plan.roll_rad[k] = c.psi;
    if (!plan.first_infeasible && e.worst_margin_N < p.min_margin_N) {
      plan.first_infeasible = k;
      plan.infeasible_rotor = e.worst_rotor;
      plan.infeasible_at_upper = e.worst_at_upper;
    }
  }
  return plan;
}

}  // namespace vbic::autonomy
