// Relocalisation after a real loss and loop closure (feature_mapper.hpp), against ground truth:
// rendered scans of the bundled targets, and a synthetic world for the fast cases.
#include "vbic/perception/feature_mapper.hpp"

#include "perception/scan_fixture.hpp"
#include "perception/synthetic_world.hpp"
#include "vbic/perception/front_end.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <random>

namespace vbic::perception {
namespace {

using testing::SyntheticWorld;

// A step of a rendered sequence: a true camera pose, or nothing (the lens covered: a blank pair).
using Step = std::optional<geometry::Posed>;

struct SequenceRun {
  std::vector<TrackResult> results;
  MapperSummary summary;
  std::vector<TrajectoryPose> online;      // before finish(): as the mission would have used them
  std::vector<TrajectoryPose> trajectory;  // after the global BA
  double max_track_ms = 0.0, total_track_ms = 0.0, finish_ms = 0.0;
};

struct RenderedSequence {
  StereoCalibration calib;
  std::vector<Frame> frames;
};

// Renders `steps` with the stereo rig (b = 5 cm) through the front end; blank steps are uniform grey.
RenderedSequence render_sequence(const std::string& scene_name, const std::vector<Step>& steps) {
  testing::SceneData scene = testing::load_scene(scene_name);
  render::CameraRigParams rig_params;
  rig_params.baseline_m = 0.05;
  render::CameraRig rig(*scene.renderer, rig_params);
  RenderedSequence out;
  out.calib = {rig_params.intrinsics, rig_params.baseline_m};
  io::RgbImage blank;
  blank.width = out.calib.intrinsics.width;
  blank.height = out.calib.intrinsics.height;
  blank.rgb.assign(static_cast<std::size_t>(blank.width * blank.height * 3), 128);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const double t = 0.1 * static_cast<double>(i);
    if (steps[i]) {
      const render::StereoFrame images = rig.render_stereo(*steps[i]);
      out.frames.push_back(make_stereo_frame(images.left, images.right, out.calib, {}, t));
    } else {
      out.frames.push_back(make_stereo_frame(blank, blank, out.calib, {}, t));
    }
  }
  return out;
}

SequenceRun map_sequence(const RenderedSequence& sequence, const MapperParams& params) {
  FeatureMapper mapper(sequence.calib, params);
  SequenceRun run;
  for (const Frame& frame : sequence.frames) {
    const auto start = std::chrono::steady_clock::now();
    run.results.push_back(mapper.track(frame));
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    run.max_track_ms = std::max(run.max_track_ms, ms);
    run.total_track_ms += ms;
  }
  run.online = mapper.trajectory();
  const auto start = std::chrono::steady_clock::now();
  run.summary = mapper.finish();
  run.finish_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  run.trajectory = mapper.trajectory();
  return run;
}

// Position error of frame i (ok frames only) in M = the first camera's frame.
double position_error(const std::vector<TrajectoryPose>& trajectory, const std::vector<Step>& steps, std::size_t i) {
  const geometry::Posed X_WM = *steps.front();
  return (trajectory[i].X_MC.translation() - (X_WM.inverse() * *steps[i]).translation()).norm();
}

// Out along the tests' half-cylinder arc, the lens covered, and back in view 22° and 0.39 m from
// where it was lost: beyond the jump check and the 40 px retry, so only relocalisation finds it.
TEST(Relocalisation, HalfCylinderAfterCoveredLensAndJump) {
  const std::vector<geometry::Posed> arc = testing::arc_poses({1.5, 0.0, 1.5}, {-1.0, 0.0, 0.0}, 1.0, 50.0, 40);
  std::vector<Step> steps;
  for (int i = 0; i <= 24; ++i) steps.emplace_back(arc[static_cast<std::size_t>(i)]);
  for (int i = 0; i < 4; ++i) steps.emplace_back(std::nullopt);
  for (int i = 6; i <= 15; ++i) steps.emplace_back(arc[static_cast<std::size_t>(i)]);
  const std::size_t back = 29;  // first frame after the covered stretch
  const SequenceRun run = map_sequence(render_sequence("half_cylinder", steps), {});
  ASSERT_TRUE(run.summary.ok) << run.summary.message;
  for (std::size_t i = 25; i < back; ++i) EXPECT_EQ(run.results[i].status, TrackingStatus::lost) << i;
  const TrackResult& r = run.results[back];
  ASSERT_EQ(r.status, TrackingStatus::ok) << r.message;
  EXPECT_TRUE(r.relocalised);
  EXPECT_TRUE(run.trajectory[back].relocalised);
  EXPECT_EQ(run.summary.frames_relocalised, 1);
  EXPECT_EQ(run.summary.frames_lost, 4);
  const geometry::Posed X_WM = *steps.front();
  const double online_error = (r.X_MC.translation() - (X_WM.inverse() * *steps[back]).translation()).norm();
  double max_after = 0.0;
  for (std::size_t i = back; i < steps.size(); ++i) {
    ASSERT_EQ(run.trajectory[i].status, TrackingStatus::ok) << i;
    max_after = std::max(max_after, position_error(run.trajectory, steps, i));
  }
  std::printf("[ info     ] relocalised frame %zu with %d inliers in %.1f ms, online error %.2f mm; "
              "max error after it %.2f mm (final map) | %s\n",
              back, r.inliers, r.relocalisation_ms, 1e3 * online_error, 1e3 * max_after, run.summary.message.c_str());
  double max_before = 0.0;
  for (std::size_t i = 0; i < 25; ++i) max_before = std::max(max_before, position_error(run.trajectory, steps, i));
  std::printf("[ info     ] max error before the loss %.2f mm\n", 1e3 * max_before);
  // As good as the map it was found in (its own error is 4-6 mm on this short arc), after a
  // 390 mm jump.
  EXPECT_LT(online_error, max_before + 0.001);
  EXPECT_LT(max_after, max_before + 0.001);
  EXPECT_LT(max_after, 0.01);
}


// Lost, then features that match the map by descriptor but sit in the wrong places (no
// consistent pose): never accepted; then a view 0.35 m and 12° away: relocalised exactly.
TEST(Relocalisation, SyntheticJumpAndNoWildPose) {
  const SyntheticWorld world(7);
  FeatureMapper mapper(world.calib);
  for (int i = 0; i < 6; ++i) {
    const geometry::Posed X = geometry::make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.01 * i, 0, 0));
    ASSERT_EQ(mapper.track(world.frame(X, 0.1 * i)).status, TrackingStatus::ok);
  }
  EXPECT_EQ(mapper.track(Frame{}).status, TrackingStatus::lost);
  Frame shuffled = world.frame(geometry::Posed::Identity(), 0.7);
  std::mt19937_64 rng(11);
  for (std::size_t i = shuffled.features.size(); i-- > 1;) {
    const std::size_t j = std::uniform_int_distribution<std::size_t>(0, i)(rng);
    std::swap(shuffled.features[i].uv, shuffled.features[j].uv);
  }
  const TrackResult wild = mapper.track(shuffled);
  EXPECT_EQ(wild.status, TrackingStatus::lost) << wild.message;
  EXPECT_FALSE(wild.relocalised);
  const geometry::Posed X_jump = geometry::make_pose(
      Eigen::AngleAxisd(12.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix(),
      Eigen::Vector3d(0.35, 0.05, 0.0));
  const TrackResult back = mapper.track(world.frame(X_jump, 0.8));
  ASSERT_EQ(back.status, TrackingStatus::ok) << back.message;
  EXPECT_TRUE(back.relocalised);
  EXPECT_LT((back.X_MC.translation() - X_jump.translation()).norm(), 1e-6);
  const MapperSummary summary = mapper.finish();
  EXPECT_EQ(summary.frames_relocalised, 1);
  EXPECT_EQ(summary.frames_lost, 2);
}

// A textured pillar of synthetic points (random descriptors) on a vertical cylinder of radius
// 0.3 m about the z axis; a point is seen when its outward normal faces the camera.
struct SyntheticPillar {
  StereoCalibration calib{geometry::PinholeIntrinsics::from_horizontal_fov(640, 480, 1.2), 0.05};
  std::vector<Eigen::Vector3d> points;
  std::vector<Descriptor> descriptors;
  explicit SyntheticPillar(std::uint64_t seed, int n = 3000) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi), height(-0.3, 0.3);
    std::uniform_int_distribution<int> byte(0, 255);
    for (int i = 0; i < n; ++i) {
      const double a = angle(rng);
      points.emplace_back(0.3 * std::cos(a), 0.3 * std::sin(a), height(rng));
      Descriptor d;
      for (auto& x : d) x = static_cast<std::uint8_t>(byte(rng));
      descriptors.push_back(d);
    }
  }
  // `disparity_bias_px` is added to every u_R: a stereo calibration drifting.
  Frame frame(const geometry::Posed& X_WC, double t, double disparity_bias_px, double noise_px = 0.0) const {
    std::mt19937_64 rng(static_cast<std::uint64_t>(1000.0 * t) + 17);
    std::normal_distribution<double> noise(0.0, noise_px > 0.0 ? noise_px : 1.0);
    const double k = noise_px > 0.0 ? 1.0 : 0.0;
    Frame f;
    f.timestamp_s = t;
    f.level_scale = {1.0};
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d n(points[i].x(), points[i].y(), 0.0);
      const Eigen::Vector3d to_camera = X_WC.translation() - points[i];
      if (n.normalized().dot(to_camera.normalized()) < 0.3) continue;
      const Eigen::Vector3d p_C = X_WC.inverse() * points[i];
      const Eigen::Vector2d uv = calib.intrinsics.project(p_C);
      if (p_C.z() < 0.1 || !calib.intrinsics.contains(uv.x(), uv.y())) continue;
      Feature feature;
      feature.uv = uv + k * Eigen::Vector2d(noise(rng), noise(rng));
      feature.descriptor = descriptors[i];
      const double disparity = calib.bf() / p_C.z() - disparity_bias_px + k * noise(rng);
      feature.depth_m = calib.bf() / disparity;
      feature.u_right = feature.uv.x() - disparity;
      f.features.push_back(feature);
    }
    return f;
  }
};

struct LoopRun {
  int closed_at = -1, closures = 0, ok = 0;
  double loop_ms = 0.0;
  std::vector<TrajectoryPose> online, final_trajectory;
  MapperSummary summary;
};

// One orbit of the pillar at 0.8 m from its axis, 5° a frame after a gentle start, ending where
// it began; the features carry seeded Gaussian noise of `noise_px` (u, v and disparity), whose
// drift over the loop is what loop closure must remove.
LoopRun run_pillar_orbit(bool loop_closure, double noise_px, std::vector<geometry::Posed>& truth) {
  const SyntheticPillar pillar(5, 1500);
  std::vector<double> angles{0.0};
  for (int i = 1; angles.back() < 360.0; ++i) angles.push_back(std::min(360.0, angles.back() + std::min(5.0, 1.0 * i)));
  truth.clear();
  for (const double deg : angles) {
    const double a = deg * std::numbers::pi / 180.0;
    const Eigen::Vector3d p_WC(0.8 * std::cos(a), 0.8 * std::sin(a), 0.05 * std::sin(3.0 * a));
    truth.push_back(geometry::look_at_camera_pose(p_WC, Eigen::Vector3d(0, 0, p_WC.z())));
  }
  MapperParams params;
  params.loop_closure = loop_closure;
  FeatureMapper mapper(pillar.calib, params);
  LoopRun run;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const TrackResult r = mapper.track(pillar.frame(truth[i], 0.1 * static_cast<double>(i), 0.0, noise_px));
    run.ok += r.status == TrackingStatus::ok ? 1 : 0;
    if (r.loop_closed) {
      run.closed_at = static_cast<int>(i);
      run.loop_ms = r.loop_ms;
      ++run.closures;
    }
  }
  run.online = mapper.trajectory();
  run.summary = mapper.finish();
  run.final_trajectory = mapper.trajectory();
  return run;
}

double trajectory_rmse(const std::vector<TrajectoryPose>& trajectory, const std::vector<geometry::Posed>& truth) {
  double sum = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    sum += (trajectory[i].X_MC.translation() - (truth.front().inverse() * truth[i]).translation()).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(truth.size()));
}

double last_error(const std::vector<TrajectoryPose>& trajectory, const std::vector<geometry::Posed>& truth) {
  return (trajectory.back().X_MC.translation() - (truth.front().inverse() * truth.back()).translation()).norm();
}

// With 1 px of noise the orbit drifts ~6 cm by the time it is back at its start: beyond the
// tracking's search windows, so only place recognition finds the start again.
TEST(LoopClosure, PillarOrbitWithDrift) {
  std::vector<geometry::Posed> truth;
  const LoopRun without = run_pillar_orbit(false, 1.0, truth);
  const LoopRun with = run_pillar_orbit(true, 1.0, truth);
  const LoopRun again = run_pillar_orbit(true, 1.0, truth);
  std::printf("[ info     ] without loop closure: ATE %.2f mm online, %.2f mm after global BA, last frame %.2f mm online\n"
              "[ info     ] with: closed at frame %d of %zu (%.1f ms), ATE %.2f mm online, %.2f mm after global BA, last frame %.2f mm online\n",
              1e3 * trajectory_rmse(without.online, truth), 1e3 * trajectory_rmse(without.final_trajectory, truth),
              1e3 * last_error(without.online, truth), with.closed_at, truth.size(), with.loop_ms,
              1e3 * trajectory_rmse(with.online, truth), 1e3 * trajectory_rmse(with.final_trajectory, truth),
              1e3 * last_error(with.online, truth));
  EXPECT_EQ(without.ok, static_cast<int>(truth.size()));
  EXPECT_EQ(with.ok, static_cast<int>(truth.size()));
  EXPECT_EQ(without.closures, 0);
  EXPECT_EQ(with.closures, 1);
  EXPECT_EQ(with.summary.loop_closures, 1);
  EXPECT_GE(with.closed_at, static_cast<int>(truth.size()) - 8);  // only once back at the start
  EXPECT_GT(last_error(without.online, truth), 0.03);                // the drift is real
  EXPECT_LT(last_error(with.online, truth), 0.3 * last_error(without.online, truth));
  EXPECT_LT(trajectory_rmse(with.online, truth), 0.8 * trajectory_rmse(without.online, truth));
  EXPECT_LT(trajectory_rmse(with.final_trajectory, truth), 0.5 * trajectory_rmse(without.final_trajectory, truth));
  // Deterministic: the same input gives the same output, bit for bit.
  ASSERT_EQ(again.final_trajectory.size(), with.final_trajectory.size());
  for (std::size_t i = 0; i < with.final_trajectory.size(); ++i) {
    EXPECT_TRUE(again.final_trajectory[i].X_MC.matrix() == with.final_trajectory[i].X_MC.matrix()) << i;
  }
}

// Exact measurements: tracking itself finds the start again (no drift), the loop is still
// detected and its correction changes nothing.
TEST(LoopClosure, PillarOrbitExactIsHarmless) {
  std::vector<geometry::Posed> truth;
  const LoopRun with = run_pillar_orbit(true, 0.0, truth);
  EXPECT_EQ(with.closures, 1);
  EXPECT_LT(trajectory_rmse(with.online, truth), 1e-6);
  EXPECT_LT(trajectory_rmse(with.final_trajectory, truth), 1e-6);
}

TEST(Relocalisation, RejectsBadParams) {
  const SyntheticWorld world(1);
  MapperParams p;
  p.relocalisation_min_inliers = p.min_inliers - 1;
  EXPECT_THROW(FeatureMapper(world.calib, p), std::invalid_argument);
  p = {};
  p.place_ratio = 0.0;
  EXPECT_THROW(FeatureMapper(world.calib, p), std::invalid_argument);
  p = {};
  p.vocabulary_words = 0;
  EXPECT_THROW(FeatureMapper(world.calib, p), std::invalid_argument);
  p = {};
  p.loop_min_inliers = 5;
  EXPECT_THROW(FeatureMapper(world.calib, p), std::invalid_argument);
}

}  // namespace
}  // namespace vbic::perception
