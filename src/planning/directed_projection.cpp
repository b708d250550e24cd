#include "vbic/planning/directed_projection.hpp"

#include "projection_methods.hpp"
#include "ray_frame_index.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::planning {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("ProjectionParams: " + message);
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
  const auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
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
    if (thickness.empty()) return 0.0;
    std::nth_element(thickness.begin(), thickness.begin() + static_cast<std::ptrdiff_t>(thickness.size() / 2), thickness.end());
    return thickness[thickness.size() / 2];
  };
  double noise = median_thickness(0.0);
  for (int round = 0; round < 2; ++round) {
    noise = median_thickness(std::max(6.0 * noise, 5.0 * s.median_spacing_m));
  }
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
  if (!direction.allFinite() || direction.norm() < 1e-12) {
    throw std::invalid_argument("DirectedProjector: direction must be finite and non-zero");
  }
  params.validate();
  impl_ = std::make_unique<Impl>(cloud, direction.normalized(), params);
}

DirectedProjector::~DirectedProjector() = default;
DirectedProjector::DirectedProjector(DirectedProjector&&) noexcept = default;
DirectedProjector& DirectedProjector::operator=(DirectedProjector&&) noexcept = default;

Footpoint DirectedProjector::project(const Eigen::Vector3d& p_WS) const {
  if (!impl_) throw std::logic_error("DirectedProjector::project: the projector was moved from");
  if (!p_WS.allFinite()) throw std::invalid_argument("DirectedProjector::project: the curve point is not finite");
  const detail::ProjectionContext ctx{impl_->index, impl_->params, impl_->scale};
  const Eigen::Matrix3d& R_RW = impl_->index.R_RW();
  const Eigen::Vector3d q_S = R_RW * p_WS;
  Footpoint fp;
  switch (impl_->params.method) {
    case ProjectionMethod::fit: fp = detail::project_fit(ctx, q_S); break;
    case ProjectionMethod::dp: fp = detail::project_dp(ctx, q_S, false); break;
    case ProjectionMethod::dp_full: fp = detail::project_dp(ctx, q_S, true); break;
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
