#pragma once
// The calibration readers of io/calibration.hpp, one per format, and the checks they share.
// Private to vbic_io.
#include "vbic/io/calibration.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <functional>
#include <string>

namespace vbic::io::detail {

/// Reports a bad value: `key` (may be empty) and what was expected; must throw.
using CalibrationFail = std::function<void(const std::string& key, const std::string& what)>;

/// The keys a format names a camera's values by, for messages.
struct CameraKeys {
  std::string size, focal, principal, coefficients;
};

/// Whole sizes in [1, 65536], focal lengths in (0, 1e6] px, the principal point inside the
/// image, finite coefficients of the count the model needs (radial-tangential 4, 5 or 8,
/// equidistant 4), each within ±1e3.
void check_camera(const CameraModel& camera, const CameraKeys& keys, const CalibrationFail& fail);

/// A 4 x 4 rigid transform: finite, last row 0 0 0 1, rotation orthonormal within 1e-3 (then
/// re-orthonormalised), translation within ±1e3 m.
geometry::Posed rigid_transform(const Eigen::Matrix4d& T, const std::string& key, const CalibrationFail& fail);

/// A rotation: finite and orthonormal within 1e-3 (re-orthonormalised).
Eigen::Matrix3d rotation(const Eigen::Matrix3d& R, const std::string& key, const CalibrationFail& fail);

/// A projection matrix [fx' 0 cx' tx; 0 fy' cy' 0; 0 0 1 0]: finite, focal lengths in (0, 1e6].
void check_projection(const Eigen::Matrix<double, 3, 4>& P, const std::string& key, const CalibrationFail& fail);

/// A number from a distortion model's name in the formats' spellings: "plumb_bob",
/// "rational_polynomial", "radtan", "radial-tangential", "equidistant", "fisheye", "none".
/// Returns false for anything else.
bool parse_distortion_model(const std::string& name, DistortionModel& model);

RigCalibration read_orbslam_settings(const std::filesystem::path& path);
RigCalibration read_ros_camera_info(const std::filesystem::path& left, const std::filesystem::path* right);
RigCalibration read_kalibr_camchain(const std::filesystem::path& path);
RigCalibration read_euroc_sensors(const std::filesystem::path& cam0, const std::filesystem::path* cam1_or_depth);
RigCalibration read_vbic_flat(const std::filesystem::path& path);

}  // namespace vbic::io::detail
