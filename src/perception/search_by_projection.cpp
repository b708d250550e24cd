// Search by projection: the map points in a frame's frustum matched to its features in a
// window around their projections (ORB-SLAM2's SearchByProjection, with its viewing-angle test).
#include "best_two_matches.hpp"
#include "feature_grid.hpp"
#include "pose_search.hpp"

#include <cmath>
#include <limits>

namespace vbic::perception::detail {

std::vector<int> search_by_projection(const Map& map, const StereoCalibration& calib, const MapperParams& params,
                                      const Frame& frame, const geometry::Posed& X_MC, double radius,
                                      const std::vector<char>* point_mask, std::vector<int>* in_view) {
  const geometry::PinholeIntrinsics& K = calib.intrinsics;
  const geometry::Posed X_CM = X_MC.inverse();
  const Eigen::Vector3d p_MC = X_MC.translation();
  const FeatureGrid grid(frame, K.width, K.height);
  std::vector<int> point_of_feature(frame.features.size(), -1);
  std::vector<int> distance_of_feature(frame.features.size(), std::numeric_limits<int>::max());
  std::vector<int> candidates;
  for (int i = 0; i < map.point_count(); ++i) {
    const MapPoint& mp = map.point(i);
    if (mp.bad || (point_mask && !(*point_mask)[static_cast<std::size_t>(i)])) continue;
    const Eigen::Vector3d p_C = X_CM * mp.p_M;
    if (p_C.z() < 0.05) continue;
    const Eigen::Vector2d px = K.project(p_C);
    if (!K.contains(px.x(), px.y())) continue;
    // Seen from more than 60° off its mean viewing direction, its descriptor no longer matches.
    if ((mp.p_M - p_MC).normalized().dot(mp.view_direction_M) < 0.5) continue;
    if (in_view) in_view->push_back(i);
    const double u_right = px.x() - calib.bf() / p_C.z();
    grid.query(px.x(), px.y(), radius, candidates);
    BestTwoMatches m;
    for (const int f : candidates) {
      const Feature& feature = frame.features[static_cast<std::size_t>(f)];
      if (feature.has_stereo() && std::abs(feature.u_right - u_right) > radius) continue;
      m.offer(hamming_distance(feature.descriptor, mp.descriptor), f);
    }
    if (!m.accepted(params.max_descriptor_distance, params.ratio)) continue;
    // One point per feature: the closer descriptor wins.
    if (m.best < distance_of_feature[static_cast<std::size_t>(m.best_index)]) {
      distance_of_feature[static_cast<std::size_t>(m.best_index)] = m.best;
      point_of_feature[static_cast<std::size_t>(m.best_index)] = i;
    }
  }
  return point_of_feature;
}

}  // namespace vbic::perception::detail
