// Place recognition over keyframes and the pose of a frame from a keyframe's map points (PnP +
// RANSAC, then motion-only BA): relocalisation after a loss, and the geometric check of a loop.
#include "best_two_matches.hpp"
#include "pose_search.hpp"
#include "relocaliser.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <limits>
#include <numeric>

namespace vbic::perception::detail {

void Relocaliser::update_place_recognition(Map& map, int k) {
  const auto give_words = [&](int i) {
    std::vector<int> words;
    BowVector bow = vocabulary_.transform(map.keyframe(i).frame.features, &words);
    map.set_place_words(i, std::move(bow), std::move(words));
  };
  const int needed = params_.vocabulary_keyframes;
  if (vocabulary_.empty()) {
    if (k + 1 < needed) return;
    // Trained once, from the first keyframes' descriptors (evenly thinned to ≤ 4096: ~10 ms).
    std::vector<Descriptor> all;
    for (int i = 0; i <= k; ++i) {
      for (const Feature& f : map.keyframe(i).frame.features) all.push_back(f.descriptor);
    }
    std::vector<Descriptor> sample;
    const std::size_t n = std::min<std::size_t>(all.size(), 4096);
    for (std::size_t i = 0; i < n; ++i) sample.push_back(all[i * all.size() / n]);
    vocabulary_ = Vocabulary::train(sample, params_.vocabulary_words, 4);
    for (int i = 0; i < k; ++i) {
      if (!map.keyframe(i).bad) give_words(i);
    }
  }
  give_words(k);
}

std::vector<int> Relocaliser::place_candidates(const Map& map, const BowVector& bow, const std::vector<char>& excluded,
                                               double min_score, int count) const {
  std::vector<std::pair<double, int>> scored;
  for (int k = map.keyframe_count() - 1; k >= 0; --k) {
    const Keyframe& kf = map.keyframe(k);
    if (kf.bad || (!excluded.empty() && excluded[static_cast<std::size_t>(k)])) continue;
    // Without a vocabulary (the first keyframes) every keyframe is a candidate, newest first.
    const double score = vocabulary_.empty() ? 1.0 : bow_score(bow, kf.bow);
    if (score >= min_score) scored.emplace_back(score, k);
  }
  // Best score first; ties to the newer keyframe (stable: the list is newest first).
  std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<int> out;
  for (std::size_t i = 0; i < scored.size() && static_cast<int>(i) < count; ++i) out.push_back(scored[i].second);
  return out;
}

std::vector<int> Relocaliser::match_keyframe_points(const Map& map, const Frame& frame,
                                                    const std::vector<int>& frame_words, int k) const {
  std::vector<int> point_of_feature(frame.features.size(), -1);
  std::vector<int> distance_of_feature(frame.features.size(), std::numeric_limits<int>::max());
  const Keyframe& kf = map.keyframe(k);
  // The frame's features by word; one bucket of all of them without a vocabulary.
  const bool by_word = !vocabulary_.empty() && frame_words.size() == frame.features.size() &&
                       kf.feature_words.size() == kf.frame.features.size();
  std::vector<std::vector<int>> bucket(by_word ? static_cast<std::size_t>(vocabulary_.size()) : 1);
  for (int f = 0; f < static_cast<int>(frame.features.size()); ++f) {
    bucket[by_word ? static_cast<std::size_t>(frame_words[static_cast<std::size_t>(f)]) : 0].push_back(f);
  }
  for (int g = 0; g < static_cast<int>(kf.point_of_feature.size()); ++g) {
    const int p = kf.point_of_feature[static_cast<std::size_t>(g)];
    if (p < 0 || map.point(p).bad) continue;
    const Descriptor& d = kf.frame.features[static_cast<std::size_t>(g)].descriptor;
    BestTwoMatches m;
    for (const int f : bucket[by_word ? static_cast<std::size_t>(kf.feature_words[static_cast<std::size_t>(g)]) : 0]) {
      m.offer(hamming_distance(d, frame.features[static_cast<std::size_t>(f)].descriptor), f);
    }
    // No position to narrow the search: a stricter distance and ratio than tracking's.
    if (!m.accepted(params_.place_max_descriptor_distance, params_.place_ratio)) continue;
    if (m.best < distance_of_feature[static_cast<std::size_t>(m.best_index)]) {
      distance_of_feature[static_cast<std::size_t>(m.best_index)] = m.best;
      point_of_feature[static_cast<std::size_t>(m.best_index)] = p;
    }
  }
  return point_of_feature;
}

int Relocaliser::pose_from_keyframe(const Map& map, const Frame& frame, const std::vector<int>& frame_words, int k,
                                    const std::vector<char>* point_mask, std::vector<int>* in_view,
                                    geometry::Posed& X_MC, std::vector<int>& point_of_feature) const {
  std::vector<int> matched = match_keyframe_points(map, frame, frame_words, k);
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  std::vector<int> feature_of;
  for (int f = 0; f < static_cast<int>(matched.size()); ++f) {
    const int p = matched[static_cast<std::size_t>(f)];
    if (p < 0) continue;
    const Eigen::Vector3d& p_M = map.point(p).p_M;
    const Eigen::Vector2d& uv = frame.features[static_cast<std::size_t>(f)].uv;
    object.emplace_back(p_M.x(), p_M.y(), p_M.z());
    image.emplace_back(uv.x(), uv.y());
    feature_of.push_back(f);
  }
  if (static_cast<int>(object.size()) < params_.min_inliers) return 0;
  const geometry::PinholeIntrinsics& K = calib_.intrinsics;
  const cv::Matx33d camera(K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0);
  cv::Mat rvec, tvec;
  std::vector<int> ransac_inliers;
  // OpenCV's RANSAC seeds its own generator per call: the same matches give the same pose.
  const bool solved = cv::solvePnPRansac(object, image, camera, cv::noArray(), rvec, tvec, false,
                                         params_.pnp_ransac_iterations, static_cast<float>(params_.pnp_reprojection_px),
                                         0.99, ransac_inliers, cv::SOLVEPNP_AP3P);
  if (!solved || static_cast<int>(ransac_inliers.size()) < params_.min_inliers) return 0;
  cv::Mat R_cv;
  cv::Rodrigues(rvec, R_cv);
  Eigen::Matrix3d R_CM;
  Eigen::Vector3d t_CM;
  cv::cv2eigen(R_cv, R_CM);
  cv::cv2eigen(tvec, t_CM);
  if (!R_CM.allFinite() || !t_CM.allFinite()) return 0;
  geometry::Posed X_CM = geometry::Posed::Identity();
  X_CM.linear() = Eigen::Quaterniond(R_CM).normalized().toRotationMatrix();
  X_CM.translation() = t_CM;
  geometry::Posed X = X_CM.inverse();
  std::vector<int> pof(frame.features.size(), -1);
  for (const int i : ransac_inliers) {
    const int f = feature_of[static_cast<std::size_t>(i)];
    pof[static_cast<std::size_t>(f)] = matched[static_cast<std::size_t>(f)];
  }
  if (optimize_pose(map, calib_, params_, frame, X, pof) < params_.min_inliers) return 0;
  const geometry::Posed X_pnp = X;
  // More points by projection (as tracking), then the pose again on all of them.
  pof = search_by_projection(map, calib_, params_, frame, X, params_.search_radius_px, point_mask, in_view);
  int matches = 0;
  for (const int q : pof) matches += q >= 0 ? 1 : 0;
  const int inliers = optimize_pose(map, calib_, params_, frame, X, pof);
  // The usual checks, stricter: many inliers, most of the projected matches agreeing, and the
  // refined pose close to the RANSAC one (a consensus of a few wrong matches would move).
  const geometry::Posed change = X_pnp.inverse() * X;
  const bool consistent = change.translation().norm() < 0.05 && Eigen::AngleAxisd(change.linear()).angle() < 0.1;
  if (inliers < params_.relocalisation_min_inliers || 2 * inliers < matches || !consistent) return 0;
  X_MC = X;
  point_of_feature = std::move(pof);
  return inliers;
}

bool Relocaliser::relocalise(const Map& map, const Frame& frame, geometry::Posed& X_MC,
                             std::vector<int>& point_of_feature, int& inliers, std::vector<int>& in_view) const {
  if (static_cast<int>(frame.features.size()) < params_.relocalisation_min_inliers) return false;
  std::vector<int> words;
  const BowVector bow = vocabulary_.transform(frame.features, &words);
  const std::vector<int> candidates = place_candidates(map, bow, {}, 0.0, params_.relocalisation_candidates);
  for (const int k : candidates) {
    geometry::Posed X;
    std::vector<int> pof;
    const int n = pose_from_keyframe(map, frame, words, k, nullptr, &in_view, X, pof);
    if (n > 0) {
      X_MC = X;
      point_of_feature = std::move(pof);
      inliers = n;
      return true;
    }
  }
  return false;
}

}  // namespace vbic::perception::detail
