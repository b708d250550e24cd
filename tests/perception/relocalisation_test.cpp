// Relocalisation after a real loss and loop closure (feature_mapper.hpp), against ground truth:
// rendered scans of the bundled targets, and a synthetic world for the fast cases.
#include "vbic/perception/feature_mapper.hpp"

#include "perception/scan_fixture.hpp"
#include "vbic/perception/front_end.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <random>

namespace vbic::perception {
namespace {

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

// A synthetic world: points with random descriptors, projected exactly; no images needed.
struct SyntheticWorld {
  StereoCalibration calib{geometry::PinholeIntrinsics::from_horizontal_fov(640, 480, 1.2), 0.05};
  std::vector<Eigen::Vector3d> points;
  std::vector<Descriptor> descriptors;
  explicit SyntheticWorld(std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-0.6, 0.6);
    std::uniform_int_distribution<int> byte(0, 255);
    for (int i = 0; i < 600; ++i) {
      points.emplace_back(u(rng), 0.75 * u(rng), 1.2 + 0.1 * u(rng));
      Descriptor d;
      for (auto& x : d) x = static_cast<std::uint8_t>(byte(rng));
      descriptors.push_back(d);
    }
  }
  Frame frame(const geometry::Posed& X_WC, double t) const {
    Frame f;
    f.timestamp_s = t;
    f.level_scale = {1.0};
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d p_C = X_WC.inverse() * points[i];
      const Eigen::Vector2d uv = calib.intrinsics.project(p_C);
      if (p_C.z() < 0.1 || !calib.intrinsics.contains(uv.x(), uv.y())) continue;
      Feature feature;
      feature.uv = uv;
      feature.descriptor = descriptors[i];
      feature.depth_m = p_C.z();
      feature.u_right = uv.x() - calib.bf() / p_C.z();
      f.features.push_back(feature);
    }
    return f;
  }
};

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

// A full orbit about the pipe's axis (world y through (1.65, 0, 1.5)), `radius_m` from it, the
// image's up along the axis, ending where it began (frame `frames` is frame 0 again).
// The first steps are shorter (1°, 2°, ... up to `step_deg`): the first frame is tracked
// against the first keyframe alone, without a motion model.
std::vector<Step> pipe_orbit(double step_deg, double radius_m) {
  std::vector<double> angles{0.0};
  for (int i = 1; angles.back() < 360.0; ++i) angles.push_back(std::min(360.0, angles.back() + std::min(step_deg, 1.0 * i)));
  std::vector<Step> steps;
  const Eigen::Vector3d axis_point(1.65, 0.0, 1.5);
  for (const double deg : angles) {
    const double a = std::numbers::pi + deg * std::numbers::pi / 180.0;
    const Eigen::Vector3d p_WC = axis_point + Eigen::Vector3d(radius_m * std::cos(a), 0.05 * std::sin(3.0 * a), radius_m * std::sin(a));
    steps.emplace_back(geometry::look_at_camera_pose(p_WC, Eigen::Vector3d(axis_point.x(), p_WC.y(), axis_point.z()),
                                                     Eigen::Vector3d::UnitY()));
  }
  return steps;
}

double ate(const std::vector<TrajectoryPose>& trajectory, const std::vector<Step>& steps, int* ok = nullptr) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (trajectory[i].status != TrackingStatus::ok) continue;
    const double e = position_error(trajectory, steps, i);
    sum += e * e;
    ++n;
  }
  if (ok) *ok = n;
  return n > 0 ? std::sqrt(sum / n) : std::numeric_limits<double>::quiet_NaN();
}

TEST(LoopClosure, PipeOrbitExperiment) {
  const std::vector<Step> steps = pipe_orbit(5.0, 0.6);
  const RenderedSequence sequence = render_sequence("pipe", steps);
  for (const bool loop : {false, true}) {
    MapperParams params;
    params.loop_closure = loop;
    const SequenceRun run = map_sequence(sequence, params);
    int ok = 0;
    const double e = ate(run.trajectory, steps, &ok);
    const double e_online = ate(run.online, steps);
    int closed = 0;
    for (std::size_t i = 0; i < run.results.size(); ++i) {
      if (run.results[i].loop_closed) {
        ++closed;
        std::printf("loop at frame %zu, %.1f ms\n", i, run.results[i].loop_ms);
      }
      if (run.results[i].keyframe) std::printf("%.0f/%.0f ", run.results[i].loop_ms, run.results[i].mapping_ms);
    }
    for (std::size_t i = 0; i < steps.size(); i += (i < 8 ? 1 : 8)) std::printf("%zu:%.1f/%.1f ", i, 1e3 * position_error(run.online, steps, i), 1e3 * position_error(run.trajectory, steps, i));
    std::printf("\n");
    std::printf("[ info     ] loop %d: ok %d/%zu, ATE %.2f mm (online %.2f), closures %d, last-frame error %.2f mm (online %.2f) | track %.0f ms (max %.0f), finish %.0f ms | %s\n", loop, ok,
                steps.size(), 1e3 * e, 1e3 * e_online, closed, 1e3 * position_error(run.trajectory, steps, steps.size() - 1),
                1e3 * position_error(run.online, steps, steps.size() - 1), run.total_track_ms, run.max_track_ms, run.finish_ms, run.summary.message.c_str());
  }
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
