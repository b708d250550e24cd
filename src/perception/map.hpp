#pragma once
// Private: the feature mapper's map, in the map frame M (the first keyframe's camera). It owns
// the keyframes, the map points, one record per tracked frame and the covisibility query, and
// keeps their invariants: keyframes and points are referred to by index and never move (culled
// ones stay in place flagged `bad`); a point's observations and its keyframes' point_of_feature
// slots agree; a culled keyframe's pose follows its parent's. The steps (tracking, local mapping,
// loop closing, relocalisation) read it through const accessors and change it only through the
// member functions below, so each step's signature says whether it writes the map.

#include "place_recognition.hpp"

#include "vbic/geometry/se3.hpp"
#include "vbic/perception/feature_mapper.hpp"
#include "vbic/perception/frame.hpp"

#include <Eigen/Core>

#include <map>
#include <utility>
#include <vector>

namespace vbic::perception::detail {

struct MapPoint {
  Eigen::Vector3d p_M = Eigen::Vector3d::Zero();
  Descriptor descriptor{};                        // of its latest keyframe observation: closest in viewpoint
  std::vector<std::pair<int, int>> observations;  // (keyframe, feature)
  Eigen::Vector3d view_direction_M = Eigen::Vector3d::UnitZ();
  int first_keyframe = 0;
  int visible = 1;  // frames that had it in their frustum
  int found = 1;    // frames where it was an inlier
  bool bad = false;
};

struct Keyframe {
  int frame_index = 0;
  geometry::Posed X_MC = geometry::Posed::Identity();
  Frame frame;
  std::vector<int> point_of_feature;  // map point index or −1
  // Culled as redundant: no observations any more, features dropped; its pose follows the
  // parent keyframe's (X_MC = X_M,parent · X_parent,K), for the frames that refer to it.
  bool bad = false;
  int parent = -1;
  geometry::Posed X_PK = geometry::Posed::Identity();
  BowVector bow{};                   // word histogram of its features (empty until the vocabulary exists)
  std::vector<int> feature_words{};  // the word of each feature (idem)
};

// A tracked frame: its pose is kept relative to its reference keyframe, so that it follows the
// keyframes through bundle adjustment and loop correction.
struct FrameRecord {
  double timestamp_s = 0.0;
  TrackingStatus status = TrackingStatus::not_initialized;
  int reference_keyframe = -1;
  geometry::Posed X_KC = geometry::Posed::Identity();
  bool relocalised = false;
};

class Map {
 public:
  [[nodiscard]] const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  [[nodiscard]] const std::vector<MapPoint>& points() const { return points_; }
  [[nodiscard]] const std::vector<FrameRecord>& records() const { return records_; }
  [[nodiscard]] const Keyframe& keyframe(int k) const { return keyframes_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] const MapPoint& point(int p) const { return points_[static_cast<std::size_t>(p)]; }
  [[nodiscard]] int keyframe_count() const { return static_cast<int>(keyframes_.size()); }
  [[nodiscard]] int point_count() const { return static_cast<int>(points_.size()); }
  [[nodiscard]] int keyframes_culled() const { return keyframes_culled_; }

  // X_MC of keyframe k, through its parents when it was culled.
  [[nodiscard]] geometry::Posed keyframe_pose(int k) const;
  // X_MC of the newest frame tracked ok (the identity before any).
  [[nodiscard]] geometry::Posed last_good_pose() const;
  // Keyframes sharing at least `min_points` good map points with keyframe k, by count.
  [[nodiscard]] std::map<int, int> covisible_keyframes(int k, int min_points) const;

  void add_record(const FrameRecord& record) { records_.push_back(record); }
  // A keyframe whose features already matched to points are `point_of_feature` (the points do
  // not observe it yet: add_observation); returns its index.
  int add_keyframe(int frame_index, const geometry::Posed& X_MC, const Frame& frame,
                   const std::vector<int>& point_of_feature);
  // A new point at p_M seen by feature f of keyframe k (its first keyframe); returns its index.
  int add_point(const Eigen::Vector3d& p_M, int k, int f);
  // Point p is seen by feature f of keyframe k: both sides of the link, and its view direction.
  void add_observation(int p, int k, int f);
  // Drops the o-th observation of point p (and its keyframe's slot); the point may be left unseen.
  void remove_observation(int p, int o);
  void set_descriptor(int p, const Descriptor& descriptor) { mutable_point(p).descriptor = descriptor; }
  void set_point_position(int p, const Eigen::Vector3d& p_M) { mutable_point(p).p_M = p_M; }
  void set_keyframe_pose(int k, const geometry::Posed& X_MC) { keyframes_[static_cast<std::size_t>(k)].X_MC = X_MC; }
  void set_place_words(int k, BowVector bow, std::vector<int> feature_words);
  // A frame had these points in its frustum / tracked point p as an inlier (culling's ratio).
  void count_visible(const std::vector<int>& in_view);
  void count_found(int p) { ++mutable_point(p).found; }
  // The mean unit direction from the observing keyframes to point p.
  void update_view_direction(int p);
  // Culls point p: its observations and slots cleared, flagged bad.
  void mark_bad(int p);
  // Point `drop` is a duplicate of `keep`: its observations (those of keyframes `keep` is not
  // already seen in) and counts go to `keep`, and it is flagged bad.
  void merge_point(int keep, int drop);
  // Culls keyframe k (never keyframe 0): its observations dropped, its pose tied to the nearest
  // good keyframe before it.
  void cull_keyframe(int k);

 private:
  MapPoint& mutable_point(int p) { return points_[static_cast<std::size_t>(p)]; }
  Keyframe& mutable_keyframe(int k) { return keyframes_[static_cast<std::size_t>(k)]; }

  std::vector<Keyframe> keyframes_;
  std::vector<MapPoint> points_;
  std::vector<FrameRecord> records_;
  int keyframes_culled_ = 0;
};

}  // namespace vbic::perception::detail
