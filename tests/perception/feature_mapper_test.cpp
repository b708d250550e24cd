// Mapping rendered scans of the bundled targets, against their ground truth (issue 5's floors).
#include "vbic/perception/feature_mapper.hpp"

#include "perception/scan_fixture.hpp"
#include "perception/synthetic_world.hpp"
#include "vbic/perception/front_end.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <chrono>
#include <random>
#include <cstdio>

namespace vbic::perception {
namespace {

using testing::SyntheticWorld;

enum class Sensor { stereo, rgbd };

struct ScanCase {
  std::string scene;
  Eigen::Vector3d centre_W;
  Eigen::Vector3d towards_W;
  Sensor sensor = Sensor::stereo;
  int frames = 40;
  double distance_m = 1.0;
  double sweep_deg = 50.0;
  double image_noise = 0.0;  ///< Gaussian grey-level σ of the renders
};

testing::ScanMetrics run_scan(const ScanCase& c, MapperSummary* summary_out = nullptr,
                              std::vector<TrackResult>* results_out = nullptr) {
  testing::SceneData scene = testing::load_scene(c.scene);
  render::CameraRigParams rig_params;
  rig_params.baseline_m = 0.05;
  rig_params.image_noise.sigma = c.image_noise;
  render::CameraRig rig(*scene.renderer, rig_params);
  StereoCalibration calib{rig_params.intrinsics, rig_params.baseline_m};
  if (c.sensor == Sensor::rgbd) calib.baseline_m = 0.08;  // virtual: fx b ≈ 37 px, as ORB-SLAM2's TUM setting
  FeatureMapper mapper(calib);
  const std::vector<geometry::Posed> poses = testing::arc_poses(c.centre_W, c.towards_W, c.distance_m, c.sweep_deg, c.frames);
  double seconds = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const double t = 0.1 * static_cast<double>(i);
    Frame frame;
    if (c.sensor == Sensor::stereo) {
      const render::StereoFrame images = rig.render_stereo(poses[i]);
      const auto start = std::chrono::steady_clock::now();
      frame = make_stereo_frame(images.left, images.right, calib, {}, t);
      const TrackResult r = mapper.track(frame);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (results_out) results_out->push_back(r);
    } else {
      const render::RgbdFrame images = rig.render_rgbd(poses[i]);
      const auto start = std::chrono::steady_clock::now();
      frame = make_rgbd_frame(images.colour, images.depth, calib, {}, t);
      const TrackResult r = mapper.track(frame);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (results_out) results_out->push_back(r);
    }
  }
  const auto start = std::chrono::steady_clock::now();
  const MapperSummary summary = mapper.finish();
  const double finish_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (summary_out) *summary_out = summary;
  testing::ScanMetrics m = testing::evaluate(mapper, poses, scene.meshes);
  m.seconds_per_frame = seconds / static_cast<double>(poses.size());
  std::printf("[ info     ] %s %s: %d/%d ok, %d lost, %d kf, %d pts | ATE %.2f mm (aligned %.2f, max %.2f) | "
              "map median %.2f mm, %.1f %% < 1 cm | %.1f ms/frame, global BA %.2f s | %s\n",
              c.scene.c_str(), c.sensor == Sensor::stereo ? "stereo" : "rgbd", m.frames_ok, m.frames, m.frames_lost,
              m.keyframes, m.points, 1e3 * m.ate_rmse_m, 1e3 * m.ate_aligned_rmse_m, 1e3 * m.max_position_error_m,
              1e3 * m.median_map_error_m, 100.0 * m.fraction_within_1cm, 1e3 * m.seconds_per_frame, finish_s,
              summary.message.c_str());
  return m;
}

// The issue's floors for a scan: every frame tracked, ATE RMSE ≤ 5 mm with no alignment (the
// map starts at the first true pose), map median ≤ 3 mm from the mesh and ≥ 90 % within 1 cm.
void expect_issue_floors(const testing::ScanMetrics& m) {
  EXPECT_EQ(m.frames_ok, m.frames);
  EXPECT_LE(m.ate_rmse_m, 0.005);
  EXPECT_LE(m.median_map_error_m, 0.003);
  EXPECT_GE(m.fraction_within_1cm, 0.90);
}

TEST(FeatureMapper, BoardStereoScan) {
  const testing::ScanMetrics m =
      run_scan({"board", {1.5, 0.0, 0.353553}, {-0.7071068, 0.0, 0.7071068}, Sensor::stereo});
  expect_issue_floors(m);
}


TEST(FeatureMapper, HalfCylinderStereoScan) {
  // Centred on the crest, at target (0, 0, 0.3): world (1.5, 0, 1.5), facing −x.
  const testing::ScanMetrics m = run_scan({"half_cylinder", {1.5, 0.0, 1.5}, {-1.0, 0.0, 0.0}, Sensor::stereo});
  expect_issue_floors(m);
}

TEST(FeatureMapper, FreeformRgbdScan) {
  const testing::ScanMetrics m = run_scan({"freeform", {1.6, 0.0, 1.5}, {-1.0, 0.0, 0.0}, Sensor::rgbd});
  expect_issue_floors(m);
}

// The other bundled targets, each scanned from 1 m off its nearest surface.
TEST(FeatureMapper, PipeStereoScan) {
  // Pipe r 0.15 m, axis along world y at (1.65, 0, 1.5): the scan faces its near side.
  const testing::ScanMetrics m = run_scan({"pipe", {1.5, 0.0, 1.5}, {-1.0, 0.0, 0.0}, Sensor::stereo});
  expect_issue_floors(m);
}

TEST(FeatureMapper, DomeStereoScan) {
  // Apex at (1.5, 0, 1.5), facing −x.
  const testing::ScanMetrics m = run_scan({"dome", {1.5, 0.0, 1.5}, {-1.0, 0.0, 0.0}, Sensor::stereo});
  expect_issue_floors(m);
}

TEST(FeatureMapper, BladeRgbdScan) {
  // Blade section, span vertical, chord along world y, 11 cm thick around x = 1.55.
  const testing::ScanMetrics m = run_scan({"blade", {1.5, 0.15, 1.5}, {-1.0, 0.0, 0.0}, Sensor::rgbd});
  expect_issue_floors(m);
}

// The keyframe policy's property: a keyframe when the view has changed, not per frame. A fast,
// noisy RGB-D arc (2° a frame at 0.7 m, grey-level noise σ 4), where the rule of before (every
// inlier against every point of the reference keyframe, and an RGB-D keyframe makes a point of
// nearly every feature) inserted a keyframe on every other frame (`vbic map` on the same arc from
// render_scan: 22 of 40; 11 now). At most one keyframe in three frames, and the issue's floors.
TEST(FeatureMapper, FastNoisyRgbdScanAddsKeyframesOnlyWhenTheViewChanges) {
  ScanCase c{"freeform", {1.6, 0.0, 1.5}, {-1.0, 0.0, 0.0}, Sensor::rgbd};
  c.distance_m = 0.7;
  c.sweep_deg = 80.0;
  c.image_noise = 4.0;
  const testing::ScanMetrics m = run_scan(c);
  EXPECT_LE(3 * m.keyframes, m.frames);
  EXPECT_GE(m.keyframes, 4);
  expect_issue_floors(m);
}

TEST(FeatureMapper, FeaturelessBoardFailsCleanly) {
  MapperSummary summary;
  std::vector<TrackResult> results;
  const testing::ScanMetrics m = run_scan(
      {"board_featureless", {1.5, 0.0, 0.353553}, {-0.7071068, 0.0, 0.7071068}, Sensor::stereo, 20}, &summary,
      &results);
  // Either it never starts, or it loses track: never a confident wrong pose.
  int not_ok = 0;
  for (const TrackResult& r : results) not_ok += r.status != TrackingStatus::ok ? 1 : 0;
  EXPECT_GT(not_ok, 0);
  if (m.frames_ok > 0) {
    EXPECT_LE(m.max_position_error_m, 0.05);
  }
  for (const TrackResult& r : results) {
    if (r.status != TrackingStatus::ok) {
      EXPECT_FALSE(r.message.empty());
    }
  }
}


// Local BA in the background (the default) is written into the map at fixed frames, so the
// output does not depend on thread timing; with a delay of one frame it is the synchronous map.
TEST(FeatureMapper, BackgroundLocalBaIsDeterministicAndMatchesSynchronous) {
  testing::SceneData scene = testing::load_scene("half_cylinder");
  render::CameraRigParams rig_params;
  rig_params.baseline_m = 0.05;
  render::CameraRig rig(*scene.renderer, rig_params);
  const StereoCalibration calib{rig_params.intrinsics, rig_params.baseline_m};
  std::vector<Frame> frames;
  const auto poses = testing::arc_poses({1.5, 0.0, 1.5}, {-1.0, 0.0, 0.0}, 1.0, 25.0, 20);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const render::StereoFrame images = rig.render_stereo(poses[i]);
    frames.push_back(make_stereo_frame(images.left, images.right, calib, {}, 0.1 * static_cast<double>(i)));
  }
  const auto run = [&](int delay) {
    MapperParams params;
    params.local_ba_delay_frames = delay;
    FeatureMapper mapper(calib, params);
    for (const Frame& f : frames) (void)mapper.track(f);
    (void)mapper.finish();
    return std::make_pair(mapper.trajectory(), mapper.map_points());
  };
  const auto sync = run(0), background = run(1), again = run(1), later = run(3);
  const auto same = [](const auto& a, const auto& b) {
    if (a.first.size() != b.first.size() || a.second.size() != b.second.size()) return false;
    for (std::size_t i = 0; i < a.first.size(); ++i) {
      if (a.first[i].status != b.first[i].status || !a.first[i].X_MC.matrix().isApprox(b.first[i].X_MC.matrix(), 0.0)) {
        return false;
      }
    }
    for (std::size_t i = 0; i < a.second.size(); ++i) {
      if (a.second[i].p_M != b.second[i].p_M || a.second[i].observations != b.second[i].observations) return false;
    }
    return true;
  };
  EXPECT_TRUE(same(background, again));
  EXPECT_TRUE(same(background, sync));
  EXPECT_EQ(later.first.size(), sync.first.size());  // a longer delay: another map, as good
  for (const TrajectoryPose& p : later.first) EXPECT_EQ(p.status, TrackingStatus::ok);
}


TEST(FeatureMapper, SyntheticTrackThenLostThenRecovered) {
  const SyntheticWorld world(3);
  FeatureMapper mapper(world.calib);
  std::vector<geometry::Posed> truth;
  for (int i = 0; i < 12; ++i) truth.push_back(geometry::make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.01 * i, 0, 0)));
  for (int i = 0; i < 6; ++i) {
    const TrackResult r = mapper.track(world.frame(truth[static_cast<std::size_t>(i)], 0.1 * i));
    ASSERT_EQ(r.status, TrackingStatus::ok) << r.message;
    EXPECT_LT((r.X_MC.translation() - truth[static_cast<std::size_t>(i)].translation()).norm(), 1e-6);
  }
  // The camera is covered: no features at all, then features that match nothing.
  Frame empty;
  empty.timestamp_s = 0.6;
  const TrackResult lost = mapper.track(empty);
  EXPECT_EQ(lost.status, TrackingStatus::lost);
  EXPECT_NE(lost.message.find("lost"), std::string::npos);
  Frame garbage = world.frame(truth[7], 0.7);
  for (auto& f : garbage.features) f.descriptor.fill(0xAA);
  EXPECT_EQ(mapper.track(garbage).status, TrackingStatus::lost);
  // Back in view: found again around the last good pose.
  const TrackResult back = mapper.track(world.frame(truth[8], 0.8));
  EXPECT_EQ(back.status, TrackingStatus::ok) << back.message;
  EXPECT_LT((back.X_MC.translation() - truth[8].translation()).norm(), 1e-4);
  const MapperSummary summary = mapper.finish();
  EXPECT_TRUE(summary.ok) << summary.message;
  EXPECT_EQ(summary.frames_lost, 2);
  const auto trajectory = mapper.trajectory();
  ASSERT_EQ(trajectory.size(), 9u);
  EXPECT_EQ(trajectory[6].status, TrackingStatus::lost);
}

// A camera flying the same 1.6 m line in front of the points three times: keyframes where the
// view has changed on every pass, those of the second and third passes seeing what the first
// pass's keyframes see. ORB-SLAM2's rule culls them as redundant; the frames that referred to a
// culled keyframe keep their poses. (A camera creeping in front of the same points adds no
// keyframes at all: `StationaryCameraAddsNoKeyframes`.)
TEST(FeatureMapper, CullsRedundantKeyframes) {
  const SyntheticWorld world(5);
  std::vector<geometry::Posed> truth;
  for (int pass = 0; pass < 3; ++pass) {
    for (int i = 0; i < 80; ++i) {
      const double s = i < 40 ? i / 40.0 : (80 - i) / 40.0;  // out and back
      truth.push_back(geometry::make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1.6 * s - 0.8, 0.0005 * pass, 0)));
    }
  }
  const auto run = [&](bool culling, MapperSummary& summary, double& max_error_m) {
    MapperParams params;
    params.keyframe_culling = culling;
    FeatureMapper mapper(world.calib, params);
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const TrackResult r = mapper.track(world.frame(truth[i], 0.1 * static_cast<double>(i)));
      EXPECT_EQ(r.status, TrackingStatus::ok) << r.message;
    }
    summary = mapper.finish();
    EXPECT_TRUE(summary.ok) << summary.message;
    max_error_m = 0.0;
    const std::vector<TrajectoryPose> trajectory = mapper.trajectory();
    EXPECT_EQ(trajectory.size(), truth.size());
    const geometry::Posed X_WM = truth.front();
    for (std::size_t i = 0; i < trajectory.size(); ++i) {
      EXPECT_EQ(trajectory[i].status, TrackingStatus::ok);
      const Eigen::Vector3d p_true = (X_WM.inverse() * truth[i]).translation();
      max_error_m = std::max(max_error_m, (trajectory[i].X_MC.translation() - p_true).norm());
    }
    EXPECT_EQ(static_cast<int>(mapper.keyframes().size()), summary.keyframes);
    for (const KeyframePose& kf : mapper.keyframes()) {
      const Eigen::Vector3d p_true = (X_WM.inverse() * truth[static_cast<std::size_t>(kf.frame_index)]).translation();
      EXPECT_LT((kf.X_MC.translation() - p_true).norm(), 1e-4);
    }
  };
  MapperSummary with, without;
  double error_with = 0.0, error_without = 0.0;
  run(true, with, error_with);
  run(false, without, error_without);
  std::printf("[ info     ] with culling %d keyframes kept, %d culled (max error %.2g m); without %d\n", with.keyframes,
              with.keyframes_culled, error_with, without.keyframes);
  EXPECT_EQ(without.keyframes_culled, 0);
  EXPECT_GT(without.keyframes, 6);
  EXPECT_GT(with.keyframes_culled, 0);
  EXPECT_LT(with.keyframes, without.keyframes);
  EXPECT_LT(error_with, 1e-4);
  EXPECT_LT(error_without, 1e-4);
}

// A camera that does not move (or creeps in front of the same points) adds no keyframe after
// the first: the view has not changed, however many frames pass.
TEST(FeatureMapper, StationaryCameraAddsNoKeyframes) {
  const SyntheticWorld world(5);
  FeatureMapper mapper(world.calib);
  int keyframes = 0;
  for (int i = 0; i < 80; ++i) {
    const geometry::Posed X_WC = geometry::make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.001 * i, 0.0005 * i, 0));
    const TrackResult r = mapper.track(world.frame(X_WC, 0.1 * i));
    ASSERT_EQ(r.status, TrackingStatus::ok) << r.message;
    keyframes += r.keyframe ? 1 : 0;
  }
  EXPECT_EQ(keyframes, 1);
}

TEST(FeatureMapper, RejectsBadParams) {
  const SyntheticWorld world(1);
  MapperParams p;
  p.min_inliers = 0;
  EXPECT_THROW(FeatureMapper(world.calib, p), std::invalid_argument);
  StereoCalibration c = world.calib;
  c.baseline_m = -1.0;
  EXPECT_THROW(FeatureMapper{c}, std::invalid_argument);
  FeatureMapper mapper(world.calib);
  EXPECT_EQ(mapper.track(Frame{}).status, TrackingStatus::not_initialized);
  EXPECT_FALSE(mapper.finish().ok);
}

// The mapper's boundary only: its parameters, and frames made by hand (the front ends make
// valid ones). The keyframe and mapping logic is exercised by the scans above.
TEST(FeatureMapper, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const StereoCalibration calib{geometry::PinholeIntrinsics::from_horizontal_fov(64, 48, 1.2), 0.05};
  const auto params_with = [&](auto change) {
    return [=] {
      MapperParams p;
      change(p);
      FeatureMapper m(calib, p);
    };
  };
  FeatureMapper mapper(calib);
  Frame bad_octave;
  bad_octave.level_scale = {1.0};
  bad_octave.features.resize(1);
  bad_octave.features[0].octave = 3;
  Frame nan_time;
  nan_time.timestamp_s = kNaN;
  vbic::testing::expect_all_rejected({
      {"calibration baseline NaN", [&] { FeatureMapper m(StereoCalibration{calib.intrinsics, kNaN}); }, "baseline_m"},
      {"search radius inf (cast to a grid cell)", params_with([&](auto& p) { p.search_radius_px = kInf; p.lost_search_radius_px = kInf; }), "search_radius_px"},
      {"search radius 1e300", params_with([&](auto& p) { p.lost_search_radius_px = kHuge; }), "lost_search_radius_px"},
      {"search radius NaN", params_with([&](auto& p) { p.search_radius_px = kNaN; }), "search_radius_px"},
      {"ratio NaN", params_with([&](auto& p) { p.ratio = kNaN; }), "ratio"},
      {"translation jump inf", params_with([&](auto& p) { p.max_translation_per_frame_m = kInf; }), "max_translation_per_frame_m"},
      {"rotation jump inf", params_with([&](auto& p) { p.max_rotation_per_frame_deg = kInf; }), "max_rotation_per_frame_deg"},
      {"PnP threshold inf", params_with([&](auto& p) { p.pnp_reprojection_px = kInf; }), "pnp_reprojection_px"},
      {"local window 0", params_with([](auto& p) { p.local_window = 0; }), "local_window"},
      {"BA threads 0", params_with([](auto& p) { p.ba.num_threads = 0; }), "num_threads"},
      {"BA huber NaN", params_with([&](auto& p) { p.ba.huber_mono = kNaN; }), "huber_mono"},
      {"track: octave beyond level_scale", [&] { (void)mapper.track(bad_octave); }, "octave 3"},
      {"track: timestamp NaN", [&] { (void)mapper.track(nan_time); }, "timestamp_s"},
  });
  // Nothing was tracked: the rejected frames left no record.
  EXPECT_TRUE(mapper.trajectory().empty());
  EXPECT_EQ(mapper.track(Frame{}).status, TrackingStatus::not_initialized);  // an empty frame is a frame
}

}  // namespace
}  // namespace vbic::perception
