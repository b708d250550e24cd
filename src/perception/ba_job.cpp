#include "ba_job.hpp"

#include <chrono>
#include <map>
#include <set>

namespace vbic::perception::detail {

bool BaJob::make(const Map& map, const StereoCalibration& calib, const BaOptions& options,
                 const std::vector<int>& free, int iterations, BaJob& job) {
  const std::set<int> free_set(free.begin(), free.end());
  // The points seen by the free keyframes, and every keyframe that sees them (fixed if not free).
  std::set<int> point_set;
  for (const int k : free) {
    for (const int p : map.keyframe(k).point_of_feature) {
      if (p >= 0 && !map.point(p).bad) point_set.insert(p);
    }
  }
  BaProblem& problem = job.problem;
  problem = BaProblem{};
  problem.calib = calib;
  job.keyframe_of_camera.clear();
  job.point_of_index.clear();
  job.source.clear();
  std::map<int, int> camera_of_keyframe;
  for (const int p : point_set) {
    const int point_index = static_cast<int>(problem.points.size());
    job.point_of_index.push_back(p);
    const MapPoint& mp = map.point(p);
    problem.points.push_back({mp.p_M, false});
    for (std::size_t o = 0; o < mp.observations.size(); ++o) {
      const auto [k, f] = mp.observations[o];
      auto it = camera_of_keyframe.find(k);
      if (it == camera_of_keyframe.end()) {
        it = camera_of_keyframe.emplace(k, static_cast<int>(problem.cameras.size())).first;
        job.keyframe_of_camera.push_back(k);
        // Keyframe 0 defines the map frame: always fixed (the gauge).
        problem.cameras.push_back({map.keyframe(k).X_MC, k == 0 || !free_set.count(k)});
      }
      const Keyframe& kf = map.keyframe(k);
      const Feature& feature = kf.frame.features[static_cast<std::size_t>(f)];
      BaObservation obs;
      obs.camera = it->second;
      obs.point = point_index;
      obs.uv = feature.uv;
      obs.u_right = feature.has_stereo() ? feature.u_right : -1.0;
      obs.sigma_px = kf.frame.level_scale.empty() ? 1.0 : kf.frame.level_scale[static_cast<std::size_t>(feature.octave)];
      problem.observations.push_back(obs);
      job.source.emplace_back(p, static_cast<int>(o));
    }
  }
  bool any_fixed = false;
  for (const BaCamera& c : problem.cameras) any_fixed |= c.fixed;
  if (!any_fixed || problem.observations.empty()) return false;
  job.iterations = iterations;
  job.options = options;
  return true;
}

void BaJob::run() {
  const auto start = std::chrono::steady_clock::now();
  // Two passes as ORB-SLAM2: a first solve with the Huber kernel, then outliers out and again.
  BaOptions o = options;
  o.max_iterations = iterations;
  result = solve_bundle_adjustment_two_pass(problem, o);
  seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

BaStatus BaJob::apply(Map& map) const {
  if (result.status == BaStatus::failed) return result.status;
  for (std::size_t c = 0; c < problem.cameras.size(); ++c) {
    if (!problem.cameras[c].fixed) map.set_keyframe_pose(keyframe_of_camera[c], problem.cameras[c].X_WC);
  }
  for (std::size_t i = 0; i < problem.points.size(); ++i) map.set_point_position(point_of_index[i], problem.points[i].p_W);
  // Remove outlier observations (from the back, so observation indices stay valid).
  for (std::size_t i = problem.observations.size(); i-- > 0;) {
    if (result.chi2[i] <= outlier_chi2(problem.observations[i])) continue;
    const auto [p, o] = source[i];
    map.remove_observation(p, o);
  }
  for (const int p : point_of_index) {
    if (map.point(p).observations.empty()) {
      map.mark_bad(p);
    } else {
      map.update_view_direction(p);
    }
  }
  return result.status;
}

}  // namespace vbic::perception::detail
