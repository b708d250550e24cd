#pragma once
// Private: the data and steps of FeatureMapper (tracking.cpp, local_mapping.cpp,
// feature_mapper.cpp). Keyframes and points are stored in vectors and referred to by index;
// culled points stay in place flagged `bad` so that indices never move.

#include "vbic/perception/feature_mapper.hpp"

#include "place_recognition.hpp"

#include <future>
#include <limits>
#include <map>
#include <memory>
#include <utility>
#include <vector>

namespace vbic::perception {

// The closest and second-closest descriptor distances among a point's candidate features, for
// the matching's distance and ratio tests (ORB-SLAM2's nearest-neighbour ratio).
struct BestTwoMatches {
  int best = std::numeric_limits<int>::max();
  int second = std::numeric_limits<int>::max();
  int best_index = -1;
  void offer(int distance, int index) {
    if (distance < best) {
      second = best, best = distance, best_index = index;
    } else if (distance < second) {
      second = distance;
    }
  }
  /// A match at most `max_distance` away and clearly closer than the runner-up (if any).
  [[nodiscard]] bool accepted(int max_distance, double ratio) const {
    return best_index >= 0 && best <= max_distance && (second == std::numeric_limits<int>::max() || best <= ratio * second);
  }
};

struct MapPointData {
  Eigen::Vector3d p_M = Eigen::Vector3d::Zero();
  Descriptor descriptor{};                      // of its latest keyframe observation: closest in viewpoint
  std::vector<std::pair<int, int>> observations;  // (keyframe, feature)
  Eigen::Vector3d view_direction_M = Eigen::Vector3d::UnitZ();
  int first_keyframe = 0;
  int visible = 1;  // frames that had it in their frustum
  int found = 1;    // frames where it was an inlier
  bool bad = false;
};

struct KeyframeData {
  int frame_index = 0;
  geometry::Posed X_MC = geometry::Posed::Identity();
  Frame frame;
  std::vector<int> point_of_feature;  // map point index or −1
  // Culled as redundant: no observations any more, features dropped; its pose follows the
  // parent keyframe's (X_MC = X_M,parent · X_parent,K), for the frames that refer to it.
  bool bad = false;
  int parent = -1;
  geometry::Posed X_PK = geometry::Posed::Identity();
  detail::BowVector bow{};  // word histogram of its features (empty until the vocabulary exists)
  std::vector<int> feature_words{};  // the word of each feature (idem)
};

struct FrameRecord {
  double timestamp_s = 0.0;
  TrackingStatus status = TrackingStatus::not_initialized;
  int reference_keyframe = -1;
  geometry::Posed X_KC = geometry::Posed::Identity();
  bool relocalised = false;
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

// One bundle adjustment, detached from the map: a snapshot of the cameras, points and
// observations it covers and where they came from, so that it can be solved in another thread
// while tracking goes on, and its result written back later.
struct BaJob {
  BaProblem problem;
  std::vector<int> keyframe_of_camera, point_of_index;
  std::vector<std::pair<int, int>> source;  // (point, observation index in the point) per BA observation
  int iterations = 0;
  BaOptions options;
  BaResult result;
  double seconds = 0.0;  // wall time of run()

  // The two passes (Huber solve, outliers out, solve again); touches nothing but the job.
  void run();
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
  int last_inliers = 0;  // of the last tracked frame (0 after a loss)

  // Background local BA (params.local_ba_delay_frames > 0): the job, the frame it must be
  // applied at, and the worker (declared after the job: destroyed first, it waits for the worker).
  std::unique_ptr<BaJob> pending_job;
  int pending_apply_frame = -1;
  std::future<void> pending_worker;
  double last_ba_ms = 0.0;     // worker time of the last applied background BA
  bool last_ba_applied = false;

  // tracking.cpp
  [[nodiscard]] geometry::Posed last_good_pose() const;
  // Per feature of `frame`, the map point matched to it (or −1); counts `visible` unless
  // `count_visible` is false. With `point_mask`, only the points it flags are projected.
  [[nodiscard]] std::vector<int> search_by_projection(const Frame& frame, const geometry::Posed& X_MC,
                                                      double radius, const std::vector<char>* point_mask = nullptr,
                                                      bool count_visible = true);
  // Motion-only BA; unmatches outliers in `point_of_feature`; returns the inlier count.
  int optimize_pose(const Frame& frame, geometry::Posed& X_MC, std::vector<int>& point_of_feature) const;

  // relocalisation.cpp: place recognition and the pose of a frame from a keyframe's points.
  detail::Vocabulary vocabulary;
  int relocalisations = 0;
  // Trains the vocabulary once enough keyframes exist and gives keyframe k its histogram.
  void update_place_recognition(int k);
  // Up to `count` keyframes by histogram score against `bow`, best first, skipping `excluded`
  // ones and scores below `min_score`; before the vocabulary exists every keyframe, newest first.
  [[nodiscard]] std::vector<int> place_candidates(const detail::BowVector& bow, const std::vector<char>& excluded,
                                                  double min_score, int count) const;
  // Per feature of `frame`, a map point of keyframe k matched by descriptor alone (ratio test),
  // among the features of the same word (`frame_words`, all features without a vocabulary).
  [[nodiscard]] std::vector<int> match_keyframe_points(const Frame& frame, const std::vector<int>& frame_words,
                                                       int k) const;
  // The pose of `frame` from keyframe k's points: descriptor matches, PnP + RANSAC, motion-only
  // BA, search by projection of the `point_mask` points (all if null) and BA again. Returns the
  // final inliers (0 on failure) with X_MC and point_of_feature set.
  int pose_from_keyframe(const Frame& frame, const std::vector<int>& frame_words, int k,
                         const std::vector<char>* point_mask, bool count_visible, geometry::Posed& X_MC,
                         std::vector<int>& point_of_feature);
  // Relocalisation of a lost frame against the whole map; false when no candidate passes.
  bool relocalise(const Frame& frame, geometry::Posed& X_MC, std::vector<int>& point_of_feature, int& inliers);

  // loop_closing.cpp
  int loop_closures = 0;
  bool last_keyframe_closed_loop = false;
  double last_loop_ms = 0.0;  // loop detection (and correction) of the last keyframe
  // Keyframes sharing at least params.covisible_min_points map points with keyframe k, by count.
  [[nodiscard]] std::map<int, int> covisible_keyframes(int k) const;
  // After keyframe k's points are made: looks for an old keyframe showing the same place and,
  // if the geometry agrees, corrects the keyframes by a pose graph and fuses duplicate points.
  void detect_and_close_loop(int k);
  int last_loop_keyframe = -1;
  // Pose graph correction of a loop from keyframe old_kf to k, and (if `fuse`) point fusion.
  void correct_loop(int old_kf, int k, const geometry::Posed& X_MK_loop, bool fuse);
  int fuse_points(int keyframe, const std::vector<int>& candidates);
  void merge_point(int keep, int drop);

  // local_mapping.cpp
  void initialize(const Frame& frame, int frame_index);
  // The keyframe decision (MapperParams::keyframe_track_ratio): deterministic, as it depends on
  // frame indices only (a pending background BA), never on thread timing.
  [[nodiscard]] bool need_keyframe(const Frame& frame, const std::vector<int>& point_of_feature) const;
  void insert_keyframe(const Frame& frame, int frame_index, const geometry::Posed& X_MC,
                       const std::vector<int>& point_of_feature);
  // BA over `free_keyframes` (and, if empty, all but the first); returns the last solve's status.
  BaStatus bundle_adjust(const std::vector<int>& free_keyframes, int iterations);
  // The snapshot of a BA over `free` (non-empty); false when there is nothing to optimise.
  [[nodiscard]] bool make_ba_job(const std::vector<int>& free, int iterations, BaJob& job) const;
  // Writes a solved job back: poses, points, outlier observations removed; returns its status.
  BaStatus apply_ba_job(const BaJob& job);
  // The local BA window of the newest keyframe.
  [[nodiscard]] std::vector<int> local_window() const;
  // A background local BA, if one runs: waits for it, applies it and culls. Returns the wait (ms).
  double finish_pending_ba();
  void cull_points();
  // ORB-SLAM2's keyframe culling over the local window (never keyframe 0 or the newest).
  void cull_keyframes();
  void remove_keyframe(int k);
  // X_MC of keyframe k, through its parents when it was culled.
  [[nodiscard]] geometry::Posed keyframe_pose(int k) const;
  int keyframes_culled = 0;
  void mark_bad(int point);
  void update_view_direction(int point);
};

}  // namespace vbic::perception
