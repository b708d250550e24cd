// Point fusion after a loop closure: the old place's points projected into a keyframe, merged
// with the duplicates made on the drifted side.
#include "best_two_matches.hpp"
#include "feature_grid.hpp"
#include "loop_closer.hpp"

#include <cmath>

namespace vbic::perception::detail {

namespace {
constexpr double kFuseDistanceM = 0.005;  // ~3σ of stereo depth at 0.5–1 m (b = 5 cm)
}  // namespace

int fuse_points(Map& map, const StereoCalibration& calib, const MapperParams& params, int keyframe,
                const std::vector<int>& candidates) {
  const Keyframe& kf = map.keyframe(keyframe);
  const geometry::PinholeIntrinsics& K = calib.intrinsics;
  const geometry::Posed X_CM = kf.X_MC.inverse();
  const FeatureGrid grid(kf.frame, K.width, K.height);
  std::vector<int> nearby;
  int fused = 0;
  for (const int q : candidates) {
    const MapPoint& mq = map.point(q);
    if (mq.bad) continue;
    bool already = false;
    for (const auto& [k2, f2] : mq.observations) already |= k2 == keyframe;
    if (already) continue;
    const Eigen::Vector3d p_C = X_CM * mq.p_M;
    if (p_C.z() < 0.05) continue;
    const Eigen::Vector2d px = K.project(p_C);
    if (!K.contains(px.x(), px.y())) continue;
    if ((mq.p_M - kf.X_MC.translation()).normalized().dot(mq.view_direction_M) < 0.5) continue;
    const double u_right = px.x() - calib.bf() / p_C.z();
    grid.query(px.x(), px.y(), 4.0, nearby);
    BestTwoMatches m;
    for (const int f : nearby) {
      const Feature& feature = kf.frame.features[static_cast<std::size_t>(f)];
      const double s = kf.frame.level_scale.empty() ? 1.0 : kf.frame.level_scale[static_cast<std::size_t>(feature.octave)];
      if ((feature.uv - px).norm() > 3.0 * s) continue;  // ~χ² 95 % at σ = scale, 2 dof
      if (feature.has_stereo() && std::abs(feature.u_right - u_right) > 3.0 * s) continue;
      m.offer(hamming_distance(feature.descriptor, mq.descriptor), f);
    }
    // A texture repeats: the ratio test as in tracking, and a merge only of points that are
    // already close (a wrong merge ties two places together, which no BA undoes).
    if (!m.accepted(params.place_max_descriptor_distance, params.place_ratio)) continue;
    const int best_f = m.best_index;
    const int p = kf.point_of_feature[static_cast<std::size_t>(best_f)];
    if (p == q) continue;
    if (p >= 0 && !map.point(p).bad) {
      if ((map.point(p).p_M - mq.p_M).norm() > kFuseDistanceM) continue;
      map.merge_point(q, p);
    } else {
      map.add_observation(q, keyframe, best_f);
    }
    ++fused;
  }
  return fused;
}

}  // namespace vbic::perception::detail
