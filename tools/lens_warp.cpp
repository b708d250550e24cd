// The distorted view of a pinhole render: see lens_warp.hpp.
#include "lens_warp.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vbic::tools {

namespace {

// The lens: an undistorted normalised point (x, y) to the distorted one, as OpenCV models it.
Eigen::Vector2d distort(const io::CameraModel& c, const Eigen::Vector2d& p) {
  const std::vector<double>& k = c.coefficients;
  const auto coef = [&](std::size_t i) { return i < k.size() ? k[i] : 0.0; };
  if (c.distortion == io::DistortionModel::equidistant) {
    const double r = p.norm();
    if (r < 1e-12) return p;
    const double t = std::atan(r), t2 = t * t;
    const double td = t * (1 + t2 * (coef(0) + t2 * (coef(1) + t2 * (coef(2) + t2 * coef(3)))));
    return p * (td / r);
  }
  if (c.distortion == io::DistortionModel::none) return p;
  const double x = p.x(), y = p.y(), r2 = x * x + y * y;
  const double radial = (1 + r2 * (coef(0) + r2 * (coef(1) + r2 * coef(4)))) / (1 + r2 * (coef(5) + r2 * (coef(6) + r2 * coef(7))));
  return {x * radial + 2 * coef(2) * x * y + coef(3) * (r2 + 2 * x * x), y * radial + coef(2) * (r2 + 2 * y * y) + 2 * coef(3) * x * y};
}

// Its inverse by Newton's method (numerical Jacobian), from the distorted point itself.
Eigen::Vector2d undistort(const io::CameraModel& c, const Eigen::Vector2d& d) {
  Eigen::Vector2d p = d;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d r = distort(c, p) - d;
    if (r.norm() < 1e-13) return p;
    Eigen::Matrix2d J;
    const double h = 1e-7;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d e = Eigen::Vector2d::Zero();
      e[j] = h;
      J.col(j) = (distort(c, p + e) - distort(c, p - e)) / (2 * h);
    }
    p -= J.partialPivLu().solve(r);
  }
  if ((distort(c, p) - d).norm() > 1e-9) throw std::invalid_argument("LensWarp: the lens model cannot be inverted over the image (too strong a distortion)");
  return p;
}

}  // namespace

struct LensWarp::Impl {
  geometry::PinholeIntrinsics canvas;  // at the supersampled resolution
  int s = 1;
  cv::Mat map_x, map_y;              // s x finer distorted image → canvas
  cv::Mat depth_x, depth_y;          // distorted image → canvas (nearest)
};

LensWarp::LensWarp(const io::CameraModel& c, int supersample) : impl_(std::make_unique<Impl>()) {
  if (supersample < 1 || supersample > 4) throw std::invalid_argument("LensWarp: supersample must be 1 to 4");
  const int S = supersample;
  impl_->s = S;
  double u_min = 1e300, u_max = -1e300, v_min = 1e300, v_max = -1e300;
  std::vector<Eigen::Vector2d> rays(static_cast<std::size_t>(c.width) * static_cast<std::size_t>(c.height));
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const Eigen::Vector2d p = undistort(c, {(u - c.cx) / c.fx, (v - c.cy) / c.fy});
      rays[static_cast<std::size_t>(v) * c.width + u] = p;
      u_min = std::min(u_min, c.fx * p.x()), u_max = std::max(u_max, c.fx * p.x());
      v_min = std::min(v_min, c.fy * p.y()), v_max = std::max(v_max, c.fy * p.y());
    }
  }
  // The canvas: the same focal lengths, wide enough for every ray plus a margin of 2 px; then S
  // times finer, pixel k of the fine grid at (k - (S - 1) / 2) / S of the coarse one.
  geometry::PinholeIntrinsics K1;
  K1.fx = c.fx, K1.fy = c.fy;
  K1.cx = std::ceil(-u_min) + 3, K1.cy = std::ceil(-v_min) + 3;
  K1.width = static_cast<int>(std::ceil(K1.cx + u_max)) + 4;
  K1.height = static_cast<int>(std::ceil(K1.cy + v_max)) + 4;
  const double half = 0.5 * (S - 1);
  geometry::PinholeIntrinsics& K = impl_->canvas;
  K.fx = S * K1.fx, K.fy = S * K1.fy, K.cx = S * K1.cx + half, K.cy = S * K1.cy + half;
  K.width = S * K1.width, K.height = S * K1.height;
  cv::Mat dx(c.height, c.width, CV_32F), dy(c.height, c.width, CV_32F);
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const Eigen::Vector2d& p = rays[static_cast<std::size_t>(v) * c.width + u];
      dx.at<float>(v, u) = static_cast<float>(K.fx * p.x() + K.cx);
      dy.at<float>(v, u) = static_cast<float>(K.fy * p.y() + K.cy);
    }
  }
  impl_->depth_x = dx;
  impl_->depth_y = dy;
  if (S == 1) {
    impl_->map_x = dx;
    impl_->map_y = dy;
    return;
  }
  cv::Mat mx(S * c.height, S * c.width, CV_32F), my(S * c.height, S * c.width, CV_32F);
  for (int V = 0; V < mx.rows; ++V) {
    for (int U = 0; U < mx.cols; ++U) {
      const Eigen::Vector2d p = undistort(c, {((U - half) / S - c.cx) / c.fx, ((V - half) / S - c.cy) / c.fy});
      mx.at<float>(V, U) = static_cast<float>(K.fx * p.x() + K.cx);
      my.at<float>(V, U) = static_cast<float>(K.fy * p.y() + K.cy);
    }
  }
  impl_->map_x = mx;
  impl_->map_y = my;
}

LensWarp::~LensWarp() = default;

const geometry::PinholeIntrinsics& LensWarp::canvas() const { return impl_->canvas; }

io::RgbImage LensWarp::warp(const io::RgbImage& in) const {
  const cv::Mat src(in.height, in.width, CV_8UC3, const_cast<std::uint8_t*>(in.rgb.data()));
  io::RgbImage out{impl_->depth_x.cols, impl_->depth_x.rows, {}};
  out.rgb.resize(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) * 3);
  cv::Mat dst(out.height, out.width, CV_8UC3, out.rgb.data());
  if (impl_->s == 1) {
    cv::remap(src, dst, impl_->map_x, impl_->map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  } else {
    cv::Mat fine;
    cv::remap(src, fine, impl_->map_x, impl_->map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::resize(fine, dst, dst.size(), 0, 0, cv::INTER_AREA);
  }
  return out;
}

io::DepthImage LensWarp::warp(const io::DepthImage& in) const {
  // As a registered depth camera gives it: bilinear on smooth surfaces (the four neighbours within
  // 1 %), the nearest pixel across edges.
  io::DepthImage out{impl_->depth_x.cols, impl_->depth_x.rows, {}};
  out.depth_m.assign(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height), 0.0f);
  const auto at = [&](int u, int v) { return in.depth_m[static_cast<std::size_t>(v) * in.width + u]; };
  for (int v = 0; v < out.height; ++v) {
    for (int u = 0; u < out.width; ++u) {
      const float x = impl_->depth_x.at<float>(v, u), y = impl_->depth_y.at<float>(v, u);
      if (!(x >= 0 && y >= 0 && x < in.width - 1 && y < in.height - 1)) continue;
      const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
      const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
      const float d00 = at(x0, y0), d10 = at(x0 + 1, y0), d01 = at(x0, y0 + 1), d11 = at(x0 + 1, y0 + 1);
      const float lo = std::min(std::min(d00, d10), std::min(d01, d11)), hi = std::max(std::max(d00, d10), std::max(d01, d11));
      out.depth_m[static_cast<std::size_t>(v) * out.width + u] =
          lo > 0 && hi - lo <= 0.01f * lo ? (1 - fy) * ((1 - fx) * d00 + fx * d10) + fy * ((1 - fx) * d01 + fx * d11)
                                          : at(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
    }
  }
  return out;
}

}  // namespace vbic::tools
