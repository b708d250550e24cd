// Mapping steps of FeatureMapper: the first keyframe, keyframe decisions and insertion, new points
// from stereo depth, local (in the background or not) and global bundle adjustment, point and
// keyframe culling.
#include "mapper_state.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <set>

namespace vbic::perception {

namespace {

double feature_sigma(const Frame& frame, const Feature& f) {
  return frame.level_scale.empty() ? 1.0 : frame.level_scale[static_cast<std::size_t>(f.octave)];
}

}  // namespace

void FeatureMapper::State::update_view_direction(int point) {
  MapPointData& mp = points[static_cast<std::size_t>(point)];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& [kf, f] : mp.observations) {
    sum += (mp.p_M - keyframes[static_cast<std::size_t>(kf)].X_MC.translation()).normalized();
  }
  if (sum.norm() > 0.0) mp.view_direction_M = sum.normalized();
}

void FeatureMapper::State::mark_bad(int point) {
  MapPointData& mp = points[static_cast<std::size_t>(point)];
  for (const auto& [kf, f] : mp.observations) {
    keyframes[static_cast<std::size_t>(kf)].point_of_feature[static_cast<std::size_t>(f)] = -1;
  }
  mp.observations.clear();
  mp.bad = true;
}

void FeatureMapper::State::initialize(const Frame& frame, int frame_index) {
  insert_keyframe(frame, frame_index, geometry::Posed::Identity(), std::vector<int>(frame.features.size(), -1));
}

bool FeatureMapper::State::need_keyframe(const Frame& frame, const std::vector<int>& point_of_feature) const {
  // After ORB-SLAM2's Tracking::NeedNewKeyFrame (stereo / RGB-D), with a reference count that
  // means the same for both sensors: of the reference keyframe's points, those tracking has
  // found again in some later frame (`found` > 1), and of those, how many this frame tracks. The
  // old count, every point of the keyframe against every inlier, asked an RGB-D frame to track
  // 75 % of ~1200 points made from its depth, while ORB re-detects only 60–80 % of a view's
  // corners in the next frame (a different 1200 each time; stereo points, corners found in both
  // images, repeat better): a keyframe every 1–3 frames, 103–135 of 160 on a fast scan.
  const int r = static_cast<int>(keyframes.size()) - 1;
  const KeyframeData& ref = keyframes.back();
  int ref_points = 0;
  for (const int p : ref.point_of_feature) {
    if (p >= 0 && !points[static_cast<std::size_t>(p)].bad && points[static_cast<std::size_t>(p)].found > 1) ++ref_points;
  }
  int ref_tracked = 0, tracked_close = 0, untracked_close = 0;
  for (std::size_t f = 0; f < frame.features.size(); ++f) {
    const int q = point_of_feature[f];
    if (q >= 0) {
      const auto& obs = points[static_cast<std::size_t>(q)].observations;
      ref_tracked += std::any_of(obs.begin(), obs.end(), [r](const std::pair<int, int>& o) { return o.first == r; }) ? 1 : 0;
    }
    if (frame.features[f].has_stereo()) (q >= 0 ? tracked_close : untracked_close) += 1;
  }
  // Few close points tracked while many new ones could be made (ORB-SLAM2's rule for stereo).
  const bool need_close = tracked_close < 100 && untracked_close > 70;
  // The view has changed enough: a share of the reference's points is no longer tracked.
  const bool changed = ref_tracked < params.keyframe_track_ratio * ref_points || need_close;
  // Tracking is weak: insert now, even while the local BA runs (it is then waited for).
  const bool weak = ref_tracked < params.keyframe_weak_ratio * ref_points || need_close;
  // Local mapping is idle when no background BA is pending (decided at fixed frames: deterministic).
  const bool idle = !pending_job;
  const bool due = frames_since_keyframe >= params.max_frames_between_keyframes;
  return changed && (idle || weak || due);
}

void FeatureMapper::State::insert_keyframe(const Frame& frame, int frame_index, const geometry::Posed& X_MC,
                                           const std::vector<int>& point_of_feature) {
  const int k = static_cast<int>(keyframes.size());
  keyframes.push_back({frame_index, X_MC, frame, point_of_feature});
  KeyframeData& kf = keyframes.back();
  for (int f = 0; f < static_cast<int>(frame.features.size()); ++f) {
    const Feature& feature = frame.features[static_cast<std::size_t>(f)];
    int& p = kf.point_of_feature[static_cast<std::size_t>(f)];
    if (p >= 0) {
      MapPointData& mp = points[static_cast<std::size_t>(p)];
      mp.observations.emplace_back(k, f);
      mp.descriptor = feature.descriptor;
      update_view_direction(p);
    } else if (feature.has_stereo()) {
      MapPointData mp;
      mp.p_M = X_MC * calib.intrinsics.unproject(feature.uv.x(), feature.uv.y(), feature.depth_m);
      mp.descriptor = feature.descriptor;
      mp.observations.emplace_back(k, f);
      mp.view_direction_M = (mp.p_M - X_MC.translation()).normalized();
      mp.first_keyframe = k;
      p = static_cast<int>(points.size());
      points.push_back(mp);
    }
  }
  frames_since_keyframe = 0;
  update_place_recognition(k);
  if (k == 0) return;
  // Before the local BA's snapshot, so that it starts from the corrected poses.
  detect_and_close_loop(k);
  if (params.local_ba_delay_frames == 0) {
    (void)bundle_adjust(local_window(), params.local_ba_iterations);
    cull_points();
    cull_keyframes();
    return;
  }
  // In the background, on a snapshot: applied by finish_pending_ba() at a fixed later frame.
  auto job = std::make_unique<BaJob>();
  if (!make_ba_job(local_window(), params.local_ba_iterations, *job)) {
    cull_points();
    cull_keyframes();
    return;
  }
  BaJob* raw = job.get();
  pending_job = std::move(job);
  pending_apply_frame = frame_index + params.local_ba_delay_frames;
  pending_worker = std::async(std::launch::async, [raw] { raw->run(); });
}

bool FeatureMapper::State::make_ba_job(const std::vector<int>& free, int iterations, BaJob& job) const {
  const std::set<int> free_set(free.begin(), free.end());
  // The points seen by the free keyframes, and every keyframe that sees them (fixed if not free).
  std::set<int> point_set;
  for (const int k : free) {
    for (const int p : keyframes[static_cast<std::size_t>(k)].point_of_feature) {
      if (p >= 0 && !points[static_cast<std::size_t>(p)].bad) point_set.insert(p);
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
    problem.points.push_back({points[static_cast<std::size_t>(p)].p_M, false});
    const MapPointData& mp = points[static_cast<std::size_t>(p)];
    for (std::size_t o = 0; o < mp.observations.size(); ++o) {
      const auto [k, f] = mp.observations[o];
      auto it = camera_of_keyframe.find(k);
      if (it == camera_of_keyframe.end()) {
        it = camera_of_keyframe.emplace(k, static_cast<int>(problem.cameras.size())).first;
        job.keyframe_of_camera.push_back(k);
        // Keyframe 0 defines the map frame: always fixed (the gauge).
        problem.cameras.push_back({keyframes[static_cast<std::size_t>(k)].X_MC, k == 0 || !free_set.count(k)});
      }
      const KeyframeData& kf = keyframes[static_cast<std::size_t>(k)];
      const Feature& feature = kf.frame.features[static_cast<std::size_t>(f)];
      BaObservation obs;
      obs.camera = it->second;
      obs.point = point_index;
      obs.uv = feature.uv;
      obs.u_right = feature.has_stereo() ? feature.u_right : -1.0;
      obs.sigma_px = feature_sigma(kf.frame, feature);
      problem.observations.push_back(obs);
      job.source.emplace_back(p, static_cast<int>(o));
    }
  }
  bool any_fixed = false;
  for (const BaCamera& c : problem.cameras) any_fixed |= c.fixed;
  if (!any_fixed || problem.observations.empty()) return false;
  job.iterations = iterations;
  job.options = params.ba;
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

BaStatus FeatureMapper::State::apply_ba_job(const BaJob& job) {
  const BaProblem& problem = job.problem;
  const BaResult& result = job.result;
  if (result.status == BaStatus::failed) return result.status;
  for (std::size_t c = 0; c < problem.cameras.size(); ++c) {
    if (!problem.cameras[c].fixed) keyframes[static_cast<std::size_t>(job.keyframe_of_camera[c])].X_MC = problem.cameras[c].X_WC;
  }
  for (std::size_t i = 0; i < problem.points.size(); ++i) {
    points[static_cast<std::size_t>(job.point_of_index[i])].p_M = problem.points[i].p_W;
  }
  // Remove outlier observations (from the back, so observation indices stay valid).
  for (std::size_t i = problem.observations.size(); i-- > 0;) {
    if (result.chi2[i] <= outlier_chi2(problem.observations[i])) continue;
    const auto [p, o] = job.source[i];
    MapPointData& mp = points[static_cast<std::size_t>(p)];
    const auto [k, f] = mp.observations[static_cast<std::size_t>(o)];
    keyframes[static_cast<std::size_t>(k)].point_of_feature[static_cast<std::size_t>(f)] = -1;
    mp.observations.erase(mp.observations.begin() + o);
  }
  for (const int p : job.point_of_index) {
    if (points[static_cast<std::size_t>(p)].observations.empty()) {
      mark_bad(p);
    } else {
      update_view_direction(p);
    }
  }
  return result.status;
}

BaStatus FeatureMapper::State::bundle_adjust(const std::vector<int>& free_keyframes, int iterations) {
  std::vector<int> free = free_keyframes;
  if (free.empty()) {
    for (int i = 1; i < static_cast<int>(keyframes.size()); ++i) {
      if (!keyframes[static_cast<std::size_t>(i)].bad) free.push_back(i);
    }
  }
  if (free.empty()) return BaStatus::converged;
  BaJob job;
  if (!make_ba_job(free, iterations, job)) return BaStatus::converged;
  job.run();
  return apply_ba_job(job);
}

std::vector<int> FeatureMapper::State::local_window() const {
  // The newest `local_window` keyframes that were not culled, oldest first (never keyframe 0).
  std::vector<int> window;
  for (int i = static_cast<int>(keyframes.size()) - 1; i >= 1 && static_cast<int>(window.size()) < params.local_window;
       --i) {
    if (!keyframes[static_cast<std::size_t>(i)].bad) window.push_back(i);
  }
  std::reverse(window.begin(), window.end());
  return window;
}

geometry::Posed FeatureMapper::State::keyframe_pose(int k) const {
  geometry::Posed X_KC = geometry::Posed::Identity();  // the culled chain walked so far
  while (keyframes[static_cast<std::size_t>(k)].bad) {
    const KeyframeData& kf = keyframes[static_cast<std::size_t>(k)];
    X_KC = kf.X_PK * X_KC;
    k = kf.parent;
  }
  return keyframes[static_cast<std::size_t>(k)].X_MC * X_KC;
}

void FeatureMapper::State::remove_keyframe(int k) {
  KeyframeData& kf = keyframes[static_cast<std::size_t>(k)];
  int parent = k - 1;
  while (keyframes[static_cast<std::size_t>(parent)].bad) --parent;  // keyframe 0 is never culled
  kf.parent = parent;
  kf.X_PK = keyframes[static_cast<std::size_t>(parent)].X_MC.inverse() * kf.X_MC;
  kf.bad = true;
  for (int f = 0; f < static_cast<int>(kf.point_of_feature.size()); ++f) {
    const int p = kf.point_of_feature[static_cast<std::size_t>(f)];
    if (p < 0) continue;
    kf.point_of_feature[static_cast<std::size_t>(f)] = -1;
    MapPointData& mp = points[static_cast<std::size_t>(p)];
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
  ++keyframes_culled;
}

void FeatureMapper::State::cull_keyframes() {
  if (!params.keyframe_culling) return;
  const int newest = static_cast<int>(keyframes.size()) - 1;
  for (const int k : local_window()) {
    if (k == 0 || k == newest) continue;
    const KeyframeData& kf = keyframes[static_cast<std::size_t>(k)];
    // Of its points with stereo depth (ORB-SLAM2 counts only close points for stereo), how many
    // are seen by >= redundant_observers other keyframes at the same or a finer scale (octave at
    // most one above)?
    int close = 0, redundant = 0;
    for (int f = 0; f < static_cast<int>(kf.point_of_feature.size()); ++f) {
      const int p = kf.point_of_feature[static_cast<std::size_t>(f)];
      const Feature& feature = kf.frame.features[static_cast<std::size_t>(f)];
      if (p < 0 || !feature.has_stereo()) continue;
      ++close;
      const MapPointData& mp = points[static_cast<std::size_t>(p)];
      if (static_cast<int>(mp.observations.size()) <= params.redundant_observers) continue;
      int others = 0;
      for (const auto& [k2, f2] : mp.observations) {
        if (k2 == k) continue;
        if (keyframes[static_cast<std::size_t>(k2)].frame.features[static_cast<std::size_t>(f2)].octave <= feature.octave + 1) {
          ++others;
        }
      }
      if (others >= params.redundant_observers) ++redundant;
    }
    if (close > 0 && redundant > params.redundant_ratio * close) remove_keyframe(k);
  }
}

double FeatureMapper::State::finish_pending_ba() {
  last_ba_applied = false;
  if (!pending_job) return 0.0;
  const auto start = std::chrono::steady_clock::now();
  pending_worker.get();  // rethrows what the worker threw
  const double wait_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const std::unique_ptr<BaJob> job = std::move(pending_job);
  pending_apply_frame = -1;
  (void)apply_ba_job(*job);
  cull_points();
  cull_keyframes();
  last_ba_ms = 1e3 * job->seconds;
  last_ba_applied = true;
  return wait_ms;
}

void FeatureMapper::State::cull_points() {
  const int k = static_cast<int>(keyframes.size()) - 1;
  for (int p = 0; p < static_cast<int>(points.size()); ++p) {
    MapPointData& mp = points[static_cast<std::size_t>(p)];
    if (mp.bad) continue;
    // Found in under a quarter of the frames that should have seen it: a bad match or a point
    // on a silhouette. Not re-observed in any other keyframe two keyframes on: unreliable.
    const bool rarely_found = mp.visible >= 8 && mp.found < 0.25 * mp.visible;
    const bool unconfirmed = k - mp.first_keyframe >= 2 && mp.observations.size() < 2;
    if (rarely_found || unconfirmed) mark_bad(p);
  }
}

}  // namespace vbic::perception
