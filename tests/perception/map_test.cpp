// The feature mapper's map (src/perception/map.hpp): its member functions keep points'
// observations and keyframes' point_of_feature slots in agreement, never move indices, and
// make a culled keyframe follow its parent.
#include "../../src/perception/map.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace vbic::perception::detail {
namespace {

Frame frame_with(int features) {
  Frame frame;
  for (int i = 0; i < features; ++i) {
    Feature f;
    f.uv = Eigen::Vector2d(10.0 * i, 5.0);
    f.descriptor.fill(static_cast<std::uint8_t>(i));
    frame.features.push_back(f);
  }
  return frame;
}

geometry::Posed shifted(double x) {
  geometry::Posed X = geometry::Posed::Identity();
  X.translation() = Eigen::Vector3d(x, 0.0, 0.0);
  return X;
}

// Every observation (k, f) of a good point p has keyframe k's slot f = p, and every slot's
// point lists that observation.
void expect_links_agree(const Map& map) {
  for (int p = 0; p < map.point_count(); ++p) {
    for (const auto& [k, f] : map.point(p).observations) {
      EXPECT_EQ(map.keyframe(k).point_of_feature[static_cast<std::size_t>(f)], p) << "point " << p;
    }
  }
  for (int k = 0; k < map.keyframe_count(); ++k) {
    const std::vector<int>& slots = map.keyframe(k).point_of_feature;
    for (int f = 0; f < static_cast<int>(slots.size()); ++f) {
      const int p = slots[static_cast<std::size_t>(f)];
      if (p < 0) continue;
      EXPECT_FALSE(map.point(p).bad) << "keyframe " << k << " feature " << f;
      const auto& obs = map.point(p).observations;
      EXPECT_NE(std::find(obs.begin(), obs.end(), std::pair<int, int>{k, f}), obs.end());
    }
  }
}

// Three keyframes 0.1 m apart along x; keyframe 0 makes points 0..3 at z = 1 m, each seen by
// feature f of every keyframe.
Map three_keyframes() {
  Map map;
  for (int k = 0; k < 3; ++k) {
    const int added = map.add_keyframe(k, shifted(0.1 * k), frame_with(4), std::vector<int>(4, -1));
    EXPECT_EQ(added, k);
    for (int f = 0; f < 4; ++f) {
      if (k == 0) {
        EXPECT_EQ(map.add_point(Eigen::Vector3d(0.05 * f, 0.0, 1.0), 0, f), f);
      } else {
        map.add_observation(f, k, f);
      }
    }
  }
  return map;
}

TEST(Map, ObservationsAndSlotsAgreeAndTheViewDirectionIsTheMeanRay) {
  const Map map = three_keyframes();
  expect_links_agree(map);
  const MapPoint& mp = map.point(0);
  EXPECT_EQ(mp.observations.size(), 3u);
  EXPECT_EQ(mp.first_keyframe, 0);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) sum += (mp.p_M - map.keyframe(k).X_MC.translation()).normalized();
  EXPECT_LT((mp.view_direction_M - sum.normalized()).norm(), 1e-12);
  EXPECT_EQ(map.covisible_keyframes(0, 4), (std::map<int, int>{{1, 4}, {2, 4}}));
  EXPECT_TRUE(map.covisible_keyframes(0, 5).empty());
}

TEST(Map, RemovingAnObservationFreesItsSlotAndMarkingBadFreesAll) {
  Map map = three_keyframes();
  map.remove_observation(1, 2);  // point 1's observation by keyframe 2
  EXPECT_EQ(map.keyframe(2).point_of_feature[1], -1);
  EXPECT_EQ(map.point(1).observations.size(), 2u);
  map.mark_bad(2);
  EXPECT_TRUE(map.point(2).bad);
  EXPECT_EQ(map.point_count(), 4);  // indices never move
  for (int k = 0; k < 3; ++k) EXPECT_EQ(map.keyframe(k).point_of_feature[2], -1);
  expect_links_agree(map);
}

TEST(Map, MergingMovesTheDuplicatesObservationsAndCounts) {
  Map map = three_keyframes();
  // Point 4 duplicates point 0: seen by keyframe 1's feature 0 (where point 0 is already seen)
  // after it lost that observation, and by a new feature of keyframe 2 (where it is not).
  map.remove_observation(0, 2);  // keyframe 2 no longer sees point 0
  map.remove_observation(3, 1);  // frees keyframe 1's feature 3
  const int dup = map.add_point(Eigen::Vector3d(0.0, 0.0, 1.001), 1, 3);
  map.add_observation(dup, 2, 0);
  map.count_visible({dup, dup});
  map.merge_point(0, dup);
  EXPECT_TRUE(map.point(dup).bad);
  EXPECT_TRUE(map.point(dup).observations.empty());
  EXPECT_EQ(map.keyframe(1).point_of_feature[3], -1);  // keyframe 1 already saw point 0
  EXPECT_EQ(map.keyframe(2).point_of_feature[0], 0);   // keyframe 2 now sees it through the duplicate
  EXPECT_EQ(map.point(0).observations.size(), 3u);
  EXPECT_EQ(map.point(0).visible, 1 + 3);
  expect_links_agree(map);
}

TEST(Map, ACulledKeyframeFollowsItsParent) {
  Map map = three_keyframes();
  map.remove_observation(3, 1);  // frees keyframe 1's feature 3 for a point only it sees
  const int only_k1 = map.add_point(Eigen::Vector3d(0.0, 0.1, 1.0), 1, 3);
  const geometry::Posed X_MK1 = map.keyframe(1).X_MC;
  map.cull_keyframe(1);
  EXPECT_TRUE(map.keyframe(1).bad);
  EXPECT_EQ(map.keyframe(1).parent, 0);
  EXPECT_EQ(map.keyframes_culled(), 1);
  EXPECT_TRUE(map.point(only_k1).bad);  // it saw nothing else
  EXPECT_EQ(map.point(0).observations.size(), 2u);
  EXPECT_TRUE(map.keyframe_pose(1).isApprox(X_MK1));
  map.set_keyframe_pose(0, shifted(-0.5));
  EXPECT_TRUE(map.keyframe_pose(1).isApprox(shifted(-0.4)));
  expect_links_agree(map);
}

TEST(Map, TheLastGoodPoseIsThatOfTheNewestFrameTrackedOk) {
  Map map = three_keyframes();
  EXPECT_TRUE(map.last_good_pose().isApprox(geometry::Posed::Identity()));
  map.add_record({0.0, TrackingStatus::ok, 2, shifted(0.01), false});
  map.add_record({0.1, TrackingStatus::lost, -1, geometry::Posed::Identity(), false});
  EXPECT_TRUE(map.last_good_pose().isApprox(shifted(0.21)));
}

}  // namespace
}  // namespace vbic::perception::detail
