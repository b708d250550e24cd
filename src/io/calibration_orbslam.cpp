// ORB-SLAM2 and ORB-SLAM3 settings files, read with OpenCV's FileStorage (they begin with the
// `%YAML:1.0` directive of OpenCV's own YAML dialect, which yaml-cpp refuses). FileStorage
// keeps no line numbers, so messages name the file and the key.
#include "calibration_formats.hpp"

#include <opencv2/core.hpp>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbic::io::detail {

namespace fs = std::filesystem;

namespace {

class Settings {
 public:
  explicit Settings(const fs::path& path) : path_(path) {
    try {
      fs_.open(path.string(), cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
    } catch (const cv::Exception& e) {
      std::string why = e.err;
      fail("", "not readable as an OpenCV YAML file (" + why.substr(0, 200) + ")");
    }
    if (!fs_.isOpened()) fail("", "cannot be opened as an OpenCV YAML file");
    if (!fs_.root().isMap()) fail("", "expected a map of settings");
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error("ORB-SLAM settings '" + path_.string() + "': " + (key.empty() ? "" : "'" + key + "': ") + what);
  }
  CalibrationFail failer() const {
    return [this](const std::string& key, const std::string& what) { fail(key, what); };
  }
  bool has(const std::string& key) const { return !fs_[key].empty() && !fs_[key].isNone(); }
  std::optional<double> optional_number(const std::string& key) const {
    if (!has(key)) return std::nullopt;
    const cv::FileNode n = fs_[key];
    if (!n.isReal() && !n.isInt()) fail(key, "expected a number");
    const double v = n.real();
    if (!std::isfinite(v)) fail(key, "expected a finite number");
    return v;
  }
  double number(const std::string& key, const std::string& expected) const {
    const std::optional<double> v = optional_number(key);
    if (!v) fail(key, "missing (" + expected + ")");
    return *v;
  }
  int whole(const std::string& key) const {
    const double v = number(key, "pixels");
    if (v != std::floor(v) || v < 1 || v > 65536) fail(key, "expected a whole number of pixels in [1, 65536], got " + std::to_string(v));
    return static_cast<int>(v);
  }
  std::string text(const std::string& key) const {
    if (!has(key)) return "";
    const cv::FileNode n = fs_[key];
    if (!n.isString()) fail(key, "expected a string");
    return n.string();
  }
  // A `!!opencv-matrix` of rows x cols (a coefficient vector may be either shape).
  Eigen::MatrixXd matrix(const std::string& key, int rows, int cols, bool vector_any_shape = false) const {
    if (!has(key)) fail(key, "missing (a " + std::to_string(rows) + " x " + std::to_string(cols) + " !!opencv-matrix)");
    cv::Mat m;
    try {
      fs_[key] >> m;
    } catch (const cv::Exception&) {
      fail(key, "expected a !!opencv-matrix (rows, cols, dt, data)");
    }
    if (m.empty()) fail(key, "expected a !!opencv-matrix (rows, cols, dt, data)");
    const bool shape_ok = vector_any_shape ? (m.rows == 1 || m.cols == 1) && static_cast<int>(m.total()) >= 4 && static_cast<int>(m.total()) <= 8
                                           : m.rows == rows && m.cols == cols;
    if (!shape_ok || m.channels() != 1) {
      fail(key, "expected " + (vector_any_shape ? std::string("4 to 8 coefficients") : std::to_string(rows) + " x " + std::to_string(cols)) +
                    ", got " + std::to_string(m.rows) + " x " + std::to_string(m.cols));
    }
    m.convertTo(m, CV_64F);
    Eigen::MatrixXd out(m.rows, m.cols);
    for (int r = 0; r < m.rows; ++r) {
      for (int c = 0; c < m.cols; ++c) out(r, c) = m.at<double>(r, c);
    }
    if (!out.allFinite()) fail(key, "expected finite numbers");
    return out;
  }

 private:
  fs::path path_;
  cv::FileStorage fs_;
};

// Camera.k1 k2 p1 p2 [k3] (ORB-SLAM2, ORB-SLAM3 PinHole) or Camera1.k1..k4 (KannalaBrandt8).
CameraModel pinhole(const Settings& s, const std::string& prefix, DistortionModel model, int width, int height) {
  CameraModel c;
  c.width = width, c.height = height;
  c.fx = s.number(prefix + "fx", "pixels");
  c.fy = s.number(prefix + "fy", "pixels");
  c.cx = s.number(prefix + "cx", "pixels");
  c.cy = s.number(prefix + "cy", "pixels");
  c.distortion = model;
  if (model == DistortionModel::equidistant) {
    for (const char* k : {"k1", "k2", "k3", "k4"}) c.coefficients.push_back(s.number(prefix + k, "KannalaBrandt8 coefficient"));
  } else if (model == DistortionModel::radial_tangential) {
    const bool any = s.has(prefix + "k1") || s.has(prefix + "k2") || s.has(prefix + "p1") || s.has(prefix + "p2");
    if (any) {
      for (const char* k : {"k1", "k2", "p1", "p2"}) c.coefficients.push_back(s.number(prefix + k, "distortion coefficient"));
      if (const std::optional<double> k3 = s.optional_number(prefix + "k3")) c.coefficients.push_back(*k3);
    }
    if (c.coefficients.empty()) c.distortion = DistortionModel::none;
  }
  check_camera(c, {prefix + "width", prefix + "fx", prefix + "cx", prefix + "k1"}, s.failer());
  return c;
}

std::optional<double> depth_factor(const Settings& s) {
  for (const char* key : {"DepthMapFactor", "RGBD.DepthMapFactor"}) {
    if (const std::optional<double> f = s.optional_number(key)) {
      // ORB-SLAM divides the depth PNG by it: a PNG value per metre.
      if (!(*f > 0)) s.fail(key, "expected a depth PNG value per metre > 0");
      return f;
    }
  }
  return std::nullopt;
}

GivenRectification given(const Settings& s, const std::string& side) {
  GivenRectification g;
  g.R = rotation(s.matrix(side + ".R", 3, 3), side + ".R", s.failer());
  g.P = s.matrix(side + ".P", 3, 4);
  check_projection(g.P, side + ".P", s.failer());
  return g;
}

CameraModel from_blocks(const Settings& s, const std::string& side) {
  CameraModel c;
  c.width = s.whole(side + ".width");
  c.height = s.whole(side + ".height");
  const Eigen::MatrixXd K = s.matrix(side + ".K", 3, 3);
  c.fx = K(0, 0), c.fy = K(1, 1), c.cx = K(0, 2), c.cy = K(1, 2);
  const Eigen::MatrixXd D = s.matrix(side + ".D", 1, 5, true);
  c.distortion = DistortionModel::radial_tangential;
  c.coefficients.assign(D.data(), D.data() + D.size());
  check_camera(c, {side + ".width", side + ".K", side + ".K", side + ".D"}, s.failer());
  return c;
}

geometry::Posed along_x(double b) {
  geometry::Posed X = geometry::Posed::Identity();
  X.translation().x() = b;
  return X;
}

}  // namespace

RigCalibration read_orbslam_settings(const fs::path& path) {
  const Settings s(path);
  RigCalibration rig;
  rig.files = {path};
  rig.depth_scale = depth_factor(s);
  if (s.has("Camera1.fx")) {
    // ORB-SLAM3 (File.version "1.0"): Camera.type names the model of Camera1 and Camera2.
    rig.format = "orb-slam3";
    const std::string type = s.text("Camera.type");
    DistortionModel model = DistortionModel::radial_tangential;
    if (type == "KannalaBrandt8") {
      model = DistortionModel::equidistant;
    } else if (type == "Rectified") {
      model = DistortionModel::none;
    } else if (type != "PinHole") {
      s.fail("Camera.type", "expected \"PinHole\", \"KannalaBrandt8\" or \"Rectified\", got \"" + type + "\"");
    }
    const int w = s.whole("Camera.width"), h = s.whole("Camera.height");
    rig.left = pinhole(s, "Camera1.", model, w, h);
    if (s.has("Camera2.fx")) {
      rig.right = pinhole(s, "Camera2.", model, w, h);
      const Eigen::Matrix4d T = s.matrix("Stereo.T_c1_c2", 4, 4);
      rig.X_LR = rigid_transform(T, "Stereo.T_c1_c2", s.failer());  // camera 2 in camera 1
    } else if (const std::optional<double> b = s.optional_number("Stereo.b")) {
      if (!(*b > 0)) s.fail("Stereo.b", "expected a baseline in metres > 0");
      rig.right = rig.left;
      rig.X_LR = along_x(*b);
    }
    return rig;
  }
  // ORB-SLAM2: Camera.* are the (rectified) pinhole the tracker uses; LEFT.* / RIGHT.* when
  // present are the raw cameras and the rectification that takes them there.
  rig.format = "orb-slam2";
  if (s.has("LEFT.K")) {
    rig.left = from_blocks(s, "LEFT");
    rig.left_rect = given(s, "LEFT");
    if (s.has("RIGHT.K")) {
      rig.right = from_blocks(s, "RIGHT");
      rig.right_rect = given(s, "RIGHT");
      const double b = -rig.right_rect->P(0, 3) / rig.right_rect->P(0, 0);
      if (!(b > 0)) s.fail("RIGHT.P", "expected P[0][3] = −fx·baseline < 0, got " + std::to_string(rig.right_rect->P(0, 3)));
      geometry::Posed X = geometry::Posed::Identity();
      X.linear() = rig.left_rect->R.transpose() * rig.right_rect->R;
      X.translation() = rig.left_rect->R.transpose() * Eigen::Vector3d(b, 0, 0);
      rig.X_LR = X;
    }
    return rig;
  }
  rig.left = pinhole(s, "Camera.", DistortionModel::radial_tangential, s.whole("Camera.width"), s.whole("Camera.height"));
  if (const std::optional<double> bf = s.optional_number("Camera.bf")) {
    // fx · baseline in pixels (a virtual one for RGB-D).
    if (!(*bf > 0)) s.fail("Camera.bf", "expected fx · baseline in pixels > 0");
    rig.right = rig.left;
    rig.X_LR = along_x(*bf / rig.left.fx);
  }
  return rig;
}

}  // namespace vbic::io::detail
