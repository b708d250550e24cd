// The calibration model of io/calibration.hpp, the checks every format's reader shares, and
// read_calibration(): which format a file is, found from its content.
#include "vbic/io/calibration.hpp"

#include "calibration_formats.hpp"
#include "yaml_reader.hpp"

#include <Eigen/SVD>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>

namespace vbic::io {

namespace fs = std::filesystem;

const char* to_string(DistortionModel model) {
  switch (model) {
    case DistortionModel::none: return "none";
    case DistortionModel::radial_tangential: return "radial-tangential";
    case DistortionModel::equidistant: return "equidistant";
  }
  return "?";
}

bool CameraModel::undistorted() const {
  for (const double k : coefficients) {
    if (k != 0.0) return false;
  }
  return true;
}

Eigen::Matrix3d CameraModel::K() const {
  Eigen::Matrix3d k;
  k << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
  return k;
}

bool RigCalibration::rectified_pinhole() const {
  if (!left.undistorted()) return false;
  if (!right) return true;
  if (!right->undistorted()) return false;
  if (right->width != left.width || right->height != left.height || right->fx != left.fx || right->fy != left.fy ||
      right->cx != left.cx || right->cy != left.cy) {
    return false;
  }
  if (!X_LR) return false;
  const Eigen::Vector3d t = X_LR->translation();
  return (X_LR->linear() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9 && std::abs(t.y()) < 1e-9 &&
         std::abs(t.z()) < 1e-9 && t.x() > 0;
}

double RigCalibration::baseline_m() const { return X_LR ? X_LR->translation().norm() : 0.0; }

namespace detail {

namespace {
std::string num(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}
}  // namespace

void check_camera(const CameraModel& c, const CameraKeys& keys, const CalibrationFail& fail) {
  const auto size = [&](int v, const char* what) {
    if (v < 1 || v > 65536) fail(keys.size, std::string("expected a whole ") + what + " in [1, 65536] px, got " + std::to_string(v));
  };
  size(c.width, "width");
  size(c.height, "height");
  // A focal length of a million pixels is a 0.04° view of a 640 px image: beyond it, a typo.
  for (const double f : {c.fx, c.fy}) {
    if (!(std::isfinite(f) && f > 0 && f <= 1e6)) fail(keys.focal, "expected focal lengths in (0, 1e6] px, got " + num(f));
  }
  if (!(std::isfinite(c.cx) && c.cx >= 0 && c.cx <= c.width)) {
    fail(keys.principal, "expected the principal point inside the image, cx in [0, " + std::to_string(c.width) + "] px, got " + num(c.cx));
  }
  if (!(std::isfinite(c.cy) && c.cy >= 0 && c.cy <= c.height)) {
    fail(keys.principal, "expected the principal point inside the image, cy in [0, " + std::to_string(c.height) + "] px, got " + num(c.cy));
  }
  const std::size_t n = c.coefficients.size();
  switch (c.distortion) {
    case DistortionModel::none:
      if (n != 0) fail(keys.coefficients, "distortion model none takes no coefficients, got " + std::to_string(n));
      break;
    case DistortionModel::radial_tangential:
      if (n != 4 && n != 5 && n != 8) {
        fail(keys.coefficients, "radial-tangential distortion takes 4, 5 or 8 coefficients (k1 k2 p1 p2 [k3 [k4 k5 k6]]), got " + std::to_string(n));
      }
      break;
    case DistortionModel::equidistant:
      if (n != 4) fail(keys.coefficients, "equidistant distortion takes 4 coefficients (k1 k2 k3 k4), got " + std::to_string(n));
      break;
  }
  for (const double k : c.coefficients) {
    if (!(std::isfinite(k) && std::abs(k) <= 1e3)) fail(keys.coefficients, "expected finite distortion coefficients within ±1000, got " + num(k));
  }
}

Eigen::Matrix3d rotation(const Eigen::Matrix3d& R, const std::string& key, const CalibrationFail& fail) {
  if (!R.allFinite()) fail(key, "expected finite numbers");
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-3 || R.determinant() < 0) {
    fail(key, "expected a rotation (orthonormal, determinant +1), but RᵀR − I is off by " + num(off) + " and det R = " + num(R.determinant()));
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

geometry::Posed rigid_transform(const Eigen::Matrix4d& T, const std::string& key, const CalibrationFail& fail) {
  if (!T.allFinite()) fail(key, "expected finite numbers");
  if (T.row(3).cwiseAbs().head<3>().maxCoeff() > 1e-9 || std::abs(T(3, 3) - 1) > 1e-9) {
    fail(key, "expected a rigid transform whose last row is 0 0 0 1");
  }
  if (T.col(3).head<3>().cwiseAbs().maxCoeff() > 1e3) fail(key, "expected a translation within ±1000 m");
  geometry::Posed X = geometry::Posed::Identity();
  X.linear() = rotation(T.topLeftCorner<3, 3>(), key, fail);
  X.translation() = T.col(3).head<3>();
  return X;
}

void check_projection(const Eigen::Matrix<double, 3, 4>& P, const std::string& key, const CalibrationFail& fail) {
  if (!P.allFinite()) fail(key, "expected finite numbers");
  if (!(P(0, 0) > 0 && P(0, 0) <= 1e6 && P(1, 1) > 0 && P(1, 1) <= 1e6)) {
    fail(key, "expected a projection matrix with focal lengths in (0, 1e6] px, got " + num(P(0, 0)) + " and " + num(P(1, 1)));
  }
  if (std::abs(P(2, 2) - 1) > 1e-9 || std::abs(P(2, 0)) + std::abs(P(2, 1)) + std::abs(P(2, 3)) > 1e-9) {
    fail(key, "expected a projection matrix whose last row is 0 0 1 0");
  }
}

bool parse_distortion_model(const std::string& name, DistortionModel& model) {
  if (name == "plumb_bob" || name == "rational_polynomial" || name == "radtan" || name == "radial-tangential") {
    model = DistortionModel::radial_tangential;
  } else if (name == "equidistant" || name == "fisheye") {
    model = DistortionModel::equidistant;
  } else if (name == "none") {
    model = DistortionModel::none;
  } else {
    return false;
  }
  return true;
}

}  // namespace detail

namespace {

enum class Kind { orbslam, ros, kalibr, euroc, vbic };

std::string head_of(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(64, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head;
}

Kind detect(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw std::runtime_error("calibration '" + path.string() + "': no such file");
  // OpenCV's FileStorage writes (and ORB-SLAM's files start with) the directive `%YAML:1.0`,
  // which YAML 1.2 readers refuse.
  const std::string head = head_of(path);
  if (head.rfind("%YAML:", 0) == 0) return Kind::orbslam;
  const detail::YamlReader reader("calibration", path);
  const YAML::Node root = reader.load();
  if (!root.IsMap()) reader.fail(root, "expected a map of calibration keys");
  if (root["camera_matrix"]) return Kind::ros;
  if (root["cam0"]) return Kind::kalibr;
  if (root["T_BS"] || root["sensor_type"]) return Kind::euroc;
  for (const char* key : {"fx", "fy", "cx", "cy", "width", "height", "baseline"}) {
    if (root[key]) return Kind::vbic;  // vbic's flat file (read_camera_calibration names what is missing)
  }
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string();
    if (key.rfind("Camera.", 0) == 0 || key.rfind("Camera1.", 0) == 0) return Kind::orbslam;
  }
  reader.fail(root, "not a calibration file vbic knows: expected vbic's (fx, fy, cx, cy, width, height), an ORB-SLAM "
                    "settings file (Camera.fx or Camera1.fx), a ROS camera_info (camera_matrix), a Kalibr camchain "
                    "(cam0) or a EuRoC sensor.yaml (T_BS, intrinsics)");
}

const char* name(Kind k) {
  switch (k) {
    case Kind::orbslam: return "an ORB-SLAM settings file";
    case Kind::ros: return "a ROS camera_info";
    case Kind::kalibr: return "a Kalibr camchain";
    case Kind::euroc: return "a EuRoC sensor.yaml";
    case Kind::vbic: return "a vbic calibration";
  }
  return "?";
}

}  // namespace

RigCalibration read_calibration(const std::vector<fs::path>& paths) {
  if (paths.empty() || paths.size() > 2) {
    throw std::runtime_error("calibration: expected one or two files (or a EuRoC folder), got " + std::to_string(paths.size()));
  }
  std::error_code ec;
  if (fs::is_directory(paths[0], ec)) {
    if (paths.size() != 1) throw std::runtime_error("calibration '" + paths[0].string() + "': a EuRoC folder comes alone, without a second file");
    const fs::path mav0 = paths[0] / "mav0";
    if (!fs::is_directory(mav0, ec)) {
      throw std::runtime_error("calibration '" + paths[0].string() + "': a folder, but it holds no mav0/ (expected a EuRoC dataset folder)");
    }
    const fs::path second = mav0 / (fs::exists(mav0 / "cam1", ec) || !fs::exists(mav0 / "depth0", ec) ? "cam1" : "depth0") / "sensor.yaml";
    return detail::read_euroc_sensors(mav0 / "cam0" / "sensor.yaml", &second);
  }
  const Kind kind = detect(paths[0]);
  const fs::path* second = paths.size() == 2 ? &paths[1] : nullptr;
  if (second) {
    const Kind other = detect(*second);
    if (other != kind) {
      throw std::runtime_error("calibration '" + second->string() + "': " + name(other) + ", but the first file '" +
                               paths[0].string() + "' is " + name(kind) + " (expected the same format for both cameras)");
    }
    if (kind != Kind::ros && kind != Kind::euroc) {
      throw std::runtime_error("calibration '" + second->string() + "': a second file is only for ROS camera_info or EuRoC "
                               "sensor.yaml (one per camera); " + name(kind) + " holds both cameras in one file");
    }
  }
  switch (kind) {
    case Kind::orbslam: return detail::read_orbslam_settings(paths[0]);
    case Kind::ros: return detail::read_ros_camera_info(paths[0], second);
    case Kind::kalibr: return detail::read_kalibr_camchain(paths[0]);
    case Kind::euroc: return detail::read_euroc_sensors(paths[0], second);
    case Kind::vbic: return detail::read_vbic_flat(paths[0]);
  }
  throw std::runtime_error("calibration: unknown format");
}

}  // namespace vbic::io
