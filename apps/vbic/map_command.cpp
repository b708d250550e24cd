// vbic map: feature mapping of an image sequence on disk into a trajectory and a map cloud.
#include "map_command.hpp"

#include "commands.hpp"

#include "vbic/geometry/pinhole_camera.hpp"
#include "vbic/io/calibration.hpp"
#include "vbic/io/image.hpp"
#include "vbic/io/image_sequence.hpp"
#include "vbic/io/point_cloud_io.hpp"
#include "vbic/perception/dense_cloud.hpp"
#include "vbic/perception/mapping_session.hpp"
#include "vbic/perception/feature_mapper.hpp"
#include "vbic/perception/front_end.hpp"
#include "vbic/perception/image_rectifier.hpp"
#include "vbic/perception/image_sequence_mapping.hpp"
#include "vbic/perception/map_output.hpp"
#include "vbic/perception/stereo_calibration.hpp"
#include "vbic/version.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

namespace vbic::app {
namespace {

namespace fs = std::filesystem;

struct MapOptions {
  std::string dataset;
  std::string format;
  std::vector<std::string> calib;  // one or two files (ROS camera_info, EuRoC sensor.yaml: one per camera)
  std::string out;
  bool dense = false;
  int max_frames = 0;  // 0: all
  bool quiet = false;
  bool no_loop_closure = false;
  bool no_relocalisation = false;
};

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// The calibration files named by --calib (or the EuRoC folder itself), for messages.
std::string calibration_names(const io::RigCalibration& rig) {
  std::string names;
  for (const fs::path& f : rig.files) names += (names.empty() ? "" : ", ") + f.string();
  return names;
}

// The output folder, checked before a mapping that may take minutes: it, or the nearest of its
// parents that exists, must be a folder (the rest is made when the outputs are written).
void check_output_folder(const std::string& text) {
  std::error_code ec;
  for (fs::path p = fs::absolute(fs::path(text), ec); !p.empty(); p = p.parent_path()) {
    if (fs::exists(p, ec)) {
      if (!fs::is_directory(p, ec)) {
        throw std::invalid_argument("--out '" + text + "': '" + p.string() +
                                    "' exists and is not a folder; expected a folder (made if missing)");
      }
      return;
    }
    if (p == p.parent_path()) return;
  }
}

int run_map(const MapOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  check_output_folder(o.out);
  const io::SequenceFormat format = io::parse_sequence_format(o.format);
  if (o.calib.empty() && format != io::SequenceFormat::euroc) {
    throw std::invalid_argument(std::string("--calib is needed for a ") + io::to_string(format) +
                                " dataset (only a EuRoC folder carries its own calibration)");
  }
  if (o.calib.size() > 2) throw std::invalid_argument("--calib: expected one or two files (one per camera), got " + std::to_string(o.calib.size()));
  // A EuRoC folder carries its calibration in its sensor.yaml files.
  std::vector<fs::path> calib_paths(o.calib.begin(), o.calib.end());
  if (calib_paths.empty()) calib_paths.push_back(o.dataset);
  const io::RigCalibration rig = io::read_calibration(calib_paths);
  const io::ImageSequence seq = io::read_image_sequence(o.dataset, format);
  const std::string calib_name = calibration_names(rig);
  if (seq.stereo && !rig.right) {
    throw std::invalid_argument("calibration '" + calib_name + "': a stereo dataset needs 'baseline' (metres, > 0) or a second camera");
  }
  const perception::ImageRectifier rectifier(rig, seq.stereo ? perception::CameraKind::stereo : perception::CameraKind::rgbd);
  const perception::StereoCalibration calib = perception::sequence_calibration(rectifier, seq.stereo, calib_name);
  const double depth_scale = rig.depth_scale.value_or(io::default_depth_scale(format));
  const int n = o.max_frames > 0 ? std::min<int>(o.max_frames, static_cast<int>(seq.frames.size()))
                                 : static_cast<int>(seq.frames.size());
  if (!o.quiet) {
    std::fprintf(stderr, "vbic map: %s %s, %d frame(s)%s, %dx%d, fx %.1f, baseline %.4f m%s\n", io::to_string(format),
                 seq.stereo ? "stereo" : "RGB-D", n,
                 seq.unmatched > 0 ? (" (" + std::to_string(seq.unmatched) + " without a partner image dropped)").c_str()
                                   : "",
                 calib.intrinsics.width, calib.intrinsics.height, calib.intrinsics.fx, calib.baseline_m,
                 seq.stereo ? "" : (" (virtual), depth_scale " + number(depth_scale)).c_str());
    std::fprintf(stderr, "vbic map: calibration %s (%s): %s\n", rig.format.c_str(), calib_name.c_str(),
                 rectifier.description().c_str());
  }

  perception::MappingSessionParams session_params;
  session_params.camera = seq.stereo ? perception::CameraKind::stereo : perception::CameraKind::rgbd;
  session_params.mapper.loop_closure = !o.no_loop_closure;
  session_params.mapper.relocalisation = !o.no_relocalisation;
  session_params.dense = o.dense;  // each keyframe's dense points, computed when it is made
  // Frames are tracked in the session's worker thread while the next images are read.
  perception::MappingSession session(calib, session_params);
  double total_ms = 0.0, track_ms = 0.0, window_ms = 0.0;
  // Per stage (ms, summed over frames): image reading, front end, tracking, keyframe insertion,
  // waiting for the background local BA, and that BA's own solve time in its thread.
  double load_ms = 0.0, front_ms = 0.0, tracking_ms = 0.0, mapping_ms = 0.0, wait_ms = 0.0, local_ba_ms = 0.0;
  double dense_ms = 0.0, max_frame_ms = 0.0;
  // Loop detection at keyframes (place recognition included), relocalisation of failed frames.
  double loop_ms = 0.0, max_loop_ms = 0.0, reloc_ms = 0.0, max_reloc_ms = 0.0;
  int keyframes_seen = 0, reloc_tries = 0;
  // Frames are read one ahead of the session's work on them (perception::feed_sequence).
  const auto on_frame = [&](const perception::SequenceFrameReport& report) {
    const int i = report.index;
    const perception::SessionFrameResult& result = report.result;
    load_ms += report.read_ms;
    total_ms += report.read_ms;
    const perception::TrackResult& r = result.track;
    // The worker's time on this frame: front end, tracking, keyframe insertion (with its waits).
    const double path_ms = result.front_end_ms + r.tracking_ms + r.mapping_ms + r.ba_wait_ms;
    const double ms = path_ms + result.dense_ms;
    total_ms += ms;
    track_ms += path_ms;
    max_frame_ms = std::max(max_frame_ms, path_ms);
    front_ms += result.front_end_ms;
    dense_ms += result.dense_ms;
    tracking_ms += r.tracking_ms;
    mapping_ms += r.mapping_ms;
    wait_ms += r.ba_wait_ms;
    local_ba_ms += r.background_ba_ms;
    if (r.keyframe) {
      ++keyframes_seen;
      loop_ms += r.loop_ms;
      max_loop_ms = std::max(max_loop_ms, r.loop_ms);
    }
    if (r.relocalisation_ms > 0.0) {
      ++reloc_tries;
      reloc_ms += r.relocalisation_ms;
      max_reloc_ms = std::max(max_reloc_ms, r.relocalisation_ms);
    }
    window_ms += ms;
    if (!o.quiet && r.relocalised) {
      std::fprintf(stderr, "vbic map: frame %d relocalised, %d inliers (%.1f ms)\n", i + 1, r.inliers, r.relocalisation_ms);
    }
    if (!o.quiet && r.loop_closed) std::fprintf(stderr, "vbic map: frame %d closed a loop (%.1f ms)\n", i + 1, r.loop_ms);
    if (!o.quiet && ((i + 1) % 10 == 0 || i + 1 == n)) {
      const int in_window = (i % 10) + 1;
      std::fprintf(stderr, "vbic map: frame %d/%d %s, %d inliers, %.1f ms/frame\n", i + 1, n,
                   perception::to_string(r.status), r.inliers, window_ms / in_window);
      window_ms = 0.0;
    }
  };
  (void)perception::feed_sequence(session, seq, calib, depth_scale, n, on_frame, &rectifier);

  const auto t_ba = std::chrono::steady_clock::now();
  const perception::MapperSummary summary = session.finish();
  const auto t_done_ba = std::chrono::steady_clock::now();
  const double ba_ms = std::chrono::duration<double, std::milli>(t_done_ba - t_ba).count();
  if (!o.quiet || !summary.ok) {
    std::fprintf(stderr, "vbic map: %s: %s | %.1f ms/frame (%.1f front end + tracking, max %.0f), global BA %.0f ms\n",
                 summary.ok ? "done" : "mapping failed", summary.message.c_str(), total_ms / n, track_ms / n,
                 max_frame_ms, ba_ms);
  }
  if (!o.quiet) {
    std::fprintf(stderr,
                 "vbic map: per frame: read %.1f, front end %.1f, tracking %.1f, keyframe insertion %.1f, "
                 "local BA wait %.1f, dense points %.1f ms; local BA in the background %.1f ms/frame (reading "
                 "overlaps the rest)\n",
                 load_ms / n, front_ms / n, tracking_ms / n, mapping_ms / n, wait_ms / n, dense_ms / n, local_ba_ms / n);
    std::fprintf(stderr,
                 "vbic map: loop detection %.1f ms per keyframe (max %.1f, in keyframe insertion); relocalisation "
                 "tried on %d frame(s), %.1f ms each (max %.1f, in tracking)\n",
                 keyframes_seen > 0 ? loop_ms / keyframes_seen : 0.0, max_loop_ms, reloc_tries,
                 reloc_tries > 0 ? reloc_ms / reloc_tries : 0.0, max_reloc_ms);
  }
  if (!summary.ok || summary.frames_ok == 0) return kExitMappingFailed;

  const fs::path out(o.out);
  fs::create_directories(out);
  // The mapper saw the rectified left camera Q; the outputs are of the raw left camera L, the one
  // the calibration (and a ground truth) describes: the same centres, turned by R_LQ.
  std::vector<perception::TrajectoryPose> trajectory = session.trajectory();
  for (perception::TrajectoryPose& p : trajectory) p.X_MC = rectifier.to_left_camera(p.X_MC);
  perception::write_tum_trajectory(out / "trajectory.txt", trajectory);
  std::vector<perception::KeyframePose> keyframes = session.keyframes();
  for (perception::KeyframePose& k : keyframes) k.X_MC = rectifier.to_left_camera(k.X_MC);
  perception::write_tum_keyframes(out / "keyframes.txt", keyframes);
  std::vector<perception::MappedPoint> points = session.map_points();
  for (perception::MappedPoint& p : points) {
    p.p_M = rectifier.to_left_camera(p.p_M);
    p.view_direction_M = rectifier.to_left_camera(p.view_direction_M);
  }
  perception::write_map_ply(out / "map.ply", points);
  if (points.empty()) {
    // Not a failure (the poses are good), but the planner will have nothing to project onto.
    std::fprintf(stderr, "vbic map: warning: map.ply is empty (no point seen in %d keyframes: too short a scan?)\n",
                 session_params.mapper.min_output_observations);
  }

  std::size_t dense_points = 0;
  if (o.dense) {
    geometry::PointCloud cloud = session.dense_cloud_M();
    for (Eigen::Vector3d& p : cloud.points) p = rectifier.to_left_camera(p);
    dense_points = cloud.size();
    if (cloud.empty()) {
      std::fprintf(stderr, "vbic map: warning: the dense cloud is empty (no view agreed on any surface)\n");
    } else {
      io::write_point_cloud_ply(out / "dense.ply", cloud);
    }
  }
  if (!o.quiet) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    std::fprintf(stderr, "vbic map %s: wrote %s: %d of %d frames tracked, %zu keyframes, %zu map points%s | %.1f s\n",
                 kVersion, out.string().c_str(), summary.frames_ok, summary.frames, keyframes.size(), points.size(),
                 o.dense ? (", " + std::to_string(dense_points) + " dense points").c_str() : "", s);
  }
  return 0;
}

}  // namespace

std::function<int()> add_map_command(CLI::App& app) {
  auto o = std::make_shared<MapOptions>();
  CLI::App* cmd = app.add_subcommand("map", "Map an image sequence: camera trajectory and map point cloud");
  cmd->add_option("--dataset", o->dataset, "Dataset folder")->required();
  cmd->add_option("--format", o->format, "Layout: tum-rgbd (rgb.txt, depth.txt), euroc (mav0/cam0, cam1 or depth0; raw or rectified), "
                                         "vbic (colour/, right/ or depth/, poses.txt)")
      ->required()
      ->check(CLI::IsMember({"tum-rgbd", "euroc", "vbic"}));
  cmd->add_option("--calib", o->calib,
                  "Calibration file, detected by content: vbic's YAML (fx, fy, cx, cy, width, height, baseline, "
                  "depth_scale), an ORB-SLAM2/3 settings file, a Kalibr camchain.yaml, ROS camera_info or EuRoC "
                  "sensor.yaml (give --calib twice, left then right, for a pair); distorted and unrectified "
                  "images are undistorted and rectified. euroc without it: the dataset's own mav0/*/sensor.yaml");
  cmd->add_option("--out", o->out, "Output folder: trajectory.txt, keyframes.txt (TUM), map.ply [, dense.ply]")
      ->required();
  cmd->add_flag("--dense", o->dense, "Also a dense cloud from the keyframes' images (dense.ply)");
  cmd->add_option("--max-frames", o->max_frames, "Map only the first N frames")->check(kPositive);
  cmd->add_flag("--quiet", o->quiet, "No progress lines (errors and a failure are still reported)");
  cmd->add_flag("--no-loop-closure", o->no_loop_closure, "Do not detect or close loops (for comparison)");
  cmd->add_flag("--no-relocalisation", o->no_relocalisation,
                "After a loss, only retry around the last good pose (no place recognition)");
  return [o] { return run_map(*o); };
}

}  // namespace vbic::app
