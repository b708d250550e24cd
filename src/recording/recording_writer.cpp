// The recording's streams, written row by row in the EuRoC style (recording_layout.hpp).
#include "vbic/recording/recording_writer.hpp"

#include "vbic/recording/mission_file.hpp"

#include "csv_rows.hpp"
#include "vbic/io/atomic_file.hpp"
#include "vbic/io/image.hpp"
#include "vbic/recording/recording_layout.hpp"
#include "vbic/version.hpp"

#include <Eigen/Geometry>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace vbic::recording {
namespace fs = std::filesystem;

void RecordingSetup::validate() const {
  if (!(std::isfinite(step_s) && step_s > 0 && step_s <= 1.0)) {
    throw std::invalid_argument("RecordingSetup: step_s must be in (0, 1] s, got " + std::to_string(step_s));
  }
  if (camera) {
    camera->intrinsics.validate();
    if (!(std::isfinite(camera->rate_hz) && camera->rate_hz > 0)) {
      throw std::invalid_argument("RecordingSetup: camera.rate_hz must be finite and > 0, got " + std::to_string(camera->rate_hz));
    }
    if (camera->stereo && !(std::isfinite(camera->baseline_m) && camera->baseline_m > 0)) {
      throw std::invalid_argument("RecordingSetup: a stereo camera needs a finite baseline_m > 0, got " +
                                  std::to_string(camera->baseline_m));
    }
    if (!camera->X_BC.matrix().allFinite() || !geometry::is_rotation(Eigen::Matrix3d(camera->X_BC.linear()))) {
      throw std::invalid_argument("RecordingSetup: camera.X_BC must be a finite rigid motion");
    }
  }
}

namespace {

// EuRoC's sensor.yaml: T_BS as a row-major 4 x 4 `data:` list.
std::string sensor_yaml(const char* type, const char* comment, const geometry::Posed& X_BS, double rate_hz) {
  std::ostringstream out;
  out << "# General sensor definitions.\nsensor_type: " << type << "\ncomment: " << comment
      << "\n\n# Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: [";
  const Eigen::Matrix4d T = X_BS.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out << (r || c ? ", " : "") << detail::exact(T(r, c));
  }
  out << "]\n\nrate_hz: " << detail::exact(rate_hz) << "\n";
  return out.str();
}

std::string camera_yaml(const RecordedCamera& camera, const geometry::Posed& X_BS, const char* comment) {
  const geometry::PinholeIntrinsics& K = camera.intrinsics;
  std::ostringstream out;
  out << sensor_yaml("camera", comment, X_BS, camera.rate_hz) << "\n# Camera specific definitions.\nresolution: ["
      << K.width << ", " << K.height << "]\ncamera_model: pinhole\nintrinsics: [" << detail::exact(K.fx) << ", "
      << detail::exact(K.fy) << ", " << detail::exact(K.cx) << ", " << detail::exact(K.cy)
      << "] #fu, fv, cu, cv\ndistortion_model: radial-tangential\ndistortion_coefficients: [0, 0, 0, 0]\n";
  return out.str();
}

void write_text(const fs::path& path, const std::string& text) {
  io::write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace

struct RecordingWriter::Streams {
  std::ofstream imu, mocap, wrench, rotors, truth, cam0, cam1, depth0, phases;
  int thrusts = -1;  // columns of rotors0, fixed by the first command
  std::vector<std::string> rest_calls;  // plant.yaml's imu_at_rest entries
  std::int64_t imu_rows = 0;
};

namespace {

std::ofstream open_stream(const fs::path& path, const std::string& header) {
  std::ofstream out(path);
  if (!out) {
    throw std::system_error(std::error_code(errno != 0 ? errno : EIO, std::generic_category()),
                            "recording: cannot create '" + path.string() + "'");
  }
  out << header << '\n';
  return out;
}

}  // namespace

RecordingWriter::RecordingWriter(const fs::path& dir, const RecordingSetup& setup) : dir_(dir), setup_(setup) {
  setup.validate();
  if (dir.empty()) throw std::invalid_argument("RecordingWriter: the folder must be given");
  std::error_code ec;
  if (fs::exists(dir, ec) && !(fs::is_directory(dir, ec) && fs::is_empty(dir, ec))) {
    throw std::invalid_argument("RecordingWriter: '" + dir.string() +
                                "' exists and is not an empty folder; a recording is never written over anything");
  }
  partial_ = dir.parent_path() / (dir.filename().string() + ".partial");
  fs::remove_all(partial_, ec);
  const fs::path mav0 = partial_ / "mav0";
  for (const char* sub : {"imu0", "mocap0", "wrench0", "rotors0", "state_groundtruth_estimate0"}) {
    fs::create_directories(mav0 / sub, ec);
    if (ec) throw std::system_error(ec, "recording: cannot create '" + (mav0 / sub).string() + "'");
  }
  streams_ = std::make_unique<Streams>();
  Streams& s = *streams_;
  s.imu = open_stream(mav0 / "imu0" / "data.csv",
                      "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],"
                      "a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]");
  s.mocap = open_stream(mav0 / "mocap0" / "data.csv",
                        "#timestamp [ns],step,delivered,R_WB_00,R_WB_01,R_WB_02,R_WB_10,R_WB_11,R_WB_12,R_WB_20,R_WB_21,"
                        "R_WB_22,p_WB_x [m],p_WB_y [m],p_WB_z [m],w_B_x [rad s^-1],w_B_y [rad s^-1],w_B_z [rad s^-1],"
                        "v_B_x [m s^-1],v_B_y [m s^-1],v_B_z [m s^-1]");
  s.wrench = open_stream(mav0 / "wrench0" / "data.csv",
                         "#timestamp [ns],step,tau_E_x [N m],tau_E_y [N m],tau_E_z [N m],f_E_x [N],f_E_y [N],f_E_z [N]");
  s.truth = open_stream(mav0 / "state_groundtruth_estimate0" / "data.csv",
                        "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], "
                        "v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], "
                        "b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], "
                        "b_a_RS_S_z [m s^-2]");
  write_text(mav0 / "imu0" / "sensor.yaml",
             sensor_yaml("imu", "the vehicle's IMU, at its centre of mass", geometry::Posed::Identity(), 1.0 / setup.step_s));
  if (setup.camera) {
    const RecordedCamera& camera = *setup.camera;
    const std::vector<std::string> cams = camera.stereo ? std::vector<std::string>{"cam0", "cam1"}
                                                        : std::vector<std::string>{"cam0", "depth0"};
    for (const std::string& cam : cams) {
      fs::create_directories(mav0 / cam / "data", ec);
      if (ec) throw std::system_error(ec, "recording: cannot create '" + (mav0 / cam / "data").string() + "'");
    }
    s.cam0 = open_stream(mav0 / "cam0" / "data.csv", "#timestamp [ns],filename");
    write_text(mav0 / "cam0" / "sensor.yaml", camera_yaml(camera, camera.X_BC, "left (colour) camera"));
    if (camera.stereo) {
      geometry::Posed X_C0C1 = geometry::Posed::Identity();
      X_C0C1.translation().x() = camera.baseline_m;
      s.cam1 = open_stream(mav0 / "cam1" / "data.csv", "#timestamp [ns],filename");
      write_text(mav0 / "cam1" / "sensor.yaml", camera_yaml(camera, camera.X_BC * X_C0C1, "right camera, rectified with cam0"));
    } else {
      s.depth0 = open_stream(mav0 / "depth0" / "data.csv", "#timestamp [ns],filename");
      write_text(mav0 / "depth0" / "sensor.yaml",
                 camera_yaml(camera, camera.X_BC, "depth, pixel-aligned with cam0: data/<t>.png 16-bit, data/<t>.tiff float metres") +
                     "depth_scale_per_metre: " + detail::exact(kDepthPngScale) + "\n");
    }
  }
}

RecordingWriter::~RecordingWriter() {
  if (finished_) return;
  streams_.reset();
  std::error_code ec;
  fs::remove_all(partial_, ec);
}

void RecordingWriter::begin(std::int64_t first_step) { first_step_ = first_step; }

void RecordingWriter::imu(std::int64_t step, const robot::ImuSample& sample) {
  Streams& s = *streams_;
  s.imu << detail::stamp_ns(step, setup_.step_s) << ',' << detail::exact(sample.gyro_B.x()) << ',' << detail::exact(sample.gyro_B.y())
        << ',' << detail::exact(sample.gyro_B.z()) << ',' << detail::exact(sample.accel_B.x()) << ','
        << detail::exact(sample.accel_B.y()) << ',' << detail::exact(sample.accel_B.z()) << '\n';
  ++s.imu_rows;
}

void RecordingWriter::imu_at_rest(std::int64_t step, double duration_s, const std::vector<robot::ImuSample>& samples) {
  Streams& s = *streams_;
  s.rest_calls.push_back("  - {step: " + std::to_string(step) + ", duration_s: " + detail::exact(duration_s) +
                         ", first_row: " + std::to_string(s.imu_rows) + ", rows: " + std::to_string(samples.size()) + "}");
  const auto n = static_cast<std::int64_t>(samples.size());
  for (std::int64_t k = 0; k < n; ++k) imu(step - n + k, samples[static_cast<std::size_t>(k)]);
}

void RecordingWriter::motion_capture(std::int64_t step, const std::optional<robot::BodyState>& state) {
  std::ofstream& out = streams_->mocap;
  out << detail::stamp_ns(step, setup_.step_s) << ',' << step << ',' << (state ? 1 : 0);
  const robot::BodyState b = state.value_or(robot::BodyState{});
  const Eigen::Matrix3d R = b.X_WB.linear();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out << ',' << detail::exact(R(r, c));
  }
  for (int i = 0; i < 3; ++i) out << ',' << detail::exact(b.X_WB.translation()[i]);
  for (int i = 0; i < 6; ++i) out << ',' << detail::exact(b.V_B[i]);
  out << '\n';
}

void RecordingWriter::force_torque(std::int64_t step, const autonomy::WrenchSample& sample) {
  std::ofstream& out = streams_->wrench;
  out << detail::stamp_ns(step, setup_.step_s) << ',' << step;
  for (int i = 0; i < 6; ++i) out << ',' << detail::exact(sample.W_E[i]);
  out << '\n';
}

void RecordingWriter::camera(std::int64_t step, const perception::CameraImages& images) {
  if (!setup_.camera) throw std::logic_error("RecordingWriter::camera: the setup has no camera");
  Streams& s = *streams_;
  const std::string stem = std::to_string(detail::stamp_ns(step, setup_.step_s));
  const fs::path mav0 = partial_ / "mav0";
  io::write_rgb_png(mav0 / "cam0" / "data" / (stem + ".png"), images.colour);
  s.cam0 << stem << ',' << stem << ".png\n";
  if (setup_.camera->stereo) {
    io::write_rgb_png(mav0 / "cam1" / "data" / (stem + ".png"), images.right);
    s.cam1 << stem << ',' << stem << ".png\n";
  } else {
    io::write_depth_png(mav0 / "depth0" / "data" / (stem + ".png"), images.depth, kDepthPngScale);
    io::write_depth_tiff(mav0 / "depth0" / "data" / (stem + ".tiff"), images.depth);
    s.depth0 << stem << ',' << stem << ".png\n";
  }
}

void RecordingWriter::command(std::int64_t step, const autonomy::RotorCommand& command) {
  Streams& s = *streams_;
  if (s.thrusts < 0) {
    s.thrusts = static_cast<int>(command.thrusts_N.size());
    std::string header = "#timestamp [ns],step";
    for (int i = 0; i < s.thrusts; ++i) header += ",thrust_" + std::to_string(i) + " [N]";
    s.rotors = open_stream(partial_ / "mav0" / "rotors0" / "data.csv", header);
  }
  if (command.thrusts_N.size() != s.thrusts) {
    throw std::invalid_argument("RecordingWriter::command: " + std::to_string(command.thrusts_N.size()) + " thrusts, the recording has " +
                                std::to_string(s.thrusts));
  }
  s.rotors << detail::stamp_ns(step, setup_.step_s) << ',' << step;
  for (int i = 0; i < s.thrusts; ++i) s.rotors << ',' << detail::exact(command.thrusts_N[i]);
  s.rotors << '\n';
}

void RecordingWriter::truth(double time_s, const robot::BodyState& state, const Eigen::Vector3d& gyro_bias_B,
                            const Eigen::Vector3d& accel_bias_B) {
  const Eigen::Quaterniond q(state.X_WB.linear());
  const Eigen::Vector3d v_W = state.X_WB.linear() * state.V_B.tail<3>();
  std::ofstream& out = streams_->truth;
  out << kEpochNs + std::llround(time_s * 1e9);
  for (int i = 0; i < 3; ++i) out << ',' << detail::exact(state.X_WB.translation()[i]);
  out << ',' << detail::exact(q.w()) << ',' << detail::exact(q.x()) << ',' << detail::exact(q.y()) << ',' << detail::exact(q.z());
  for (int i = 0; i < 3; ++i) out << ',' << detail::exact(v_W[i]);
  for (int i = 0; i < 3; ++i) out << ',' << detail::exact(gyro_bias_B[i]);
  for (int i = 0; i < 3; ++i) out << ',' << detail::exact(accel_bias_B[i]);
  out << '\n';
}

void RecordingWriter::mission(const autonomy::MissionParams& params) {
  std::ostringstream text;
  write_mission_params(text, params);
  write_text(partial_ / "mav0" / "mission.yaml", text.str());
}

void RecordingWriter::phase(double time_s, const std::string& phase) {
  std::ofstream& out = streams_->phases;
  if (!out.is_open()) {
    std::error_code ec;
    fs::create_directories(partial_ / "mav0" / "phases0", ec);
    if (ec) throw std::system_error(ec, "recording: cannot create '" + (partial_ / "mav0" / "phases0").string() + "'");
    out = open_stream(partial_ / "mav0" / "phases0" / "data.csv", "#timestamp [ns],phase");
  }
  out << kEpochNs + std::llround(time_s * 1e9) << ',' << phase << '\n';
}

void RecordingWriter::finish() {
  if (finished_) return;
  Streams& s = *streams_;
  std::string plant = "# vbic: the plant a recording came from (see include/vbic/recording/recording_layout.hpp)\nvbic_version: " +
                      std::string(kVersion) + "\nstep_s: " +
                      detail::exact(setup_.step_s) + "\nepoch_ns: " + std::to_string(kEpochNs) +
                      "\nfirst_step: " + std::to_string(first_step_) + "\nthrusts: " +
                      std::to_string(std::max(s.thrusts, 0)) + "\ncamera: " +
                      (setup_.camera ? (setup_.camera->stereo ? "stereo" : "rgbd") : "none") + "\nimu_at_rest:" +
                      (s.rest_calls.empty() ? " []\n" : "\n");
  for (const std::string& call : s.rest_calls) plant += call + "\n";
  if (s.thrusts < 0) {  // no command yet: the stream exists all the same
    s.rotors = open_stream(partial_ / "mav0" / "rotors0" / "data.csv", "#timestamp [ns],step");
  }
  for (std::ofstream* out : {&s.imu, &s.mocap, &s.wrench, &s.rotors, &s.truth, &s.cam0, &s.cam1, &s.depth0, &s.phases}) {
    if (!out->is_open()) continue;
    out->flush();
    if (!*out) {
      throw std::system_error(std::error_code(errno != 0 ? errno : EIO, std::generic_category()),
                              "recording: a write to '" + partial_.string() + "' failed (disk full?)");
    }
    out->close();
  }
  write_text(partial_ / "mav0" / "plant.yaml", plant);
  std::error_code ec;
  if (fs::exists(dir_, ec)) fs::remove(dir_, ec);  // the empty folder the constructor accepted
  fs::rename(partial_, dir_, ec);
  if (ec) throw std::system_error(ec, "recording: cannot rename '" + partial_.string() + "' to '" + dir_.string() + "'");
  finished_ = true;
}

}  // namespace vbic::recording
