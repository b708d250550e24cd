#include "map.hpp"

#include <algorithm>

namespace vbic::perception::detail {

geometry::Posed Map::keyframe_pose(int k) const {
  geometry::Posed X_KC = geometry::Posed::Identity();  // the culled chain walked so far
  while (keyframe(k).bad) {
    const Keyframe& kf = keyframe(k);
    X_KC = kf.X_PK * X_KC;
    k = kf.parent;
  }
  return keyframe(k).X_MC * X_KC;
}

geometry::Posed Map::last_good_pose() const {
  for (auto it = records_.rbegin(); it != records_.rend(); ++it) {
    if (it->status == TrackingStatus::ok) {
      return keyframe_pose(it->reference_keyframe) * it->X_KC;
    }
  }
  return geometry::Posed::Identity();
}

std::map<int, int> Map::covisible_keyframes(int k, int min_points) const {
  std::map<int, int> shared;
  for (const int p : keyframe(k).point_of_feature) {
    if (p < 0 || point(p).bad) continue;
    for (const auto& [kf, f] : point(p).observations) {
      if (kf != k) ++shared[kf];
    }
  }
  std::erase_if(shared, [&](const auto& e) { return e.second < min_points; });
  return shared;
}

int Map::add_keyframe(int frame_index, const geometry::Posed& X_MC, const Frame& frame,
                      const std::vector<int>& point_of_feature) {
  keyframes_.push_back({frame_index, X_MC, frame, point_of_feature});
  return keyframe_count() - 1;
}

int Map::add_point(const Eigen::Vector3d& p_M, int k, int f) {
  Keyframe& kf = mutable_keyframe(k);
  MapPoint mp;
  mp.p_M = p_M;
  mp.descriptor = kf.frame.features[static_cast<std::size_t>(f)].descriptor;
  mp.observations.emplace_back(k, f);
  mp.view_direction_M = (mp.p_M - kf.X_MC.translation()).normalized();
  mp.first_keyframe = k;
  const int p = point_count();
  kf.point_of_feature[static_cast<std::size_t>(f)] = p;
  points_.push_back(mp);
  return p;
}

void Map::add_observation(int p, int k, int f) {
  mutable_keyframe(k).point_of_feature[static_cast<std::size_t>(f)] = p;
  mutable_point(p).observations.emplace_back(k, f);
  update_view_direction(p);
}

void Map::remove_observation(int p, int o) {
  MapPoint& mp = mutable_point(p);
  const auto [k, f] = mp.observations[static_cast<std::size_t>(o)];
  mutable_keyframe(k).point_of_feature[static_cast<std::size_t>(f)] = -1;
  mp.observations.erase(mp.observations.begin() + o);
}

void Map::set_place_words(int k, BowVector bow, std::vector<int> feature_words) {
  Keyframe& kf = mutable_keyframe(k);
  kf.bow = std::move(bow);
  kf.feature_words = std::move(feature_words);
}

void Map::count_visible(const std::vector<int>& in_view) {
  for (const int p : in_view) ++mutable_point(p).visible;
}

void Map::update_view_direction(int p) {
  MapPoint& mp = mutable_point(p);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& [kf, f] : mp.observations) {
    sum += (mp.p_M - keyframe(kf).X_MC.translation()).normalized();
  }
  if (sum.norm() > 0.0) mp.view_direction_M = sum.normalized();
}

void Map::mark_bad(int p) {
  MapPoint& mp = mutable_point(p);
  for (const auto& [kf, f] : mp.observations) {
    mutable_keyframe(kf).point_of_feature[static_cast<std::size_t>(f)] = -1;
  }
  mp.observations.clear();
  mp.bad = true;
}

void Map::merge_point(int keep, int drop) {
  MapPoint& md = mutable_point(drop);
  MapPoint& mk = mutable_point(keep);
  for (const auto& [k, f] : md.observations) {
    int& slot = mutable_keyframe(k).point_of_feature[static_cast<std::size_t>(f)];
    bool keep_seen = false;
    for (const auto& [k2, f2] : mk.observations) keep_seen |= k2 == k;
    if (keep_seen) {
      slot = -1;  // `keep` is already observed in that keyframe: the duplicate observation goes
    } else {
      slot = keep;
      mk.observations.emplace_back(k, f);
    }
  }
  mk.visible += md.visible;
  mk.found += md.found;
  md.observations.clear();
  md.bad = true;
  update_view_direction(keep);
}

void Map::cull_keyframe(int k) {
  Keyframe& kf = mutable_keyframe(k);
  int parent = k - 1;
  while (keyframe(parent).bad) --parent;  // keyframe 0 is never culled
  kf.parent = parent;
  kf.X_PK = keyframe(parent).X_MC.inverse() * kf.X_MC;
  kf.bad = true;
  for (int f = 0; f < static_cast<int>(kf.point_of_feature.size()); ++f) {
    const int p = kf.point_of_feature[static_cast<std::size_t>(f)];
    if (p < 0) continue;
    kf.point_of_feature[static_cast<std::size_t>(f)] = -1;
    MapPoint& mp = mutable_point(p);
    std::erase(mp.observations, std::pair<int, int>{k, f});
    if (mp.observations.empty()) {
      mark_bad(p);
    } else {
      update_view_direction(p);
    }
  }
  kf.frame.features.clear();
  kf.frame.features.shrink_to_fit();
  kf.point_of_feature.clear();
  kf.point_of_feature.shrink_to_fit();
  ++keyframes_culled_;
}

}  // namespace vbic::perception::detail
