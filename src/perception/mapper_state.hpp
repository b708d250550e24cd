#pragma once
// Private: the data and steps of FeatureMapper (tracking.cpp, local_mapping.cpp,
// feature_mapper.cpp). Keyframes and points are stored in vectors and referred to by index;
// culled points stay in place flagged `bad` so that indices never move.

#include "vbic/perception/feature_mapper.hpp"

#include <utility>
#include <vector>

namespace vbic::perception {

struct MapPointData {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Descriptor descriptor{};                      // of its latest keyframe observation: closest in viewpoint
  std::vector<std::pair<int, int>> observations;  // (keyframe, feature)
  Eigen::Vector3d view_direction_W = Eigen::Vector3d::UnitZ();
  int first_keyframe = 0;
  int visible = 1;  // frames that had it in their frustum
  int found = 1;    // frames where it was an inlier
  bool bad = false;
};

struct KeyframeData {
  int frame_index = 0;
  geometry::Posed X_WC = geometry::Posed::Identity();
  Frame frame;
  std::vector<int> point_of_feature;  // map point index or −1
};

struct FrameRecord {
  double timestamp_s = 0.0;
  TrackingStatus status = TrackingStatus::not_initialized;
  int reference_keyframe = -1;
  geometry::Posed X_KC = geometry::Posed::Identity();
};

// Feature indices of a frame by 16-px grid cell, for the window searches.
class FeatureGrid {
 public:
  FeatureGrid(const Frame& frame, int width, int height);
  // Features within `radius` pixels of (u, v) (a square window).
  void query(double u, double v, double radius, std::vector<int>& out) const;

 private:
  static constexpr int kCell = 16;
  int cols_ = 0, rows_ = 0;
  const Frame* frame_ = nullptr;
  std::vector<std::vector<int>> cells_;
};

struct FeatureMapper::State {
  StereoCalibration calib;
  MapperParams params;
  std::vector<KeyframeData> keyframes;
  std::vector<MapPointData> points;
  std::vector<FrameRecord> records;
  geometry::Posed velocity = geometry::Posed::Identity();  // X_{C(k−1) C(k)}
  bool have_velocity = false;
  int frames_since_keyframe = 0;

  // tracking.cpp
  [[nodiscard]] geometry::Posed last_good_pose() const;
  // Per feature of `frame`, the map point matched to it (or −1); counts `visible`.
  [[nodiscard]] std::vector<int> search_by_projection(const Frame& frame, const geometry::Posed& X_WC,
                                                      double radius);
  // Motion-only BA; unmatches outliers in `point_of_feature`; returns the inlier count.
  int optimize_pose(const Frame& frame, geometry::Posed& X_WC, std::vector<int>& point_of_feature) const;

  // local_mapping.cpp
  void initialize(const Frame& frame, int frame_index);
  [[nodiscard]] bool need_keyframe(const Frame& frame, const std::vector<int>& point_of_feature, int inliers) const;
  void insert_keyframe(const Frame& frame, int frame_index, const geometry::Posed& X_WC,
                       const std::vector<int>& point_of_feature);
  // BA over `free_keyframes` (and, if empty, all but the first); returns the last solve's status.
  BaStatus bundle_adjust(const std::vector<int>& free_keyframes, int iterations);
  void cull_points();
  void mark_bad(int point);
  void update_view_direction(int point);
};

}  // namespace vbic::perception
