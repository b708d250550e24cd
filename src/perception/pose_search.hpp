#pragma once
// Private: the two reads of the map that tracking, relocalisation and loop closing share:
// matching map points projected into a frame to its features, and the frame's pose from those
// matches by motion-only bundle adjustment. Neither writes the map; a caller that counts the
// points in the frustum (culling's `visible`) passes them on to Map::count_visible.

#include "map.hpp"

#include "vbic/perception/feature_mapper.hpp"
#include "vbic/perception/stereo_calibration.hpp"

#include <vector>

namespace vbic::perception::detail {

// Per feature of `frame` seen from X_MC, the map point matched to it (or −1), searched within
// `radius` pixels of each projection. With `point_mask`, only the points it flags are projected;
// with `in_view`, the points in the frustum are appended to it.
[[nodiscard]] std::vector<int> search_by_projection(const Map& map, const StereoCalibration& calib,
                                                    const MapperParams& params, const Frame& frame,
                                                    const geometry::Posed& X_MC, double radius,
                                                    const std::vector<char>* point_mask, std::vector<int>* in_view);

// Motion-only BA of X_MC against the matched points; unmatches outliers in `point_of_feature`
// and returns the inlier count (0 with fewer than params.min_inliers matches, X_MC untouched).
int optimize_pose(const Map& map, const StereoCalibration& calib, const MapperParams& params, const Frame& frame,
                  geometry::Posed& X_MC, std::vector<int>& point_of_feature);

}  // namespace vbic::perception::detail
