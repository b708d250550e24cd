// Loop closure at keyframe insertion: detection by place recognition outside the covisible
// keyframes, the loop's relative pose by PnP against the old keyframe's points (metric: no
// scale to estimate, SE(3)), a pose graph over the keyframes (Ceres, on manifolds), points moved
// with their first keyframe, duplicate points fused. Runs in the calling thread when no
// background BA is pending, so the result does not depend on timing.
#include "mapper_state.hpp"

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>

namespace vbic::perception {

namespace {

// Pose block of X_MC: Eigen quaternion (x, y, z, w), translation.
using PoseBlock = std::array<double, 7>;

PoseBlock to_block(const geometry::Posed& X) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(X.linear()).normalized();
  return {q.x(), q.y(), q.z(), q.w(), X.translation().x(), X.translation().y(), X.translation().z()};
}

geometry::Posed from_block(const PoseBlock& b) {
  geometry::Posed X = geometry::Posed::Identity();
  X.linear() = Eigen::Quaterniond(b[3], b[0], b[1], b[2]).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(b[4], b[5], b[6]);
  return X;
}

// Error of a relative-pose edge: E = Z_ij⁻¹ X_i⁻¹ X_j, as (translation / σ_t, 2 vec(q_E) / σ_r).
struct RelativePoseError {
  Eigen::Quaterniond q_ij;
  Eigen::Vector3d t_ij;
  double inv_sigma_t, inv_sigma_r;

  template <typename T>
  bool operator()(const T* xi, const T* xj, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qi(xi), qj(xj);
    const Eigen::Map<const Eigen::Vector3<T>> ti(xi + 4), tj(xj + 4);
    const Eigen::Quaternion<T> q_est = qi.conjugate() * qj;
    const Eigen::Vector3<T> t_est = qi.conjugate() * (tj - ti);
    const Eigen::Quaternion<T> z_inv = q_ij.conjugate().cast<T>();
    const Eigen::Quaternion<T> q_e = z_inv * q_est;
    const Eigen::Vector3<T> t_e = z_inv * (t_est - t_ij.cast<T>());
    const T sign = q_e.w() < T(0) ? T(-1) : T(1);  // q and −q are the same rotation
    for (int a = 0; a < 3; ++a) {
      r[a] = t_e[a] * T(inv_sigma_t);
      r[3 + a] = sign * T(2) * q_e.vec()[a] * T(inv_sigma_r);
    }
    return true;
  }
};

}  // namespace

std::map<int, int> FeatureMapper::State::covisible_keyframes(int k) const {
  std::map<int, int> shared;
  for (const int p : keyframes[static_cast<std::size_t>(k)].point_of_feature) {
    if (p < 0 || points[static_cast<std::size_t>(p)].bad) continue;
    for (const auto& [kf, f] : points[static_cast<std::size_t>(p)].observations) {
      if (kf != k) ++shared[kf];
    }
  }
  std::erase_if(shared, [&](const auto& e) { return e.second < params.covisible_min_points; });
  return shared;
}

void FeatureMapper::State::detect_and_close_loop(int k) {
  last_keyframe_closed_loop = false;
  last_loop_ms = 0.0;
  // Not within a local window of the last closure: the same loop seen again from the next
  // keyframes (their old neighbours are not all covisible with the recent side yet).
  if (!params.loop_closure || k <= params.local_window ||
      (last_loop_keyframe >= 0 && k - last_loop_keyframe <= params.local_window)) {
    return;
  }
  const auto start = std::chrono::steady_clock::now();
  const KeyframeData& kf = keyframes[static_cast<std::size_t>(k)];
  // The recent side: the local window's predecessors and every keyframe covisible with them.
  std::vector<char> recent(keyframes.size(), 0);
  for (int i = std::max(0, k - params.local_window); i < k; ++i) {
    if (keyframes[static_cast<std::size_t>(i)].bad) continue;
    recent[static_cast<std::size_t>(i)] = 1;
    for (const auto& [c, n] : covisible_keyframes(i)) recent[static_cast<std::size_t>(c)] = 1;
  }
  recent[static_cast<std::size_t>(k)] = 1;
  const std::map<int, int> covisible = covisible_keyframes(k);
  // A loop found by tracking itself: it projects every map point, so when the drift is within
  // its search window the new keyframe already shares points with an old keyframe that nothing
  // on the recent side sees. Otherwise, place recognition: old keyframes scoring at least as well
  // as the least similar covisible keyframe.
  std::vector<int> candidates;
  int best_shared = 0;
  for (const auto& [c, n] : covisible) {
    if (!recent[static_cast<std::size_t>(c)] && n > best_shared) best_shared = n, candidates = {c};
  }
  const bool tracked = !candidates.empty();
  if (!tracked && !vocabulary.empty()) {
    double min_score = std::numeric_limits<double>::infinity();
    for (const auto& [c, n] : covisible) {
      min_score = std::min(min_score, detail::bow_score(kf.bow, keyframes[static_cast<std::size_t>(c)].bow));
    }
    std::vector<char> excluded = recent;
    for (const auto& [c, n] : covisible) excluded[static_cast<std::size_t>(c)] = 1;
    if (std::isfinite(min_score)) candidates = place_candidates(kf.bow, excluded, min_score, params.loop_candidates);
  }
  for (const int c : candidates) {
    // The old place's points only (the candidate's and its covisible keyframes' off the recent
    // side): the pose of keyframe k in the old map, against the drifted one it has now.
    std::vector<char> mask(points.size(), 0);
    std::vector<int> group{c};
    for (const auto& [g, n] : covisible_keyframes(c)) {
      if (!recent[static_cast<std::size_t>(g)]) group.push_back(g);
    }
    for (const int g : group) {
      for (const int p : keyframes[static_cast<std::size_t>(g)].point_of_feature) {
        if (p >= 0) mask[static_cast<std::size_t>(p)] = 1;
      }
    }
    const Frame& frame = kf.frame;
    geometry::Posed X_MK_loop = kf.X_MC;
    int inliers = 0;
    if (tracked) {
      std::vector<int> pof = search_by_projection(frame, X_MK_loop, params.lost_search_radius_px, &mask, false);
      inliers = optimize_pose(frame, X_MK_loop, pof);
    } else {
      std::vector<int> pof;
      inliers = pose_from_keyframe(frame, kf.feature_words, c, &mask, false, X_MK_loop, pof);
    }
    if (inliers < params.loop_min_inliers) continue;
    // When tracking re-found the old place itself, its frames already observe the old points:
    // the loop is tied in the data. Fusing the remaining duplicates on top was measured to make
    // the final map worse there (pipe orbit: ATE 1.2 -> 2.1 mm, the middle of the loop 2 -> 4 mm),
    // so only the poses are corrected; after a real gap (place recognition) they are fused.
    correct_loop(c, k, X_MK_loop, !tracked);
    ++loop_closures;
    last_loop_keyframe = k;
    last_keyframe_closed_loop = true;
    break;
  }
  last_loop_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void FeatureMapper::State::correct_loop(int old_kf, int k, const geometry::Posed& X_MK_loop, bool fuse) {
  const int n = static_cast<int>(keyframes.size());
  std::vector<geometry::Posed> X_old(static_cast<std::size_t>(n));
  std::vector<PoseBlock> blocks(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    X_old[static_cast<std::size_t>(i)] = keyframes[static_cast<std::size_t>(i)].X_MC;
    blocks[static_cast<std::size_t>(i)] = to_block(X_old[static_cast<std::size_t>(i)]);
  }
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>> manifold;
  // σ 1 cm / 0.01 rad for every edge: only the ratio matters, and the loop edge, measured from
  // 60+ inliers, is as trusted as an odometry edge.
  const auto add_edge = [&](int i, int j, const geometry::Posed& Z_ij) {
    auto* cost = new ceres::AutoDiffCostFunction<RelativePoseError, 6, 7, 7>(new RelativePoseError{
        Eigen::Quaterniond(Z_ij.linear()).normalized(), Z_ij.translation(), 100.0, 100.0});
    problem.AddResidualBlock(cost, nullptr, blocks[static_cast<std::size_t>(i)].data(), blocks[static_cast<std::size_t>(j)].data());
  };
  // Edges between consecutive keyframes and between covisible ones (≥ 100 shared points), at the
  // drifted estimates: they keep each stretch's shape while the loop edge closes it.
  int prev = -1;
  for (int i = 0; i < n; ++i) {
    if (keyframes[static_cast<std::size_t>(i)].bad) continue;
    if (prev >= 0) add_edge(prev, i, X_old[static_cast<std::size_t>(prev)].inverse() * X_old[static_cast<std::size_t>(i)]);
    prev = i;
    for (const auto& [j, shared] : covisible_keyframes(i)) {
      if (j >= i || j == prev || shared < 100 || keyframes[static_cast<std::size_t>(j)].bad) continue;
      add_edge(j, i, X_old[static_cast<std::size_t>(j)].inverse() * X_old[static_cast<std::size_t>(i)]);
    }
  }
  add_edge(old_kf, k, X_old[static_cast<std::size_t>(old_kf)].inverse() * X_MK_loop);
  for (int i = 0; i < n; ++i) {
    if (keyframes[static_cast<std::size_t>(i)].bad || !problem.HasParameterBlock(blocks[static_cast<std::size_t>(i)].data())) continue;
    problem.SetManifold(blocks[static_cast<std::size_t>(i)].data(), &manifold);
  }
  // The old side is taken as right: keyframe 0 (the gauge) and the loop's old keyframe fixed.
  for (const int fixed : {0, old_kf}) {
    if (problem.HasParameterBlock(blocks[static_cast<std::size_t>(fixed)].data())) {
      problem.SetParameterBlockConstant(blocks[static_cast<std::size_t>(fixed)].data());
    }
  }
  ceres::Solver::Options options;
  options.max_num_iterations = params.pose_graph_iterations;
  options.linear_solver_type = ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ||
                                       ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)
                                   ? ceres::SPARSE_NORMAL_CHOLESKY
                                   : ceres::DENSE_QR;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable()) return;
  for (int i = 0; i < n; ++i) {
    KeyframeData& kf = keyframes[static_cast<std::size_t>(i)];
    if (!kf.bad) kf.X_MC = from_block(blocks[static_cast<std::size_t>(i)]);
  }
  // Points follow the keyframe of their first observation.
  for (int p = 0; p < static_cast<int>(points.size()); ++p) {
    MapPointData& mp = points[static_cast<std::size_t>(p)];
    if (mp.bad || mp.observations.empty()) continue;
    const auto r = static_cast<std::size_t>(mp.observations.front().first);
    mp.p_M = keyframes[r].X_MC * (X_old[r].inverse() * mp.p_M);
    update_view_direction(p);
  }
  if (!fuse) return;
  // Duplicates: the old place's points projected into the new keyframe and its covisible ones.
  std::vector<int> old_points;
  std::set<int> old_group{old_kf};
  for (const auto& [g, s] : covisible_keyframes(old_kf)) old_group.insert(g);
  std::set<int> seen;
  for (const int g : old_group) {
    for (const int p : keyframes[static_cast<std::size_t>(g)].point_of_feature) {
      if (p >= 0 && !points[static_cast<std::size_t>(p)].bad && seen.insert(p).second) old_points.push_back(p);
    }
  }
  std::vector<int> targets{k};
  for (const auto& [g, s] : covisible_keyframes(k)) {
    if (!old_group.count(g)) targets.push_back(g);
  }
  for (const int t : targets) (void)fuse_points(t, old_points);
}

namespace {
constexpr double kFuseDistanceM = 0.005;  // ~3σ of stereo depth at 0.5–1 m (b = 5 cm)
}  // namespace

int FeatureMapper::State::fuse_points(int keyframe, const std::vector<int>& candidates) {
  KeyframeData& kf = keyframes[static_cast<std::size_t>(keyframe)];
  const geometry::PinholeIntrinsics& K = calib.intrinsics;
  const geometry::Posed X_CM = kf.X_MC.inverse();
  const FeatureGrid grid(kf.frame, K.width, K.height);
  std::vector<int> nearby;
  int fused = 0;
  for (const int q : candidates) {
    const MapPointData& mq = points[static_cast<std::size_t>(q)];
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
    if (p >= 0 && !points[static_cast<std::size_t>(p)].bad) {
      if ((points[static_cast<std::size_t>(p)].p_M - mq.p_M).norm() > kFuseDistanceM) continue;
      merge_point(q, p);
    } else {
      kf.point_of_feature[static_cast<std::size_t>(best_f)] = q;
      points[static_cast<std::size_t>(q)].observations.emplace_back(keyframe, best_f);
      update_view_direction(q);
    }
    ++fused;
  }
  return fused;
}

void FeatureMapper::State::merge_point(int keep, int drop) {
  MapPointData& md = points[static_cast<std::size_t>(drop)];
  for (const auto& [k, f] : md.observations) {
    int& slot = keyframes[static_cast<std::size_t>(k)].point_of_feature[static_cast<std::size_t>(f)];
    bool keep_seen = false;
    for (const auto& [k2, f2] : points[static_cast<std::size_t>(keep)].observations) keep_seen |= k2 == k;
    if (keep_seen) {
      slot = -1;  // `keep` is already observed in that keyframe: the duplicate observation goes
    } else {
      slot = keep;
      points[static_cast<std::size_t>(keep)].observations.emplace_back(k, f);
    }
  }
  MapPointData& mk = points[static_cast<std::size_t>(keep)];
  mk.visible += md.visible;
  mk.found += md.found;
  md.observations.clear();
  md.bad = true;
  update_view_direction(keep);
}

}  // namespace vbic::perception
