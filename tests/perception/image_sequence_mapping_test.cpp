// feed_sequence against a session fed by hand with the same images: a rendered scan written as
// a vbic frame folder (PNG is lossless) gives the same results bit for bit, in frame order; the
// first frame is checked against the calibration; sequence_calibration's baselines and messages.
#include "vbic/perception/image_sequence_mapping.hpp"

#include "perception/scan_fixture.hpp"
#include "support/expect_rejects.hpp"

#include "vbic/io/frame_folder.hpp"
#include "vbic/io/image.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

namespace vbic::perception {
namespace {

namespace fs = std::filesystem;

// A stereo and an RGB-D scan of the board, in memory and as two frame folders on disk.
struct BoardFolders {
  render::CameraRigParams rig_params;
  StereoCalibration calib{rig_params.intrinsics, rig_params.baseline_m};
  std::vector<CameraImages> stereo;
  fs::path dir = fs::temp_directory_path() / ("vbic_perception_sequence_" + std::to_string(::getpid()));

  BoardFolders() {
    testing::SceneData scene = testing::load_scene("board");
    const geometry::Posed X_WT = io::load_scene_file("data/scenes/board.yaml").targets.at(0).X_WT;
    render::CameraRig rig(*scene.renderer, rig_params);
    const std::vector<geometry::Posed> poses = testing::arc_poses(X_WT.translation(), X_WT.linear().col(2), 1.0, 20.0, 8);
    std::vector<double> t;
    fs::remove_all(dir);
    for (const char* sub : {"stereo/colour", "stereo/right", "rgbd/colour", "rgbd/depth"}) fs::create_directories(dir / sub);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      t.push_back(0.1 * static_cast<double>(i));
      const std::string name = io::frame_file_name(static_cast<int>(i));
      render::StereoFrame pair = rig.render_stereo(poses[i], false);
      io::write_rgb_png(dir / "stereo/colour" / name, pair.left);
      io::write_rgb_png(dir / "stereo/right" / name, pair.right);
      stereo.push_back({pair.left, pair.right, {}, t.back()});
      const render::RgbdFrame view = rig.render_rgbd(poses[i]);
      io::write_rgb_png(dir / "rgbd/colour" / name, view.colour);
      io::write_depth_png(dir / "rgbd/depth" / name, view.depth, 1000.0);
    }
    io::write_tum_poses(dir / "stereo/poses.txt", t, poses);
    io::write_tum_poses(dir / "rgbd/poses.txt", t, poses);
  }
  ~BoardFolders() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

const BoardFolders& folders() {
  static const BoardFolders f;
  return f;
}

TEST(FeedSequence, GivesWhatASessionFedByHandGivesInFrameOrder) {
  const BoardFolders& f = folders();
  const io::ImageSequence seq = io::read_vbic_sequence(f.dir / "stereo");
  ASSERT_TRUE(seq.stereo);
  ASSERT_EQ(seq.frames.size(), f.stereo.size());

  MappingSession by_hand(f.calib, {});
  std::vector<TrackResult> expected;
  for (const CameraImages& images : f.stereo) {
    (void)by_hand.add_frame(images);
    expected.push_back(by_hand.take_result().track);
  }
  MappingSession session(f.calib, {});
  std::vector<SequenceFrameReport> reports;
  EXPECT_EQ(feed_sequence(session, seq, f.calib, 1000.0, 0, [&](const SequenceFrameReport& r) { reports.push_back(r); }),
            static_cast<int>(f.stereo.size()));
  ASSERT_EQ(reports.size(), expected.size());
  for (std::size_t i = 0; i < reports.size(); ++i) {
    EXPECT_EQ(reports[i].index, static_cast<int>(i));
    EXPECT_EQ(reports[i].frame, &seq.frames[i]);
    EXPECT_GE(reports[i].read_ms, 0.0);
    EXPECT_EQ(reports[i].result.track.status, expected[i].status) << "frame " << i;
    EXPECT_EQ(reports[i].result.track.keyframe, expected[i].keyframe) << "frame " << i;
    EXPECT_EQ(reports[i].result.track.X_MC.matrix(), expected[i].X_MC.matrix()) << "frame " << i;
  }
  EXPECT_EQ(expected.back().status, TrackingStatus::ok);
  ASSERT_TRUE(session.finish().ok);
  ASSERT_TRUE(by_hand.finish().ok);
  EXPECT_EQ(session.map_points().size(), by_hand.map_points().size());
}

TEST(FeedSequence, FeedsTheFirstMaxFramesAndChecksTheFirstFrame) {
  const BoardFolders& f = folders();
  const io::ImageSequence rgbd = io::read_vbic_sequence(f.dir / "rgbd");
  ASSERT_FALSE(rgbd.stereo);
  MappingSessionParams params;
  params.camera = CameraKind::rgbd;
  MappingSession three(f.calib, params);
  int calls = 0;
  EXPECT_EQ(feed_sequence(three, rgbd, f.calib, 1000.0, 3, [&](const SequenceFrameReport&) { ++calls; }), 3);
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(three.frames_added(), 3);

  StereoCalibration other = f.calib;
  other.intrinsics.width = 320;
  const io::ImageSequence stereo = io::read_vbic_sequence(f.dir / "stereo");
  const auto fresh = [&](CameraKind kind) {
    MappingSessionParams p;
    p.camera = kind;
    return std::make_unique<MappingSession>(f.calib, p);
  };
  vbic::testing::expect_all_rejected({
      {"image size", [&] { (void)feed_sequence(*fresh(CameraKind::stereo), stereo, other, 1000.0, 0); }, "000000.png' is 640x480 but the calibration says 320x480"},
      {"depth in millimetres read as metres", [&] { (void)feed_sequence(*fresh(CameraKind::rgbd), rgbd, f.calib, 1.0, 0); }, "read with depth_scale 1 per metre"},
      {"max_frames < 0", [&] { (void)feed_sequence(*fresh(CameraKind::stereo), stereo, f.calib, 1000.0, -1); }, "max_frames"},
      {"a session used before", [&] { (void)feed_sequence(three, rgbd, f.calib, 1000.0, 0); }, "expected a new session"},
  });
}

TEST(SequenceCalibration, BaselinesAndRejectsInvalidCalibrations) {
  io::CameraCalibration c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 500.0;
  c.cx = 319.5;
  c.cy = 239.5;
  const StereoCalibration rgbd = sequence_calibration(c, false, "camera.yaml");
  EXPECT_EQ(rgbd.baseline_m, kRgbdVirtualBaselinePx / 500.0);
  EXPECT_EQ(rgbd.intrinsics.cx, 319.5);
  c.baseline_m = 0.061;
  EXPECT_EQ(sequence_calibration(c, true, "camera.yaml").baseline_m, 0.061);
  EXPECT_EQ(sequence_calibration(c, false, "camera.yaml").baseline_m, 0.061);

  io::CameraCalibration no_baseline = c, mm = c, bad_fx = c;
  no_baseline.baseline_m.reset();
  mm.baseline_m = 61.0;
  bad_fx.fx = vbic::testing::kNaN;
  vbic::testing::expect_all_rejected({
      {"stereo without a baseline", [&] { (void)sequence_calibration(no_baseline, true, "cam.yaml"); }, "calibration 'cam.yaml': a stereo dataset needs 'baseline'"},
      {"baseline in millimetres", [&] { (void)sequence_calibration(mm, true, "cam.yaml"); }, "calibration 'cam.yaml': "},
      {"non-finite fx", [&] { (void)sequence_calibration(bad_fx, false, "cam.yaml"); }, "calibration 'cam.yaml': "},
  });
}

}  // namespace
}  // namespace vbic::perception
