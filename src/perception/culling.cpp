// Local mapping's culling, after each local BA: points that are rarely re-observed and
// (optionally) keyframes whose points other keyframes see as well.
#include "local_mapper.hpp"

namespace vbic::perception::detail {

void LocalMapper::cull_points(Map& map) const {
  const int k = map.keyframe_count() - 1;
  for (int p = 0; p < map.point_count(); ++p) {
    const MapPoint& mp = map.point(p);
    if (mp.bad) continue;
    // Found in under a quarter of the frames that should have seen it: a bad match or a point
    // on a silhouette. Not re-observed in any other keyframe two keyframes on: unreliable.
    const bool rarely_found = mp.visible >= 8 && mp.found < 0.25 * mp.visible;
    const bool unconfirmed = k - mp.first_keyframe >= 2 && mp.observations.size() < 2;
    if (rarely_found || unconfirmed) map.mark_bad(p);
  }
}

void LocalMapper::cull_keyframes(Map& map) const {
  if (!params_.keyframe_culling) return;
  const int newest = map.keyframe_count() - 1;
  for (const int k : local_window(map)) {
    if (k == 0 || k == newest) continue;
    const Keyframe& kf = map.keyframe(k);
    // Of its points with stereo depth (ORB-SLAM2 counts only close points for stereo), how many
    // are seen by >= redundant_observers other keyframes at the same or a finer scale (octave at
    // most one above)?
    int close = 0, redundant = 0;
    for (int f = 0; f < static_cast<int>(kf.point_of_feature.size()); ++f) {
      const int p = kf.point_of_feature[static_cast<std::size_t>(f)];
      const Feature& feature = kf.frame.features[static_cast<std::size_t>(f)];
      if (p < 0 || !feature.has_stereo()) continue;
      ++close;
      const MapPoint& mp = map.point(p);
      if (static_cast<int>(mp.observations.size()) <= params_.redundant_observers) continue;
      int others = 0;
      for (const auto& [k2, f2] : mp.observations) {
        if (k2 == k) continue;
        if (map.keyframe(k2).frame.features[static_cast<std::size_t>(f2)].octave <= feature.octave + 1) {
          ++others;
        }
      }
      if (others >= params_.redundant_observers) ++redundant;
    }
    if (close > 0 && redundant > params_.redundant_ratio * close) map.cull_keyframe(k);
  }
}

}  // namespace vbic::perception::detail
