#include "pose_search.hpp"
#include "tracker.hpp"

#include <Eigen/Geometry>

#include <chrono>
#include <numbers>
#include <string>
#include <utility>

namespace vbic::perception::detail {

namespace {

int matched_count(const std::vector<int>& point_of_feature) {
  int matches = 0;
  for (const int q : point_of_feature) matches += q >= 0 ? 1 : 0;
  return matches;
}

}  // namespace

TrackedPose Tracker::track(Map& map, const Relocaliser& relocaliser, const Frame& frame) {
  const MapperParams& p = params_;
  const auto search = [&](const geometry::Posed& X_MC, double radius, bool count_visible) {
    std::vector<int> in_view;
    std::vector<int> found = search_by_projection(map, calib_, p, frame, X_MC, radius, nullptr,
                                                  count_visible ? &in_view : nullptr);
    map.count_visible(in_view);
    return found;
  };
  TrackedPose out;
  const bool was_ok = !map.records().empty() && map.records().back().status == TrackingStatus::ok;
  const geometry::Posed X_last = map.last_good_pose();
  const geometry::Posed X_predicted = (was_ok && have_velocity_) ? X_last * velocity_ : X_last;
  const double radius = was_ok ? p.search_radius_px : p.lost_search_radius_px;
  std::vector<int> point_of_feature = search(X_predicted, radius, true);
  int matches = matched_count(point_of_feature);
  if (matches < 2 * p.min_inliers && radius < p.lost_search_radius_px) {
    // The motion model may be off (a sudden stop or turn): search again around the last pose.
    point_of_feature = search(X_last, p.lost_search_radius_px, true);
    matches = matched_count(point_of_feature);
  }
  out.matches = matches;
  geometry::Posed X_MC = X_predicted;
  int inliers = optimize_pose(map, calib_, p, frame, X_MC, point_of_feature);
  if (was_ok && inliers >= p.min_inliers && 2 * inliers < last_inliers_) {
    // Far fewer inliers than the last frame: the motion model was off (a stop or a turn), so
    // most of the map fell outside the windows. Search again around the pose those few gave
    // (ORB-SLAM2 tracks the local map at the refined pose every frame).
    std::vector<int> again = search(X_MC, p.search_radius_px, false);
    geometry::Posed X_again = X_MC;
    const int inliers_again = optimize_pose(map, calib_, p, frame, X_again, again);
    if (inliers_again > inliers) {
      X_MC = X_again;
      point_of_feature = std::move(again);
      inliers = inliers_again;
    }
  }
  out.inliers = inliers;

  geometry::Posed step = X_last.inverse() * X_MC;
  const double step_m = step.translation().norm();
  const double step_deg = Eigen::AngleAxisd(step.linear()).angle() * 180.0 / std::numbers::pi;
  const bool failed =
      inliers < p.min_inliers || step_m > p.max_translation_per_frame_m || step_deg > p.max_rotation_per_frame_deg;
  if (failed && p.relocalisation) {
    // Place recognition over the keyframes and PnP: the camera may be anywhere in the map now,
    // so no jump check, but stricter inlier checks (Relocaliser::relocalise()).
    const auto t_reloc = std::chrono::steady_clock::now();
    geometry::Posed X_reloc = X_MC;
    std::vector<int> reloc_points, in_view;
    int reloc_inliers = 0;
    out.relocalised = relocaliser.relocalise(map, frame, X_reloc, reloc_points, reloc_inliers, in_view);
    map.count_visible(in_view);
    if (out.relocalised) {
      X_MC = X_reloc;
      point_of_feature = std::move(reloc_points);
      inliers = reloc_inliers;
      out.inliers = inliers;
      step = X_last.inverse() * X_MC;
      ++frames_relocalised_;
    }
    out.relocalisation_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_reloc).count();
  }
  if (failed && !out.relocalised) {
    out.message = inliers < p.min_inliers
                      ? "lost: " + std::to_string(inliers) + " inliers of " + std::to_string(matches) +
                            " matches, need " + std::to_string(p.min_inliers)
                      : "lost: implausible jump of " + std::to_string(step_m) + " m, " + std::to_string(step_deg) +
                            " deg since the last good pose";
    have_velocity_ = false;
    last_inliers_ = 0;
    return out;
  }
  for (const int q : point_of_feature) {
    if (q >= 0) map.count_found(q);
  }
  last_inliers_ = inliers;
  velocity_ = step;
  have_velocity_ = was_ok && !out.relocalised;  // no motion model across a loss
  out.ok = true;
  out.X_MC = X_MC;
  out.point_of_feature = std::move(point_of_feature);
  return out;
}

}  // namespace vbic::perception::detail
