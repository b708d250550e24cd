// The YAML calibration formats: ROS camera_info, Kalibr camchain, EuRoC sensor.yaml and vbic's
// own flat file. Every value is checked where it is read, with the line it is on.
#include "calibration_formats.hpp"
#include "vbic/io/image_sequence.hpp"
#include "yaml_reader.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbic::io::detail {

namespace fs = std::filesystem;

namespace {

// Reads keys of one YAML file, failing with the file, the key's line and what was expected.
class Keys {
 public:
  Keys(const std::string& kind, const fs::path& path) : reader_(kind, path), root_(reader_.load()) {
    if (!root_.IsMap()) reader_.fail(root_, "expected a map");
  }
  const YAML::Node& root() const { return root_; }
  const YamlReader& reader() const { return reader_; }

  YAML::Node required(const YAML::Node& in, const std::string& key, const std::string& expected) const {
    const YAML::Node n = in[key];
    if (!n) reader_.fail(in, "missing '" + key + "' (" + expected + ")");
    return n;
  }
  std::vector<double> list(const YAML::Node& n, const std::string& key, std::size_t min, std::size_t max) const {
    if (!n.IsSequence() || n.size() < min || n.size() > max) {
      reader_.fail(n, "'" + key + "': expected a list of " +
                          (min == max ? std::to_string(min) : std::to_string(min) + " to " + std::to_string(max)) + " numbers");
    }
    std::vector<double> out;
    for (const YAML::Node& v : n) out.push_back(reader_.number(v, key));
    return out;
  }
  int whole(const YAML::Node& n, const std::string& key) const {
    const double v = reader_.number(n, key);
    if (v != std::floor(v) || v < 1 || v > 65536) reader_.fail(n, "'" + key + "': expected a whole number of pixels in [1, 65536], got " + n.Scalar());
    return static_cast<int>(v);
  }
  // A `{rows, cols, data}` matrix as ROS and EuRoC write them.
  Eigen::MatrixXd matrix(const YAML::Node& n, const std::string& key, int rows, int cols) const {
    if (!n.IsMap()) reader_.fail(n, "'" + key + "': expected a map with rows, cols and data");
    const YAML::Node data = required(n, "data", key + "'s " + std::to_string(rows * cols) + " numbers, row-major");
    for (const char* dim : {"rows", "cols"}) {
      if (n[dim]) {
        const double v = reader_.number(n[dim], key + "." + dim);
        const int want = std::string(dim) == "rows" ? rows : cols;
        if (v != want) reader_.fail(n[dim], "'" + key + "." + dim + "': expected " + std::to_string(want) + ", got " + n[dim].Scalar());
      }
    }
    const std::vector<double> v = list(data, key + ".data", static_cast<std::size_t>(rows * cols), static_cast<std::size_t>(rows * cols));
    Eigen::MatrixXd m(rows, cols);
    for (int k = 0; k < rows * cols; ++k) m(k / cols, k % cols) = v[static_cast<std::size_t>(k)];
    return m;
  }
  CalibrationFail fail_at(const YAML::Node& near) const {
    return [this, near](const std::string& key, const std::string& what) {
      YAML::Node at = key.empty() ? near : near[key];
      reader_.fail(at ? at : near, (key.empty() ? "" : "'" + key + "': ") + what);
    };
  }

 private:
  YamlReader reader_;
  YAML::Node root_;
};

DistortionModel distortion_model(const Keys& keys, const YAML::Node& n, const std::string& key, const char* expected) {
  DistortionModel m = DistortionModel::none;
  if (!n.IsScalar() || !parse_distortion_model(n.Scalar(), m)) {
    keys.reader().fail(n, "'" + key + "': unknown distortion model '" + (n.IsScalar() ? n.Scalar() : std::string()) + "' (expected " + expected + ")");
  }
  return m;
}

// ROS camera_info: one camera.
struct RosCamera {
  CameraModel camera;
  GivenRectification rect;
};

RosCamera ros_camera(const fs::path& path) {
  const Keys keys("ROS camera_info", path);
  const YAML::Node& root = keys.root();
  RosCamera out;
  CameraModel& c = out.camera;
  c.width = keys.whole(keys.required(root, "image_width", "pixels"), "image_width");
  c.height = keys.whole(keys.required(root, "image_height", "pixels"), "image_height");
  const Eigen::MatrixXd K = keys.matrix(keys.required(root, "camera_matrix", "3 x 3"), "camera_matrix", 3, 3);
  c.fx = K(0, 0), c.fy = K(1, 1), c.cx = K(0, 2), c.cy = K(1, 2);
  if (K(0, 1) != 0 || K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1) {
    keys.reader().fail(root["camera_matrix"], "'camera_matrix': expected [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  }
  const YAML::Node model = keys.required(root, "distortion_model", "plumb_bob, rational_polynomial or equidistant");
  c.distortion = distortion_model(keys, model, "distortion_model", "plumb_bob, rational_polynomial or equidistant");
  const YAML::Node d = keys.required(root, "distortion_coefficients", "rows, cols, data");
  if (!d.IsMap() || !d["data"]) keys.reader().fail(d, "'distortion_coefficients': expected a map with rows, cols and data");
  c.coefficients = keys.list(d["data"], "distortion_coefficients.data", 0, 14);
  // camera_calibration writes 5 zeros for an uncalibrated plumb_bob and an empty list for none.
  if (c.distortion == DistortionModel::none && c.undistorted()) c.coefficients.clear();
  if (model.Scalar() == "rational_polynomial" && c.coefficients.size() != 8) {
    keys.reader().fail(d, "'distortion_coefficients': rational_polynomial takes 8 (k1 k2 p1 p2 k3 k4 k5 k6), got " + std::to_string(c.coefficients.size()));
  }
  check_camera(c, {"image_width", "camera_matrix", "camera_matrix", "distortion_coefficients"}, keys.fail_at(root));
  if (root["rectification_matrix"]) {
    out.rect.R = rotation(keys.matrix(root["rectification_matrix"], "rectification_matrix", 3, 3), "rectification_matrix", keys.fail_at(root));
  }
  if (root["projection_matrix"]) {
    out.rect.P = keys.matrix(root["projection_matrix"], "projection_matrix", 3, 4);
  } else {
    out.rect.P.leftCols<3>() = c.K();
  }
  check_projection(out.rect.P, "projection_matrix", keys.fail_at(root));
  return out;
}

CameraModel kalibr_camera(const Keys& keys, const YAML::Node& cam, const std::string& name) {
  const auto key = [&](const char* k) { return name + "." + k; };
  const YAML::Node model = keys.required(cam, "camera_model", "pinhole");
  if (!model.IsScalar() || model.Scalar() != "pinhole") {
    keys.reader().fail(model, "'" + key("camera_model") + "': only 'pinhole' cameras are read, got '" +
                                  (model.IsScalar() ? model.Scalar() : std::string()) + "'");
  }
  CameraModel c;
  const std::vector<double> K = keys.list(keys.required(cam, "intrinsics", "[fu, fv, pu, pv]"), key("intrinsics"), 4, 4);
  c.fx = K[0], c.fy = K[1], c.cx = K[2], c.cy = K[3];
  const YAML::Node res = keys.required(cam, "resolution", "[width, height]");
  if (!res.IsSequence() || res.size() != 2) keys.reader().fail(res, "'" + key("resolution") + "': expected [width, height]");
  c.width = keys.whole(res[0], key("resolution"));
  c.height = keys.whole(res[1], key("resolution"));
  c.distortion = distortion_model(keys, keys.required(cam, "distortion_model", "radtan, equidistant or none"),
                                  key("distortion_model"), "radtan, equidistant or none");
  if (cam["distortion_coeffs"]) c.coefficients = keys.list(cam["distortion_coeffs"], key("distortion_coeffs"), 0, 8);
  check_camera(c, {"resolution", "intrinsics", "intrinsics", "distortion_coeffs"}, keys.fail_at(cam));
  return c;
}

// A `[[a, b, c, d], ...]` 4 x 4 as Kalibr writes its transforms.
Eigen::Matrix4d nested_4x4(const Keys& keys, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != 4) keys.reader().fail(n, "'" + key + "': expected 4 rows of 4 numbers");
  Eigen::Matrix4d T;
  for (std::size_t r = 0; r < 4; ++r) {
    const std::vector<double> row = keys.list(n[r], key, 4, 4);
    for (std::size_t k = 0; k < 4; ++k) T(static_cast<int>(r), static_cast<int>(k)) = row[k];
  }
  return T;
}

struct EurocCamera {
  CameraModel camera;
  geometry::Posed X_BS = geometry::Posed::Identity();
  std::optional<double> depth_scale;
};

EurocCamera euroc_camera(const fs::path& path) {
  const Keys keys("EuRoC calibration", path);
  const YAML::Node& root = keys.root();
  EurocCamera out;
  CameraModel& c = out.camera;
  if (root["camera_model"] && (!root["camera_model"].IsScalar() || root["camera_model"].Scalar() != "pinhole")) {
    keys.reader().fail(root["camera_model"], "'camera_model': only pinhole cameras are read, got '" + root["camera_model"].Scalar() + "'");
  }
  const std::vector<double> K = keys.list(keys.required(root, "intrinsics", "[fu, fv, cu, cv]"), "intrinsics", 4, 4);
  c.fx = K[0], c.fy = K[1], c.cx = K[2], c.cy = K[3];
  const YAML::Node res = keys.required(root, "resolution", "[width, height]");
  if (!res.IsSequence() || res.size() != 2) keys.reader().fail(res, "'resolution': expected [width, height]");
  c.width = keys.whole(res[0], "resolution");
  c.height = keys.whole(res[1], "resolution");
  if (root["distortion_coefficients"]) {
    c.coefficients = keys.list(root["distortion_coefficients"], "distortion_coefficients", 0, 8);
    c.distortion = DistortionModel::radial_tangential;
    if (root["distortion_model"]) {
      c.distortion = distortion_model(keys, root["distortion_model"], "distortion_model", "radial-tangential or equidistant");
    }
    if (c.distortion == DistortionModel::none && c.undistorted()) c.coefficients.clear();
  }
  check_camera(c, {"resolution", "intrinsics", "intrinsics", "distortion_coefficients"}, keys.fail_at(root));
  const YAML::Node T = keys.required(root, "T_BS", "cols, rows, data: the camera in the body frame");
  out.X_BS = rigid_transform(keys.matrix(T, "T_BS", 4, 4), "T_BS", keys.fail_at(root));
  if (root["depth_scale_per_metre"]) {
    out.depth_scale = keys.reader().number(root["depth_scale_per_metre"], "depth_scale_per_metre");
    if (!(*out.depth_scale > 0)) keys.reader().fail(root["depth_scale_per_metre"], "'depth_scale_per_metre': expected a number > 0");
  }
  return out;
}

}  // namespace

RigCalibration read_ros_camera_info(const fs::path& left, const fs::path* right) {
  RigCalibration rig;
  rig.format = "ros";
  rig.files = {left};
  const RosCamera l = ros_camera(left);
  rig.left = l.camera;
  rig.left_rect = l.rect;
  if (right) {
    rig.files.push_back(*right);
    const RosCamera r = ros_camera(*right);
    rig.right = r.camera;
    rig.right_rect = r.rect;
    // The rectified right camera sits at (b, 0, 0) of the rectified left: P(0, 3) = −fx' b.
    const double b = -r.rect.P(0, 3) / r.rect.P(0, 0);
    if (!(b > 0)) {
      throw std::runtime_error("ROS camera_info '" + right->string() + "': 'projection_matrix': expected the right camera of a pair, "
                               "P[0][3] = −fx·baseline < 0, got " + std::to_string(r.rect.P(0, 3)) + " (is it the left camera's file?)");
    }
    // The unrectified right camera in the left one's frame: through the rectified frames.
    geometry::Posed X_LR = geometry::Posed::Identity();
    X_LR.linear() = l.rect.R.transpose() * r.rect.R;
    X_LR.translation() = l.rect.R.transpose() * Eigen::Vector3d(b, 0, 0);
    rig.X_LR = X_LR;
  }
  return rig;
}

RigCalibration read_kalibr_camchain(const fs::path& path) {
  const Keys keys("Kalibr camchain", path);
  RigCalibration rig;
  rig.format = "kalibr";
  rig.files = {path};
  const YAML::Node cam0 = keys.root()["cam0"];
  if (!cam0.IsMap()) keys.reader().fail(cam0, "'cam0': expected a map (camera_model, intrinsics, distortion_model, ...)");
  rig.left = kalibr_camera(keys, cam0, "cam0");
  if (const YAML::Node cam1 = keys.root()["cam1"]) {
    if (!cam1.IsMap()) keys.reader().fail(cam1, "'cam1': expected a map");
    rig.right = kalibr_camera(keys, cam1, "cam1");
    // T_cn_cnm1 maps points of cam0 into cam1: the inverse is cam1's pose in cam0.
    const YAML::Node T = keys.required(cam1, "T_cn_cnm1", "cam1's transform from cam0, 4 rows of 4");
    rig.X_LR = rigid_transform(nested_4x4(keys, T, "cam1.T_cn_cnm1"), "T_cn_cnm1", keys.fail_at(cam1)).inverse();
  }
  return rig;
}

RigCalibration read_euroc_sensors(const fs::path& cam0, const fs::path* second) {
  RigCalibration rig;
  rig.format = "euroc";
  rig.files = {cam0};
  const EurocCamera l = euroc_camera(cam0);
  rig.left = l.camera;
  rig.X_BL = l.X_BS;
  if (second) {
    rig.files.push_back(*second);
    const EurocCamera r = euroc_camera(*second);
    if (r.depth_scale) {
      rig.depth_scale = r.depth_scale;  // depth0: registered to cam0
    } else {
      rig.right = r.camera;
      rig.X_LR = l.X_BS.inverse() * r.X_BS;
      if (rig.X_LR->translation().norm() == 0) {
        throw std::runtime_error("EuRoC calibration '" + second->string() + "': 'T_BS': the second camera is at the first one's "
                                 "place (expected cam1's sensor.yaml, offset by the baseline)");
      }
    }
  }
  return rig;
}

RigCalibration read_vbic_flat(const fs::path& path) {
  const CameraCalibration c = read_camera_calibration(path);
  RigCalibration rig;
  rig.format = "vbic";
  rig.files = {path};
  rig.left.width = c.width, rig.left.height = c.height;
  rig.left.fx = c.fx, rig.left.fy = c.fy, rig.left.cx = c.cx, rig.left.cy = c.cy;
  if (c.baseline_m && *c.baseline_m > 0) {
    rig.right = rig.left;
    geometry::Posed X = geometry::Posed::Identity();
    X.translation().x() = *c.baseline_m;
    rig.X_LR = X;
  }
  rig.depth_scale = c.depth_scale;
  return rig;
}

}  // namespace vbic::io::detail
