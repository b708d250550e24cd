// MappingSession against the pipeline it packages (front end → FeatureMapper → keyframes' dense
// points → fused cloud, called by hand): the same results bit for bit, in the caller's thread
// and in the worker thread, whatever the order in which the caller takes them.
#include "vbic/perception/mapping_session.hpp"

#include "perception/scan_fixture.hpp"

#include <gtest/gtest.h>

#include <map>
#include <stdexcept>

namespace vbic::perception {
namespace {

struct BoardScan {
  testing::SceneData scene = testing::load_scene("board");
  geometry::Posed X_WT = io::load_scene_file("data/scenes/board.yaml").targets.at(0).X_WT;
  render::CameraRigParams rig_params;
  StereoCalibration calib{rig_params.intrinsics, rig_params.baseline_m};
  std::vector<CameraImages> stereo, rgbd;

  explicit BoardScan(int frames) {
    render::CameraRig rig(*scene.renderer, rig_params);
    const std::vector<geometry::Posed> poses = testing::arc_poses(X_WT.translation(), X_WT.linear().col(2), 1.0, 30.0, frames);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      render::StereoFrame pair = rig.render_stereo(poses[i]);
      stereo.push_back({pair.left, pair.right, {}, 0.1 * static_cast<double>(i)});
      render::RgbdFrame view = rig.render_rgbd(poses[i]);
      rgbd.push_back({view.colour, {}, view.depth, 0.1 * static_cast<double>(i)});
    }
  }
};

const BoardScan& board_scan() {
  static const BoardScan scan(14);
  return scan;
}

bool same_pose(const geometry::Posed& a, const geometry::Posed& b) { return a.matrix() == b.matrix(); }

// What the session must reproduce: the calls a caller made before it existed.
struct ByHand {
  std::vector<TrackResult> results;
  std::vector<TrajectoryPose> trajectory;
  std::vector<MappedPoint> points;
  geometry::PointCloud dense_M;
};

ByHand map_by_hand(const std::vector<CameraImages>& frames, const StereoCalibration& calib, CameraKind kind) {
  FeatureMapper mapper(calib);
  ByHand out;
  std::map<int, std::vector<Eigen::Vector3d>> dense_C;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const CameraImages& f = frames[i];
    const Frame frame = kind == CameraKind::stereo ? make_stereo_frame(f.colour, f.right, calib, {}, f.timestamp_s)
                                                   : make_rgbd_frame(f.colour, f.depth, calib, {}, f.timestamp_s);
    out.results.push_back(mapper.track(frame));
    if (out.results.back().keyframe) {
      dense_C[static_cast<int>(i)] =
          kind == CameraKind::stereo ? stereo_points_C(f.colour, f.right, calib) : depth_points_C(f.depth, calib);
    }
  }
  EXPECT_TRUE(mapper.finish().ok);
  out.trajectory = mapper.trajectory();
  out.points = mapper.map_points();
  DenseCloudBuilder builder;
  for (const KeyframePose& kf : mapper.keyframes()) builder.add(dense_C.at(kf.frame_index), kf.X_MC);
  out.dense_M = builder.build();
  return out;
}

void expect_same(const ByHand& expected, const std::vector<TrackResult>& results, MappingSession& session) {
  ASSERT_EQ(results.size(), expected.results.size());
  for (std::size_t i = 0; i < results.size(); ++i) {
    EXPECT_EQ(results[i].status, expected.results[i].status) << "frame " << i;
    EXPECT_EQ(results[i].keyframe, expected.results[i].keyframe) << "frame " << i;
    EXPECT_EQ(results[i].inliers, expected.results[i].inliers) << "frame " << i;
    EXPECT_TRUE(same_pose(results[i].X_MC, expected.results[i].X_MC)) << "frame " << i;
  }
  ASSERT_TRUE(session.finish().ok);
  const std::vector<TrajectoryPose> trajectory = session.trajectory();
  ASSERT_EQ(trajectory.size(), expected.trajectory.size());
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    EXPECT_TRUE(same_pose(trajectory[i].X_MC, expected.trajectory[i].X_MC)) << "frame " << i;
  }
  const std::vector<MappedPoint> points = session.map_points();
  ASSERT_EQ(points.size(), expected.points.size());
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(points[i].p_M, expected.points[i].p_M);
  const geometry::PointCloud dense = session.dense_cloud_M();
  ASSERT_EQ(dense.size(), expected.dense_M.size());
  ASSERT_GT(dense.size(), 1000u);
  for (std::size_t i = 0; i < dense.size(); ++i) EXPECT_EQ(dense.points[i], expected.dense_M.points[i]);
}

class MappingSessionOnBoard : public ::testing::TestWithParam<std::tuple<CameraKind, int>> {};

// In flight 0: all in add_frame(); 1 and 3: the worker, results taken one frame behind (as the
// mission does) or all at the end (the queue limit makes add_frame() wait).
TEST_P(MappingSessionOnBoard, GivesWhatTheCallsByHandGiveBitForBit) {
  const auto [kind, in_flight] = GetParam();
  const BoardScan& scan = board_scan();
  const std::vector<CameraImages>& frames = kind == CameraKind::stereo ? scan.stereo : scan.rgbd;
  const ByHand expected = map_by_hand(frames, scan.calib, kind);
  MappingSessionParams params;
  params.camera = kind;
  params.dense = true;
  params.max_frames_in_flight = in_flight;
  MappingSession session(scan.calib, params);
  std::vector<TrackResult> results;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(session.add_frame(frames[i]), static_cast<int>(i));
    if (in_flight != 3 && session.frames_added() - session.results_taken() > 1) results.push_back(session.take_result().track);
  }
  while (session.results_taken() < session.frames_added()) results.push_back(session.take_result().track);
  expect_same(expected, results, session);
  int keyframes = 0;
  for (const TrackResult& r : results) keyframes += r.keyframe ? 1 : 0;
  EXPECT_GE(keyframes, 2);
}

INSTANTIATE_TEST_SUITE_P(Modes, MappingSessionOnBoard,
                         ::testing::Combine(::testing::Values(CameraKind::stereo, CameraKind::rgbd),
                                            ::testing::Values(0, 1, 3)));

TEST(MappingSession, ReadingTheMapWhileFramesAreInFlightIsAnError) {
  const BoardScan& scan = board_scan();
  MappingSessionParams params;
  MappingSession session(scan.calib, params);
  EXPECT_THROW((void)session.take_result(), std::logic_error);  // nothing added
  (void)session.add_frame(scan.stereo[0]);
  EXPECT_THROW((void)session.finish(), std::logic_error);
  EXPECT_THROW((void)session.trajectory(), std::logic_error);
  EXPECT_THROW((void)session.dense_cloud_M(), std::logic_error);
  EXPECT_EQ(session.take_result().track.status, TrackingStatus::ok);  // the first frame starts the map
  EXPECT_THROW((void)session.take_result(), std::logic_error);
  EXPECT_EQ(session.trajectory().size(), 1u);
  EXPECT_TRUE(session.dense_cloud_M().empty());  // params.dense is off
}

TEST(MappingSession, RejectsBadImagesAtOnceAndReportsFrameErrorsInOrder) {
  const BoardScan& scan = board_scan();
  MappingSessionParams params;
  params.camera = CameraKind::rgbd;
  MappingSession session(scan.calib, params);
  CameraImages no_depth = scan.rgbd[0];
  no_depth.depth = {};
  EXPECT_THROW((void)session.add_frame(no_depth), std::invalid_argument);
  CameraImages small = scan.rgbd[0];
  small.colour = io::RgbImage{320, 240, std::vector<std::uint8_t>(320 * 240 * 3, 128)};
  EXPECT_THROW((void)session.add_frame(small), std::invalid_argument);
  EXPECT_EQ(session.frames_added(), 0);
  // Depth in millimetres: make_rgbd_frame refuses it, in the worker; the error comes back with
  // that frame's result, and the frames after it are tracked.
  CameraImages millimetres = scan.rgbd[0];
  for (float& z : millimetres.depth.depth_m) z *= 1000.0f;
  (void)session.add_frame(millimetres);
  (void)session.add_frame(scan.rgbd[0]);
  EXPECT_THROW((void)session.take_result(), std::invalid_argument);
  EXPECT_EQ(session.take_result().track.status, TrackingStatus::ok);
}

TEST(MappingSession, RejectsInvalidParamsAndCalibration) {
  const BoardScan& scan = board_scan();
  MappingSessionParams params;
  params.max_frames_in_flight = -1;
  EXPECT_THROW(MappingSession(scan.calib, params), std::invalid_argument);
  params.max_frames_in_flight = 65;
  EXPECT_THROW(MappingSession(scan.calib, params), std::invalid_argument);
  params = {};
  params.dense_cloud.voxel_m = std::nan("");
  EXPECT_THROW(MappingSession(scan.calib, params), std::invalid_argument);
  params = {};
  params.mapper.min_inliers = -3;
  EXPECT_THROW(MappingSession(scan.calib, params), std::invalid_argument);
  StereoCalibration no_baseline = scan.calib;
  no_baseline.baseline_m = 0.0;
  EXPECT_THROW(MappingSession(no_baseline, {}), std::invalid_argument);
}

}  // namespace
}  // namespace vbic::perception
