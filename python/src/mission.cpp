// The Python module's long calls: mapping an image sequence on disk (what `vbic map` does,
// through perception::feed_sequence and MappingSession) and running a scenario in the simulator
// (what `vbic run` does, through scenario::run_mission). Both run without the GIL; a file whose
// content is wrong (a scenario, a calibration, a sequence list, an image) raises ValueError with
// the library's message.
#include "arrays.hpp"

#include "vbic/io/calibration.hpp"
#include "vbic/io/image_sequence.hpp"
#include "vbic/perception/image_rectifier.hpp"
#include "vbic/perception/image_sequence_mapping.hpp"
#include "vbic/perception/mapping_session.hpp"
#include "vbic/scenario/mission.hpp"
#include "vbic/scenario/scenario_file.hpp"

#include <pybind11/functional.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace vbic::python {
namespace {

namespace fs = std::filesystem;

struct MappedSequence {
  bool stereo = false;
  int unmatched = 0;
  perception::MapperSummary summary;
  std::vector<perception::TrajectoryPose> trajectory;
  std::vector<perception::KeyframePose> keyframes;
  std::vector<perception::MappedPoint> points;
  std::optional<geometry::PointCloud> dense;
};

MappedSequence map_sequence(const fs::path& dataset, io::SequenceFormat format, const std::optional<fs::path>& calib_path,
                            bool dense, int max_frames, bool loop_closure, bool relocalisation) {
  // Any calibration file vbic map reads (a EuRoC folder: its own sensor.yaml files); distorted,
  // unrectified images are undistorted and rectified before the front end, as vbic map does.
  const io::RigCalibration rig = bad_input_as_value_error(
      [&] { return io::read_calibration(std::vector<fs::path>{calib_path ? *calib_path : dataset}); });
  const io::ImageSequence seq = bad_input_as_value_error([&] { return io::read_image_sequence(dataset, format); });
  const perception::ImageRectifier rectifier = bad_input_as_value_error([&] {
    return perception::ImageRectifier(rig, seq.stereo ? perception::CameraKind::stereo : perception::CameraKind::rgbd);
  });
  const perception::StereoCalibration calib = bad_input_as_value_error([&] {
    return perception::sequence_calibration(rectifier, seq.stereo,
                                            calib_path ? calib_path->string() : (dataset / "mav0/*/sensor.yaml").string());
  });
  const double depth_scale = rig.depth_scale.value_or(io::default_depth_scale(format));

  perception::MappingSessionParams params;
  params.camera = seq.stereo ? perception::CameraKind::stereo : perception::CameraKind::rgbd;
  params.mapper.loop_closure = loop_closure;
  params.mapper.relocalisation = relocalisation;
  params.dense = dense;
  perception::MappingSession session(calib, params);
  (void)bad_input_as_value_error(
      [&] { return perception::feed_sequence(session, seq, calib, depth_scale, max_frames, {}, &rectifier); });

  MappedSequence out;
  out.stereo = seq.stereo;
  out.unmatched = seq.unmatched;
  out.summary = session.finish();
  // The mapper saw the rectified left camera; the outputs are of the raw one the calibration (and
  // a ground truth) describes, as vbic map writes them.
  out.trajectory = session.trajectory();
  for (perception::TrajectoryPose& p : out.trajectory) p.X_MC = rectifier.to_left_camera(p.X_MC);
  out.keyframes = session.keyframes();
  for (perception::KeyframePose& k : out.keyframes) k.X_MC = rectifier.to_left_camera(k.X_MC);
  out.points = session.map_points();
  for (perception::MappedPoint& p : out.points) {
    p.p_M = rectifier.to_left_camera(p.p_M);
    p.view_direction_M = rectifier.to_left_camera(p.view_direction_M);
  }
  if (dense) {
    out.dense = session.dense_cloud_M();
    for (Eigen::Vector3d& p : out.dense->points) p = rectifier.to_left_camera(p);
  }
  return out;
}

py::dict map_dataset(const fs::path& dataset, const std::string& format_name, const std::optional<fs::path>& calib,
                     bool dense, std::optional<int> max_frames, bool loop_closure, bool relocalisation) {
  existing_path(dataset, "map_dataset: dataset");
  if (calib) existing_path(*calib, "map_dataset: calib");
  const io::SequenceFormat format = io::parse_sequence_format(format_name);
  if (!calib && format != io::SequenceFormat::euroc) {
    throw py::value_error(std::string("map_dataset: calib is needed for a ") + io::to_string(format) +
                          " dataset (only a EuRoC folder carries its own calibration)");
  }
  if (max_frames && *max_frames <= 0) throw py::value_error("map_dataset: max_frames: expected a number > 0 or None");
  MappedSequence r;
  {
    py::gil_scoped_release release;
    r = map_sequence(dataset, format, calib, dense, max_frames.value_or(0), loop_closure, relocalisation);
  }
  const std::size_t n = r.trajectory.size();
  py::array_t<double> t(static_cast<py::ssize_t>(n));
  py::array_t<bool> tracked(static_cast<py::ssize_t>(n));
  py::list status;
  for (std::size_t i = 0; i < n; ++i) {
    t.mutable_data()[i] = r.trajectory[i].timestamp_s;
    tracked.mutable_data()[i] = r.trajectory[i].status == perception::TrackingStatus::ok;
    status.append(perception::to_string(r.trajectory[i].status));
  }
  py::dict d;
  d["ok"] = r.summary.ok;
  d["message"] = r.summary.message;
  py::dict summary;
  summary["frames"] = r.summary.frames;
  summary["frames_ok"] = r.summary.frames_ok;
  summary["frames_lost"] = r.summary.frames_lost;
  summary["frames_relocalised"] = r.summary.frames_relocalised;
  summary["keyframes"] = r.summary.keyframes;
  summary["keyframes_culled"] = r.summary.keyframes_culled;
  summary["points"] = r.summary.points;
  summary["loop_closures"] = r.summary.loop_closures;
  summary["unmatched_frames"] = r.unmatched;
  summary["stereo"] = r.stereo;
  d["summary"] = summary;
  d["timestamps"] = t;
  d["tracked"] = tracked;
  d["status"] = py::module_::import("numpy").attr("array")(status, py::arg("dtype") = "U15");
  d["poses"] = poses_array(r.trajectory, [](const perception::TrajectoryPose& p) {
    return p.status == perception::TrackingStatus::ok ? p.X_MC.matrix() : Eigen::Matrix4d::Constant(std::nan("")).eval();
  });
  py::array_t<double> kt(static_cast<py::ssize_t>(r.keyframes.size()));
  py::array_t<int> kf(static_cast<py::ssize_t>(r.keyframes.size()));
  for (std::size_t i = 0; i < r.keyframes.size(); ++i) {
    kt.mutable_data()[i] = r.keyframes[i].timestamp_s;
    kf.mutable_data()[i] = r.keyframes[i].frame_index;
  }
  d["keyframe_timestamps"] = kt;
  d["keyframe_frames"] = kf;
  d["keyframe_poses"] = poses_array(r.keyframes, [](const perception::KeyframePose& p) { return p.X_MC.matrix(); });
  std::vector<Eigen::Vector3d> p_M(r.points.size()), view_M(r.points.size());
  py::array_t<int> observations(static_cast<py::ssize_t>(r.points.size()));
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    p_M[i] = r.points[i].p_M;
    view_M[i] = r.points[i].view_direction_M;
    observations.mutable_data()[i] = r.points[i].observations;
  }
  d["points"] = to_array(p_M);
  d["observations"] = observations;
  d["view_directions"] = to_array(view_M);
  d["dense"] = r.dense ? py::object(to_array(r.dense->points)) : py::object(py::none());
  return d;
}

py::dict run_mission(const fs::path& path, const std::vector<std::string>& overrides, std::optional<long long> seed,
                     const fs::path& out, int dump_every, const std::optional<fs::path>& record,
                     const std::optional<std::function<void(const std::string&)>>& progress) {
  existing_path(path, "run_scenario: path");
  if (seed && *seed < 0) throw py::value_error("run_scenario: seed: expected a number >= 0, got " + std::to_string(*seed));
  scenario::ScenarioFile file = bad_input_as_value_error([&] { return scenario::load_scenario_file(path, overrides); });
  if (seed) file.seed = static_cast<std::uint64_t>(*seed);
  scenario::MissionOptions options;
  options.out_dir = out;
  options.dump_every = dump_every;
  if (record) options.record_dir = *record;
  // Every progress line is a chance to stop: Ctrl-C raises KeyboardInterrupt from here, and an
  // exception of the callback ends the run the same way.
  options.progress = [&progress](const std::string& line) {
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (progress && *progress) (*progress)(line);
  };
  scenario::MissionResult result;
  {
    py::gil_scoped_release release;
    result = scenario::run_mission(file, options);
  }
  py::dict d;
  d["status"] = result.status;
  d["message"] = result.message;
  return d;
}

}  // namespace

void bind_mission(py::module_& m) {
  m.def("map_dataset", &map_dataset, py::arg("dataset"), py::arg("format"), py::arg("calib") = py::none(), py::kw_only(),
        py::arg("dense") = false, py::arg("max_frames") = py::none(), py::arg("loop_closure") = true,
        py::arg("relocalisation") = true,
        "Maps an image sequence on disk as `vbic map` does: format 'tum-rgbd', 'euroc' or 'vbic' (a frame\n"
        "folder as `vbic render` and run_scenario(dump_every=N) write); calib a calibration file as\n"
        "`vbic map --calib` reads (vbic's YAML, ORB-SLAM settings, Kalibr camchain, EuRoC sensor.yaml; a\n"
        "EuRoC folder needs none): distorted, unrectified images are rectified first and the outputs are\n"
        "of the raw left camera. Returns a dict: ok,\n"
        "message, summary (counts), timestamps (N,), tracked (N,) bool, status (N strings), poses (N, 4, 4)\n"
        "X_MC (camera in the map frame M = the first camera's; NaN where not tracked), keyframe_timestamps,\n"
        "keyframe_frames, keyframe_poses (K, 4, 4), points (M, 3) p_M, observations (M,), view_directions\n"
        "(M, 3), dense (D, 3) or None. A mapping that fails returns ok False; bad input raises ValueError\n"
        "(FileNotFoundError for a missing dataset or calibration).");
  m.def("_run_mission", &run_mission, py::arg("path"), py::arg("overrides"), py::arg("seed"), py::arg("out"),
        py::arg("dump_every"), py::arg("record"), py::arg("progress"),
        "run_scenario's C++ half: scenario::run_mission on the scenario file with its overrides.");
}

}  // namespace vbic::python
