// Undistortion and stereo rectification with OpenCV: the rectification and the maps once, a
// cv::remap per image and frame.
#include "vbic/perception/image_rectifier.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

namespace vbic::perception {

namespace {

cv::Mat to_cv(const Eigen::MatrixXd& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c) out.at<double>(r, c) = m(r, c);
  }
  return out;
}

Eigen::MatrixXd from_cv(const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  Eigen::MatrixXd out(d.rows, d.cols);
  for (int r = 0; r < d.rows; ++r) {
    for (int c = 0; c < d.cols; ++c) out(r, c) = d.at<double>(r, c);
  }
  return out;
}

cv::Mat coefficients(const io::CameraModel& c) {
  if (c.coefficients.empty()) return cv::Mat::zeros(1, 4, CV_64F);
  cv::Mat d(1, static_cast<int>(c.coefficients.size()), CV_64F);
  for (int k = 0; k < d.cols; ++k) d.at<double>(0, k) = c.coefficients[static_cast<std::size_t>(k)];
  return d;
}

bool fisheye(const io::CameraModel& c) { return c.distortion == io::DistortionModel::equidistant; }

// The maps of one camera into its rectified view.
struct CameraMaps {
  cv::Mat x, y;
  int width = 0, height = 0;
};

CameraMaps make_maps(const io::CameraModel& c, const cv::Mat& R, const cv::Mat& P, const cv::Size& out) {
  CameraMaps m;
  m.width = c.width;
  m.height = c.height;
  if (fisheye(c)) {
    cv::fisheye::initUndistortRectifyMap(to_cv(c.K()), coefficients(c), R, P, out, CV_32FC1, m.x, m.y);
  } else {
    cv::initUndistortRectifyMap(to_cv(c.K()), coefficients(c), R, P, out, CV_32FC1, m.x, m.y);
  }
  return m;
}

// Whether every pixel on the border of the rectified image samples inside the raw one (the
// valid region of a lens is convex enough for its border to decide).
bool all_valid(const CameraMaps& m) {
  const auto inside = [&](int u, int v) {
    const float x = m.x.at<float>(v, u), y = m.y.at<float>(v, u);
    return x >= 0 && y >= 0 && x <= m.width - 1 && y <= m.height - 1;
  };
  for (int u = 0; u < m.x.cols; ++u) {
    if (!inside(u, 0) || !inside(u, m.x.rows - 1)) return false;
  }
  for (int v = 0; v < m.x.rows; ++v) {
    if (!inside(0, v) || !inside(m.x.cols - 1, v)) return false;
  }
  return true;
}

// The rectified camera of keep_focal_length: the raw focal length, centred.
cv::Mat centred_camera(const io::CameraModel& c) {
  const double f = std::min(c.fx, c.fy);
  return (cv::Mat_<double>(3, 3) << f, 0, 0.5 * (c.width - 1), 0, f, 0.5 * (c.height - 1), 0, 0, 1);
}

std::string number(double v, const char* format = "%.4g") {
  char buf[32];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// A camera model built in code is checked as a file's is (io's readers check theirs).
void check_model(const io::CameraModel& c, const char* which) {
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument(std::string("ImageRectifier: ") + which + " camera: " + what);
  };
  if (c.width < 1 || c.width > 65536 || c.height < 1 || c.height > 65536) {
    fail("width and height must be in [1, 65536] px, got " + std::to_string(c.width) + "x" + std::to_string(c.height));
  }
  if (!(std::isfinite(c.fx) && c.fx > 0 && c.fx <= 1e6 && std::isfinite(c.fy) && c.fy > 0 && c.fy <= 1e6)) {
    fail("fx and fy must be in (0, 1e6] px, got " + number(c.fx) + " and " + number(c.fy));
  }
  if (!(std::isfinite(c.cx) && std::isfinite(c.cy))) fail("cx and cy must be finite, got " + number(c.cx) + " and " + number(c.cy));
  const std::size_t n = c.coefficients.size();
  const bool count_ok = c.distortion == io::DistortionModel::none ? n == 0
                        : c.distortion == io::DistortionModel::equidistant ? n == 4
                                                                            : n == 4 || n == 5 || n == 8;
  if (!count_ok) fail(std::string(io::to_string(c.distortion)) + " distortion with " + std::to_string(n) + " coefficients");
  for (const double k : c.coefficients) {
    if (!(std::isfinite(k) && std::abs(k) <= 1e3)) fail("distortion coefficients must be finite and within ±1000, got " + number(k));
  }
}

}  // namespace

struct ImageRectifier::Impl {
  StereoCalibration calib;
  bool identity = true;
  bool stereo = false;
  Eigen::Matrix3d R_LQ = Eigen::Matrix3d::Identity();
  CameraMaps left, right;
  std::string description;
};

ImageRectifier::ImageRectifier(const io::RigCalibration& rig, CameraKind camera, const ImageRectifierParams& params)
    : impl_(std::make_unique<Impl>()) {
  if (!(params.alpha >= 0 && params.alpha <= 1)) {
    throw std::invalid_argument("ImageRectifier: alpha must be in [0, 1], got " + std::to_string(params.alpha));
  }
  Impl& s = *impl_;
  s.stereo = camera == CameraKind::stereo;
  check_model(rig.left, "left");
  if (s.stereo && rig.right) check_model(*rig.right, "right");
  if (s.stereo && rig.X_LR && !(rig.X_LR->matrix().allFinite() && rig.X_LR->translation().cwiseAbs().maxCoeff() <= 1e3)) {
    throw std::invalid_argument("ImageRectifier: X_LR (the right camera in the left's frame) must be finite, within ±1000 m");
  }
  const io::CameraModel& L = rig.left;
  const cv::Size size(L.width, L.height);
  const auto set_intrinsics = [&](const Eigen::MatrixXd& P) {
    s.calib.intrinsics.fx = P(0, 0);
    s.calib.intrinsics.fy = P(1, 1);
    s.calib.intrinsics.cx = P(0, 2);
    s.calib.intrinsics.cy = P(1, 2);
    s.calib.intrinsics.width = L.width;
    s.calib.intrinsics.height = L.height;
  };
  if (!s.stereo) {
    s.calib.baseline_m = rig.baseline_m();
    const bool given_identity = !rig.left_rect || (rig.left_rect->R.isIdentity(1e-12) && rig.left_rect->P.leftCols<3>().isApprox(L.K(), 1e-12));
    if (L.undistorted() && given_identity) {
      set_intrinsics(L.K());
      s.description = "pinhole, undistorted: images used as they are";
      return;
    }
    s.identity = false;
    cv::Mat R = cv::Mat::eye(3, 3, CV_64F), P;
    const char* how = "";
    if (rig.left_rect) {
      R = to_cv(rig.left_rect->R);
      P = to_cv(rig.left_rect->P.leftCols<3>());
      how = "with the file's rectification and projection matrices";
    } else {
      if (params.keep_focal_length) {
        P = centred_camera(L);
        s.left = make_maps(L, R, P, size);
        how = fisheye(L) ? "by cv::fisheye, at its own focal length" : "at its own focal length";
      }
      if (!params.keep_focal_length || !all_valid(s.left)) {
        if (fisheye(L)) {
          cv::fisheye::estimateNewCameraMatrixForUndistortRectify(to_cv(L.K()), coefficients(L), size, R, P, params.alpha);
          how = "by cv::fisheye";
        } else {
          P = cv::getOptimalNewCameraMatrix(to_cv(L.K()), coefficients(L), size, params.alpha, size);
          how = "at OpenCV's optimal camera matrix";
        }
      }
    }
    s.R_LQ = from_cv(R).transpose();
    set_intrinsics(from_cv(P));
    s.left = make_maps(L, R, P, size);
    s.description = std::string(io::to_string(L.distortion)) + " camera undistorted " + how + ", fx " +
                    number(L.fx, "%.1f") + " → " + number(s.calib.intrinsics.fx, "%.1f");
    return;
  }

  if (!rig.right || !rig.X_LR) {
    throw std::invalid_argument("ImageRectifier: a stereo sequence needs a calibration with two cameras (or a baseline); " +
                                (rig.files.empty() ? std::string("the calibration") : "'" + rig.files[0].string() + "'") +
                                " describes one camera");
  }
  const io::CameraModel& Rc = *rig.right;
  if (rig.rectified_pinhole()) {
    set_intrinsics(L.K());
    s.calib.baseline_m = rig.X_LR->translation().x();
    s.description = "rectified pinhole pair: images used as they are";
    return;
  }
  if (Rc.width != L.width || Rc.height != L.height) {
    throw std::invalid_argument("ImageRectifier: the right camera is " + std::to_string(Rc.width) + "x" + std::to_string(Rc.height) +
                                ", the left " + std::to_string(L.width) + "x" + std::to_string(L.height) + "; expected one size");
  }
  s.identity = false;
  cv::Mat R1, R2, P1, P2, Q;
  std::string how;
  if (rig.left_rect && rig.right_rect) {
    R1 = to_cv(rig.left_rect->R);
    R2 = to_cv(rig.right_rect->R);
    P1 = to_cv(rig.left_rect->P);
    P2 = to_cv(rig.right_rect->P);
    how = "with the file's rectification and projection matrices";
  } else {
    if (fisheye(L) != fisheye(Rc)) {
      throw std::invalid_argument(std::string("ImageRectifier: the cameras have different lens models (") + io::to_string(L.distortion) +
                                  " and " + io::to_string(Rc.distortion) + "); expected one model for both");
    }
    // OpenCV's (R, T) maps points of the left camera into the right one: the inverse of X_LR.
    const geometry::Posed X_RL = rig.X_LR->inverse();
    const cv::Mat R = to_cv(X_RL.linear()), T = to_cv(X_RL.translation());
    if (fisheye(L)) {
      cv::fisheye::stereoRectify(to_cv(L.K()), coefficients(L), to_cv(Rc.K()), coefficients(Rc), size, R, T, R1, R2, P1, P2, Q,
                                 cv::CALIB_ZERO_DISPARITY, size, params.alpha);
      how = "by cv::fisheye::stereoRectify";
    } else {
      cv::stereoRectify(to_cv(L.K()), coefficients(L), to_cv(Rc.K()), coefficients(Rc), size, R, T, R1, R2, P1, P2, Q,
                        cv::CALIB_ZERO_DISPARITY, params.alpha, size);
      how = "by cv::stereoRectify";
    }
  }
  if (params.keep_focal_length && !(rig.left_rect && rig.right_rect)) {
    // The same rectified rotations, at the raw focal length (P2 keeps the baseline's shift).
    const cv::Mat K_new = centred_camera(L);
    cv::Mat P1k = cv::Mat::zeros(3, 4, CV_64F), P2k = cv::Mat::zeros(3, 4, CV_64F);
    K_new.copyTo(P1k(cv::Rect(0, 0, 3, 3)));
    K_new.copyTo(P2k(cv::Rect(0, 0, 3, 3)));
    P2k.at<double>(0, 3) = P2.at<double>(0, 3) / P2.at<double>(0, 0) * K_new.at<double>(0, 0);
    P2k.at<double>(1, 3) = P2.at<double>(1, 3) / P2.at<double>(0, 0) * K_new.at<double>(0, 0);
    if (all_valid(make_maps(L, R1, K_new, size)) && all_valid(make_maps(Rc, R2, K_new, size))) {
      P1 = P1k;
      P2 = P2k;
      how += ", at the left camera's focal length";
    }
  }
  const Eigen::MatrixXd p1 = from_cv(P1), p2 = from_cv(P2);
  // A horizontal pair: the right camera's rectified projection shifted along u only.
  if (!(p2(0, 3) < 0) || std::abs(p2(1, 3)) > 1e-6 * std::abs(p2(0, 3)) || std::abs(p1(0, 2) - p2(0, 2)) > 1e-6 ||
      std::abs(p1(1, 2) - p2(1, 2)) > 1e-6 || std::abs(p1(0, 0) - p2(0, 0)) > 1e-6) {
    throw std::invalid_argument("ImageRectifier: the rectified pair is not horizontal with the right camera at +x (P2 = " +
                                number(p2(0, 3)) + ", " + number(p2(1, 3)) + " in its last column); expected the right camera "
                                "beside the left one, on its +x side");
  }
  s.calib.baseline_m = -p2(0, 3) / p2(0, 0);
  set_intrinsics(p1);
  s.R_LQ = from_cv(R1).transpose();
  s.left = make_maps(L, R1, P1(cv::Rect(0, 0, 3, 3)), size);
  s.right = make_maps(Rc, R2, P2(cv::Rect(0, 0, 3, 3)), size);
  const double turn_deg = Eigen::AngleAxisd(rig.X_LR->linear()).angle() * 180.0 / 3.14159265358979323846;
  s.description = std::string(io::to_string(L.distortion)) + " pair (right camera turned " + number(turn_deg, "%.2f") +
                  "°) rectified " + how + ": fx " + number(L.fx, "%.1f") + " → " + number(s.calib.intrinsics.fx, "%.1f") +
                  ", baseline " + number(s.calib.baseline_m, "%.4f") + " m";
}

ImageRectifier::~ImageRectifier() = default;
ImageRectifier::ImageRectifier(ImageRectifier&&) noexcept = default;
ImageRectifier& ImageRectifier::operator=(ImageRectifier&&) noexcept = default;

const StereoCalibration& ImageRectifier::calibration() const { return impl_->calib; }
bool ImageRectifier::identity() const { return impl_->identity; }
const Eigen::Matrix3d& ImageRectifier::R_LQ() const { return impl_->R_LQ; }
const std::string& ImageRectifier::description() const { return impl_->description; }

namespace {

void check_size(int w, int h, const CameraMaps& m, const char* what) {
  if (w != m.width || h != m.height) {
    throw std::invalid_argument(std::string("ImageRectifier: ") + what + " image is " + std::to_string(w) + "x" + std::to_string(h) +
                                ", the calibration says " + std::to_string(m.width) + "x" + std::to_string(m.height));
  }
}

io::RgbImage remap_rgb(const io::RgbImage& in, const CameraMaps& m, const char* what) {
  check_size(in.width, in.height, m, what);
  if (in.rgb.size() != static_cast<std::size_t>(in.width) * static_cast<std::size_t>(in.height) * 3) {
    throw std::invalid_argument(std::string("ImageRectifier: ") + what + " image has " + std::to_string(in.rgb.size()) +
                                " bytes, expected width · height · 3");
  }
  io::RgbImage out{m.x.cols, m.x.rows, std::vector<std::uint8_t>(static_cast<std::size_t>(m.x.cols) * static_cast<std::size_t>(m.x.rows) * 3)};
  const cv::Mat src(in.height, in.width, CV_8UC3, const_cast<std::uint8_t*>(in.rgb.data()));
  cv::Mat dst(out.height, out.width, CV_8UC3, out.rgb.data());
  cv::remap(src, dst, m.x, m.y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return out;
}

// Depth at the map's positions: bilinear where the four neighbours are all valid and agree
// within 1 % (a smooth surface: no half-pixel misregistration with the colour image), the
// nearest pixel elsewhere (an edge or a hole: depths are not blended across it).
io::DepthImage remap_depth(const io::DepthImage& in, const CameraMaps& m) {
  check_size(in.width, in.height, m, "depth");
  if (in.depth_m.size() != static_cast<std::size_t>(in.width) * static_cast<std::size_t>(in.height)) {
    throw std::invalid_argument("ImageRectifier: depth image has " + std::to_string(in.depth_m.size()) + " values, expected width · height");
  }
  io::DepthImage out{m.x.cols, m.x.rows, std::vector<float>(static_cast<std::size_t>(m.x.cols) * static_cast<std::size_t>(m.x.rows), 0.0f)};
  const auto at = [&](int u, int v) { return in.depth_m[static_cast<std::size_t>(v) * in.width + u]; };
  for (int v = 0; v < out.height; ++v) {
    for (int u = 0; u < out.width; ++u) {
      const float x = m.x.at<float>(v, u), y = m.y.at<float>(v, u);
      if (!(x >= 0 && y >= 0 && x <= in.width - 1 && y <= in.height - 1)) continue;
      const int x0 = std::min(static_cast<int>(x), in.width - 2 < 0 ? 0 : in.width - 2);
      const int y0 = std::min(static_cast<int>(y), in.height - 2 < 0 ? 0 : in.height - 2);
      const int x1 = std::min(x0 + 1, in.width - 1), y1 = std::min(y0 + 1, in.height - 1);
      const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
      const float d00 = at(x0, y0), d10 = at(x1, y0), d01 = at(x0, y1), d11 = at(x1, y1);
      const float lo = std::min(std::min(d00, d10), std::min(d01, d11)), hi = std::max(std::max(d00, d10), std::max(d01, d11));
      float d = 0.0f;
      if (lo > 0 && hi - lo <= 0.01f * lo) {
        d = (1 - fy) * ((1 - fx) * d00 + fx * d10) + fy * ((1 - fx) * d01 + fx * d11);
      } else {
        d = at(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
      }
      out.depth_m[static_cast<std::size_t>(v) * out.width + u] = d;
    }
  }
  return out;
}

}  // namespace

CameraImages ImageRectifier::rectify(CameraImages images) const {
  const Impl& s = *impl_;
  if (images.colour.empty()) throw std::invalid_argument("ImageRectifier: no colour (left) image");
  if (s.stereo && images.right.empty()) throw std::invalid_argument("ImageRectifier: no right image for a stereo calibration");
  if (!s.stereo && images.depth.empty()) throw std::invalid_argument("ImageRectifier: no depth image for an RGB-D calibration");
  if (s.identity) return images;
  images.colour = remap_rgb(images.colour, s.left, "colour (left)");
  if (s.stereo) {
    images.right = remap_rgb(images.right, s.right, "right");
  } else {
    images.depth = remap_depth(images.depth, s.left);
  }
  return images;
}

geometry::Posed ImageRectifier::to_left_camera(const geometry::Posed& X_Q0Q) const {
  geometry::Posed X_LQ = geometry::Posed::Identity();
  X_LQ.linear() = impl_->R_LQ;
  return X_LQ * X_Q0Q * X_LQ.inverse();
}

Eigen::Vector3d ImageRectifier::to_left_camera(const Eigen::Vector3d& p_Q0) const { return impl_->R_LQ * p_Q0; }

}  // namespace vbic::perception
