#pragma once
// Internal: the steps of the default projection (projection_fit.cpp, the `fit` method): the
// geometry of a local fit, the checks that a fitted layer is the surface, the clean and the
// robust refinement of a footpoint along its ray, and the far twin of a thin sheet.
#include "layered_surface_fit.hpp"
#include "local_jet.hpp"
#include "projection_methods.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <numbers>
#include <optional>
#include <vector>

namespace vbic::planning::detail::fit {

inline constexpr double kDeg = std::numbers::pi / 180.0;

// Least-squares plane of a set of points: centroid and unit normal facing -z (the viewer).
struct Plane {
  Eigen::Vector3d centroid;
  Eigen::Vector3d normal;
  // Where along the ray the points it was fitted to lie (ray-frame z), if known.
  double z_first = -std::numeric_limits<double>::infinity();
  double z_last = std::numeric_limits<double>::infinity();
};

enum class Support { ok, hole, edge };

// Neighbourhoods larger than this are subsampled (RayFrameIndex::ball_sample): the normal's
// precision is then held by a larger radius instead (see the radius rule below), and the cost
// per footpoint stays flat however dense the cloud.
inline constexpr std::size_t kMaxNeighbourhood = 800;

// The normal's jets are fitted on a subsample of at most this many points: enough for the
// cubic terms over the largest disc, at a cost linear in it.
inline constexpr std::size_t kJetNeighbourhood = 4000;

struct Attempt {
  Footpoint footpoint;
  bool surface_found = false;  // false: this cluster is not a surface; try the next one
};

// Neighbourhood radii of one attempt, from the cloud's scale and the start density (points
// per unit area of the surface).
struct RadiusLimits {
  double min = 0;
  double cap = 0;
  double points = 0;  // holds neighbourhood_points at the start density
};

// Orthonormal frame with z = m (columns x, y, z), expressed in the ray frame.
Eigen::Matrix3d frame_from_normal(const Eigen::Vector3d& m);

Plane fit_plane(const std::vector<Eigen::Vector3d>& P, const std::vector<int>& ids);

// Crossing of the ray τ d_L (through the local origin) with the layer; nullopt if none.
std::optional<double> ray_crossing(const SurfaceLayer& layer, const Eigen::Vector3d& d, double r);

// Is the crossing surrounded by the layer's points? A hole leaves an empty disc around it; an
// edge leaves a wide empty sector. Both tests use the layer's own density and count several
// points, so a stray outlier near the crossing cannot make a hole or an edge look sampled.
Support check_support(const std::vector<Eigen::Vector2d>& xy, double radius);

// RayFrameIndex::ball_sample without the points behind the front sheet, if a far twin was
// found along the ray; returns the fraction of the ball sampled.
double ball_sample(const ProjectionContext& ctx, const Eigen::Vector3d& q, double r, std::size_t cap,
                   std::vector<int>& nb);

// The largest neighbourhood radius a quadric height field is trusted over: well inside the
// radius of curvature the fit measured.
double curvature_radius_limit(const SurfaceLayer& layer, double r);

// The largest neighbourhood a local fit may use: 30 point spacings, and a tenth of the
// cloud's extent (a sparse cloud's spacing would otherwise let one neighbourhood span the
// whole object).
double largest_local_radius(const ProjectionContext& ctx);

RadiusLimits radius_limits(const ProjectionContext& ctx, double density);

// The radius at which the normal's noise meets the target: a plane fit's slope has std
// 2σ / (r² √(πλ)) over a disc of density λ; past the subsample cap the count stops growing
// with r, and the std is 2σ / (r √cap).
double radius_for_normal_noise(double sigma, double lambda, double target_deg);

// Is a fitted layer a surface? Thin against the ball (checked by the caller), sampled about
// as densely as the cloud (a far sparser sheet is a chance alignment of strays), and spread
// across the ball (a uniform disc has variance r²/4 per axis; half a disc, an edge, passes).
bool is_surface_sheet(const ProjectionContext& ctx, const SurfaceLayer& layer, const std::vector<Eigen::Vector3d>& local,
                      double r, double thinning);

// Does the sheet go on beyond the ball, as a surface does and a cluster of outliers does
// not? The fitted quadric, extended to the ring between r and √2 r around the ball's axis
// (of the same area as the disc inside r), must hold points within its scatter there: a
// surface sampled evenly puts as many there as inside r; at least 40 % of them are asked for
// (an edge or a strip across the ball still passes, a curved surface's quadric still holds
// that close), while a sheet fitted to a compact cluster (whose extension meets nothing, or
// cuts the true surface along a line) has next to none there. Fewer than 20 points inside
// say too little to reject anything.
bool extends_beyond(const ProjectionContext& ctx, const SurfaceLayer& layer, const Eigen::Matrix3d& F,
                    const Eigen::Vector3d& p0, double r);

double responsibility_sum(const SurfaceLayer& layer);

// The normal of the plane that holds the most points of `ids` within ±band (MSAC over planes
// through point triples, drawn deterministically), refined by least squares on those points;
// facing the viewer (-z). A cluster holds fewer points than a surface across a wide enough
// ball; nullopt when no plane holds 20 points or it lies along the ray.
std::optional<Eigen::Vector3d> robust_plane_normal(const std::vector<Eigen::Vector3d>& P, const std::vector<int>& ids,
                                                   double band);

// Where an attempt starts: the crossing of the ray with the run's plane, and its normal. The
// start plane of a small run can be far off; the fits correct it. Only a plane nearly along
// the ray is useless as a start: begin at the run's centroid, facing the ray, then.
void start_from_plane(const Plane& start, const Eigen::Vector3d& q_S, Eigen::Vector3d& m, double& t);

// The last step of an attempt: is the crossing surrounded by the layer's points (tested in the
// tangent plane at the footpoint)? Sets the footpoint's status, and its point and normal if ok.
void finish_footpoint(const ProjectionContext& ctx, const Eigen::Vector3d& q_S, double t, const Eigen::Vector3d& m,
                      const std::vector<int>& nb, const SurfaceLayer& layer, double r, Footpoint& fp);

// The points of `nb` in the local frame F centred at p0.
void to_local(const std::vector<Eigen::Vector3d>& P, const std::vector<int>& nb, const Eigen::Matrix3d& F,
              const Eigen::Vector3d& p0, std::vector<Eigen::Vector3d>& local);

// Does the sheet fill the whole disc around the crossing (centre c, radius r)? Sixteen cells
// of equal area (8 sectors, inside and outside r/√2) must each hold a fair share of its
// points. An edge, a hole or a gap anywhere in the ball fails, and with it the fast path:
// only a fully sampled disc makes the density that the hole and edge tests rely on true.
bool fills_the_disc(const std::vector<Eigen::Vector3d>& local, const SurfaceLayer& layer, const Eigen::Vector2d& c,
                    double r);

// The clean case, cheaply: one sheet with the cloud's noise around the ray. A trimmed
// least-squares quadric (fit_single_sheet) at the radius the normal-noise target asks for,
// refitted at its crossing until that stays put. Gives up as soon as anything looks unusual
// (residuals with structure, a sparse or lopsided sheet, a grazing ray, a hole or an edge),
// leaving the decision to the robust mixture fit (`refine`).
std::optional<Footpoint> refine_clean_sheet(const ProjectionContext& ctx, const Eigen::Vector3d& q_S, const Plane& start,
                                            double density);

// The robust path: a mixture of one or two quadric sheets and a uniform background
// (fit_layers), from the plane of one run of the selection cylinder.
Attempt refine(const ProjectionContext& ctx, const Eigen::Vector3d& q_S, const Plane& start, double density);

// Two sheets along the ray in one run (a thin plate's faces, closer than the cylinder radius):
// two parallel planes with Gaussian scatter, one normal and two offsets, fitted by EM to the
// ball of three cylinder radii around the run (the cylinder alone holds too few points to
// tilt a plane right). Two modes further apart than twice the sum of their spreads, with next
// to nothing between them, are two sheets whatever the noise (one sheet split in two gives a
// ratio of 1.3, a curved one's uniform spread of heights 1.7, and fills the middle): the
// front one is kept, as the first surface along the ray, and the half-space behind the
// midpoint is left out of the fits. Closer modes, or a mode that is a compact cluster (outliers
// in front of a surface), are the mixture fit's to separate.
std::optional<FarSheetClip> far_twin(const ProjectionContext& ctx, std::vector<int>& run, const Plane& plane,
                                     double R);

}  // namespace vbic::planning::detail::fit
