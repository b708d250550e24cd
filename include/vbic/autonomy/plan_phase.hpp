#pragma once
/// \file
/// The plan phase (Sec. III-A, II-D): the user's curve projected onto the map (the feature map
/// first, the dense cloud where it has holes), gaps bridged, footpoints smoothed along the path,
/// the interaction trajectory made, and every sample's attitude checked against the wrench
/// envelope (and, where the nominal one is short of margin, chosen inside it) before the vehicle
/// leaves for the contact. plan_contact() flies nothing: it can run on any map.

#include "vbic/autonomy/contact_attitude.hpp"
#include "vbic/autonomy/mission_flight.hpp"
#include "vbic/autonomy/mission_params.hpp"
#include "vbic/autonomy/mission_phase.hpp"
#include "vbic/autonomy/mission_products.hpp"
#include "vbic/control/impedance_controller.hpp"
#include "vbic/geometry/point_cloud.hpp"
#include "vbic/robot/multirotor.hpp"

#include <optional>
#include <string>

namespace vbic::autonomy {

/// The plan's wrench envelope: a path whose worst-case rotor margin falls below
/// kMinRotorMarginN anywhere is infeasible; the nominal attitude is kept where it has
/// kComfortRotorMarginN; declared wind gusts count as kWindSigmas σ in any direction.
inline constexpr double kMinRotorMarginN = 0.25;
inline constexpr double kComfortRotorMarginN = 2.0;  // the bundled missions' least is 2.15 N (blade)
inline constexpr double kWindSigmas = 3.0;
/// Fewer map points than this and there is nothing to plan on.
inline constexpr std::size_t kMinPlanPoints = 50;

struct PlanOutcome {
  /// too_few_map_points, footpoint_not_ok or infeasible; the message says where and why.
  std::optional<PhaseFailure> failure;
  ContactPlan plan;  ///< as far as it got (empty before the projection)
};

/// Plans the contact on `map_W` (and `dense_W`, which may be empty) for the params' curve, force
/// and timing, with the interaction gains `contact_gains` of `robot`. Throws
/// std::invalid_argument for params MissionParams::validate() rejects or gains of another robot.
[[nodiscard]] PlanOutcome plan_contact(const MissionParams& params, const robot::MultirotorDescription& robot,
                                       const control::ImpedanceGains& contact_gains, const geometry::PointCloud& map_W,
                                       const geometry::PointCloud& dense_W);

/// "; attitude chosen inside the wrench envelope: …" for a plan whose attitude deviates from the
/// nominal one (margins, tilt, roll), else empty: what the plan's report adds.
[[nodiscard]] std::string describe_attitude(const ContactAttitudePlan& attitude);

/// "; normals: 3 surer from the dense cloud, 1 still uncertain (sigma > 2.5 deg)" when the
/// projection met normals less sure than `max_normal_sigma_deg`, else empty (the plan phase's
/// message, so that plans that never meet one read as before).
[[nodiscard]] std::string describe_uncertain_normals(const planning::CurveProjection& projection, double max_normal_sigma_deg);

/// The phase: plan_contact() on the map, the plan told to the observer, the report.
[[nodiscard]] PlanOutcome plan(MissionFlight& flight, const MapProducts& map);

}  // namespace vbic::autonomy
