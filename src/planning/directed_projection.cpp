#include "vbic/planning/directed_projection.hpp"

#include "projection_methods.hpp"
#include "ray_frame_index.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace vbic::planning {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("ProjectionParams: " + message);
}

// The scatter of one sheet around a sampled point, from a neighbourhood of several hundred
// points: the residuals of a least-squares quadric height field over the neighbourhood's
// principal plane (so curvature does not count as noise). Two parallel sheets closer than a
// few noise levels (a thin plate's faces) look like one thick sheet, but their residuals are
// flatter than a Gaussian: for two equal sheets ±a around the fit, each with scatter s, the
// variance is m2 = s² + a² and the fourth moment m4 = 3s⁴ + 6s²a² + a⁴, so a⁴ = (3 m2² − m4)/2.
// Where the excess kurtosis is more than 2.5 standard errors below zero (one Gaussian sheet:
// less than once in 100 patches) the sheets' own scatter m2 − a² is returned, else m2. The
// moments are taken within 3.5 robust standard deviations (from the median absolute residual),
// so a few strays cannot hide the flattening.
// Returns NaN for a neighbourhood too small to tell.
double sheet_scatter(const std::vector<Eigen::Vector3d>& P, const std::vector<int>& nb, double radius) {
  if (nb.size() < 100) return std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int j : nb) c += P[static_cast<std::size_t>(j)];
  c /= static_cast<double>(nb.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int j : nb) {
    const Eigen::Vector3d d = P[static_cast<std::size_t>(j)] - c;
    C.noalias() += d * d.transpose();
  }
  const Eigen::Matrix3d F = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvectors();  // col 0: normal
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  std::vector<Vec6> phi(nb.size());
  std::vector<double> w(nb.size());
  for (std::size_t k = 0; k < nb.size(); ++k) {
    const Eigen::Vector3d l = F.transpose() * (P[static_cast<std::size_t>(nb[k])] - c);
    const double u = l.y() / radius, v = l.z() / radius;
    phi[k] << 1.0, u, v, u * u, u * v, v * v;
    w[k] = l.x();
  }
  // Least squares, then twice more on the points within the limit: strays would bend the fit.
  std::vector<double> e(nb.size()), magnitude(nb.size());
  double limit = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 3; ++pass) {
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Vec6 b = Vec6::Zero();
    for (std::size_t k = 0; k < nb.size(); ++k) {
      if (pass > 0 && std::abs(e[k]) > limit) continue;
      A.noalias() += phi[k] * phi[k].transpose();
      b += w[k] * phi[k];
    }
    const Vec6 coeffs = A.ldlt().solve(b);
    for (std::size_t k = 0; k < nb.size(); ++k) {
      e[k] = w[k] - coeffs.dot(phi[k]);
      magnitude[k] = std::abs(e[k]);
    }
    // The limit from the median absolute residual: strays would inflate a standard deviation.
    const auto middle = magnitude.begin() + static_cast<std::ptrdiff_t>(magnitude.size() / 2);
    std::nth_element(magnitude.begin(), middle, magnitude.end());
    limit = 3.5 * 1.4826 * *middle;
  }
  // Strays spread evenly through the ball add their own share to the window's moments. At a
  // residual e the ball's cross-section is π(r² − e²), so with β strays per unit volume the
  // window |e| ≤ L holds 2πβ I0(L) of them, with sums of squares and fourth powers 2πβ I2(L)
  // and 2πβ I4(L), I_k(X) = ∫₀ˣ eᵏ (r² − e²) de. β is read from the band just outside the
  // window, L < |e| ≤ min(2L, r), where a sheet (or two) leaves nothing, and the strays'
  // share is taken off.
  double n = 0, m2 = 0, m4 = 0, outside = 0;
  const double outer = std::min(2.0 * limit, radius);
  for (double r : e) {
    const double a = std::abs(r);
    if (a > limit) {
      outside += a <= outer ? 1.0 : 0.0;
      continue;
    }
    n += 1;
    m2 += r * r;
    m4 += r * r * r * r;
  }
  const double R2 = radius * radius;
  const auto I = [&](int k, double x) {
    return R2 * std::pow(x, k + 1) / (k + 1) - std::pow(x, k + 3) / (k + 3);
  };
  if (outer > limit) {
    const double per_volume = outside / (2.0 * (I(0, outer) - I(0, limit)));  // β π, in fact
    n -= 2.0 * per_volume * I(0, limit);
    m2 -= 2.0 * per_volume * I(2, limit);
    m4 -= 2.0 * per_volume * I(4, limit);
  }
  if (n < 100 || !(m2 > 0) || !(m4 > 0)) return std::numeric_limits<double>::quiet_NaN();
  m2 /= n;
  m4 /= n;
  const double excess_kurtosis = m4 / (m2 * m2) - 3.0;
  if (excess_kurtosis > -2.5 * std::sqrt(24.0 / n)) return std::sqrt(m2);
  return std::sqrt(std::max(m2 - std::sqrt(std::max(0.0, 0.5 * (3.0 * m2 * m2 - m4))), 0.0));
}

// The upper median of a non-empty sample (reorders it). Every caller checks for emptiness
// first: a cloud of one or two points leaves some samples empty.
double median(std::vector<double>& v) {
  if (v.empty()) throw std::logic_error("estimate_scale: median of an empty sample");
  const auto middle = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), middle, v.end());
  return *middle;
}

// The point spacing over an evenly strided sample of the cloud: the scale every derived default
// is expressed in. The median nearest-neighbour distance, unless the points come in clusters
// (a feature map has near-duplicates, one per detection scale): then the median distance to
// the 8th neighbour, scaled so that both agree on an evenly random sampling (for a Poisson
// process in the plane the medians are 0.470/√ρ and 1.563/√ρ, a ratio of 0.30), measures the
// surface's density where the nearest neighbour does not.
CloudScale estimate_scale(const detail::RayFrameIndex& index, const geometry::PointCloud& cloud) {
  CloudScale s;
  s.extent_m = geometry::bounds_of(cloud).diagonal();
  const std::size_t n = index.size();
  const std::size_t samples = std::min<std::size_t>(n, 2000);
  std::vector<double> d, d8;
  d.reserve(samples);
  // Sample points are drawn in the cloud's order (the index stores its own), so the scale
  // depends on the cloud alone.
  const auto sample_point = [&](std::size_t k, std::size_t count) -> Eigen::Vector3d {
    return index.R_RW() * cloud.points[k * n / count];
  };
  for (std::size_t k = 0; k < samples; ++k) {
    const auto v = index.neighbour_distances(sample_point(k, samples), 8);  // one query for both
    if (std::isfinite(v.nearest)) d.push_back(v.nearest);
    if (std::isfinite(v.kth)) d8.push_back(v.kth);
  }
  if (d.empty()) {
    s.median_spacing_m = std::max(s.extent_m, 1e-3) * 1e-2;  // a single (repeated) point
  } else {
    s.median_spacing_m = median(d);
    if (!d8.empty()) s.median_spacing_m = std::max(s.median_spacing_m, 0.30 * median(d8));
  }
  // Noise: the median thickness (spread across the least-squares plane) of neighbourhoods
  // around sampled points. A neighbourhood no wider than the noise is a round blob whose
  // thickness says nothing, so the radius is refined to several times the estimate.
  const auto& P = index.points();
  const std::size_t patches = std::min<std::size_t>(n, 300);
  std::vector<int> nb;
  const auto median_thickness = [&](double radius) {
    std::vector<double> thickness;
    for (std::size_t k = 0; k < patches; ++k) {
      const Eigen::Vector3d q = sample_point(k, patches);
      if (radius > 0) {
        (void)index.ball_sample(q, radius, 400, nb);  // a subsample caps the cost
      } else {
        index.nearest(q, 24, 3.0 * s.median_spacing_m, nb);
      }
      if (nb.size() < 8) continue;
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
      double count = 0;
      for (int j : nb) {
        const Eigen::Vector3d& x = P[static_cast<std::size_t>(j)];
        c += x;
        C += x * x.transpose();
        count += 1;
      }
      c /= count;
      C = C / count - c * c.transpose();
      thickness.push_back(std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvalues()[0])));
    }
    return thickness.empty() ? 0.0 : median(thickness);
  };
  double noise = median_thickness(0.0);
  for (int round = 0; round < 2; ++round) {
    noise = median_thickness(std::max(6.0 * noise, 5.0 * s.median_spacing_m));
  }
  // Last, the scatter of one sheet (sheet_scatter) over neighbourhoods grown to hold about
  // 600 points, enough to see two sheets in one: a thin plate's thickness is not its noise.
  std::vector<double> scatter;
  const double r0 = std::max(6.0 * noise, 5.0 * s.median_spacing_m);
  for (std::size_t k = 0; k < patches; ++k) {
    const Eigen::Vector3d q = sample_point(k, patches);
    const double kept = index.ball_sample(q, r0, 600, nb);
    const double held = static_cast<double>(nb.size()) / kept;
    const double r = r0 * std::clamp(std::sqrt(600.0 / std::max(held, 1.0)), 1.0, 3.0);
    if (r > 1.05 * r0) (void)index.ball_sample(q, r, 600, nb);
    const double e = sheet_scatter(P, nb, r);
    if (std::isfinite(e)) scatter.push_back(e);
  }
  // Only when enough patches could tell (for a cloud of a few points, none can: patches / 3
  // is then 0, and the median of nothing is no number).
  if (!scatter.empty() && scatter.size() >= patches / 3) noise = median(scatter);
  s.noise_m = noise;
  return s;
}

}  // namespace

std::string_view to_string(ProjectionMethod method) {
  switch (method) {
    case ProjectionMethod::fit: return "fit";
    case ProjectionMethod::dp: return "dp";
    case ProjectionMethod::dp_full: return "dp_full";
  }
  return "unknown";
}

ProjectionMethod parse_projection_method(std::string_view text) {
  if (text == "fit") return ProjectionMethod::fit;
  if (text == "dp") return ProjectionMethod::dp;
  if (text == "dp_full" || text == "dp-full") return ProjectionMethod::dp_full;
  throw std::invalid_argument("unknown projection method '" + std::string(text) + "'; expected fit, dp or dp_full");
}

void ProjectionParams::validate() const {
  const auto non_negative = [](double v) { return std::isfinite(v) && v >= 0; };
  require(non_negative(cylinder_radius_m), "cylinder_radius_m must be finite and >= 0 (0 = derive), got " + std::to_string(cylinder_radius_m));
  require(non_negative(tolerance_m), "tolerance_m must be finite and >= 0 (0 = derive), got " + std::to_string(tolerance_m));
  require(non_negative(behind_plane_m), "behind_plane_m must be finite and >= 0 (0 = derive), got " + std::to_string(behind_plane_m));
  require(max_iterations >= 1 && max_iterations <= 1000, "max_iterations must be in [1, 1000], got " + std::to_string(max_iterations));
  require(min_points >= 3, "min_points must be >= 3, got " + std::to_string(min_points));
  require(std::isfinite(max_incidence_deg) && max_incidence_deg > 0 && max_incidence_deg < 90,
          "max_incidence_deg must be in (0, 90), got " + std::to_string(max_incidence_deg));
  require(neighbourhood_points >= 10, "neighbourhood_points must be >= 10, got " + std::to_string(neighbourhood_points));
  require(std::isfinite(target_normal_noise_deg) && target_normal_noise_deg > 0,
          "target_normal_noise_deg must be finite and > 0, got " + std::to_string(target_normal_noise_deg));
  require(normal_neighbours >= 3, "normal_neighbours must be >= 3, got " + std::to_string(normal_neighbours));
}

struct DirectedProjector::Impl {
  Eigen::Vector3d direction;
  detail::RayFrameIndex index;
  CloudScale scale;
  ProjectionParams params;

  Impl(const geometry::PointCloud& cloud, const Eigen::Vector3d& n, const ProjectionParams& p)
      : direction(n), index(cloud, n), scale(estimate_scale(index, cloud)), params(p) {
    if (params.cylinder_radius_m == 0) params.cylinder_radius_m = 4.0 * scale.median_spacing_m;
    if (params.tolerance_m == 0) params.tolerance_m = 1e-3 * scale.median_spacing_m;
    if (params.behind_plane_m == 0) params.behind_plane_m = params.cylinder_radius_m;
  }
};

DirectedProjector::DirectedProjector(const geometry::PointCloud& cloud, const Eigen::Vector3d& direction,
                                     const ProjectionParams& params) {
  geometry::validate_point_cloud(cloud, "DirectedProjector: cloud");
  // A norm that overflows (1e300) would normalise the direction to zero.
  if (!direction.allFinite() || direction.norm() < 1e-12 || !std::isfinite(direction.norm())) {
    throw std::invalid_argument("DirectedProjector: direction must be finite and non-zero, with a finite norm");
  }
  params.validate();
  // No footpoint can be ok on fewer points than a surface estimate rests on: say so here
  // rather than build an index and a scale from a handful of points.
  if (cloud.size() < static_cast<std::size_t>(params.min_points)) {
    throw std::invalid_argument("DirectedProjector: cloud: " + std::to_string(cloud.size()) +
                                " point(s), fewer than min_points = " + std::to_string(params.min_points) +
                                "; expected at least " + std::to_string(params.min_points) + " points");
  }
  impl_ = std::make_unique<Impl>(cloud, direction.normalized(), params);
}

DirectedProjector::~DirectedProjector() = default;
DirectedProjector::DirectedProjector(DirectedProjector&&) noexcept = default;
DirectedProjector& DirectedProjector::operator=(DirectedProjector&&) noexcept = default;

Footpoint DirectedProjector::project(const Eigen::Vector3d& p_WS) const { return project(p_WS, nullptr); }

Footpoint DirectedProjector::project(const Eigen::Vector3d& p_WS, DirectedProjectionTrace* trace) const {
  if (!impl_) throw std::logic_error("DirectedProjector::project: the projector was moved from");
  if (!p_WS.allFinite()) throw std::invalid_argument("DirectedProjector::project: the curve point is not finite");
  if (trace && impl_->params.method == ProjectionMethod::fit) {
    throw std::invalid_argument("DirectedProjector::project: trace: the fit method has no iterations of eqs. (3)-(6); "
                                "expected a projector with method dp or dp_full");
  }
  const detail::ProjectionContext ctx{impl_->index, impl_->params, impl_->scale};
  const Eigen::Matrix3d& R_RW = impl_->index.R_RW();
  const Eigen::Vector3d q_S = R_RW * p_WS;
  if (trace) {
    *trace = DirectedProjectionTrace{};
    trace->p_W_start = p_WS;
    trace->direction_W = impl_->direction;
    trace->cylinder_radius_m = impl_->params.cylinder_radius_m;
  }
  Footpoint fp;
  switch (impl_->params.method) {
    case ProjectionMethod::fit: fp = detail::project_fit(ctx, q_S); break;
    case ProjectionMethod::dp: fp = detail::project_dp(ctx, q_S, false, trace); break;
    case ProjectionMethod::dp_full: fp = detail::project_dp(ctx, q_S, true, trace); break;
  }
  if (fp.ok()) {
    // Rebuild the point from the ray parameter so it lies on its ray exactly (eq. (1)).
    fp.p_WF = p_WS + fp.ray_parameter * impl_->direction;
    fp.n_WF = (R_RW.transpose() * fp.n_WF).normalized();
  } else {
    fp.p_WF.setConstant(std::numeric_limits<double>::quiet_NaN());
    fp.n_WF.setConstant(std::numeric_limits<double>::quiet_NaN());
    fp.ray_parameter = std::numeric_limits<double>::quiet_NaN();
  }
  return fp;
}

std::vector<Footpoint> DirectedProjector::project(const std::vector<Eigen::Vector3d>& p_WS) const {
  std::vector<Footpoint> out;
  out.reserve(p_WS.size());
  for (const auto& p : p_WS) out.push_back(project(p));
  return out;
}

namespace {
template <class T>
const T& require_alive(const T* p) {
  if (!p) throw std::logic_error("DirectedProjector: the projector was moved from");
  return *p;
}
}  // namespace

const ProjectionParams& DirectedProjector::params() const { return require_alive(impl_.get()).params; }
const CloudScale& DirectedProjector::scale() const { return require_alive(impl_.get()).scale; }
const Eigen::Vector3d& DirectedProjector::direction() const { return require_alive(impl_.get()).direction; }

}  // namespace vbic::planning
