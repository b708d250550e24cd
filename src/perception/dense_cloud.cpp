#include "vbic/perception/dense_cloud.hpp"

#include "cv_image.hpp"
#include "vbic/geometry/so3.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace vbic::perception {

void DenseCloudParams::validate() const {
  const auto fail = [](const std::string& what, double got) {
    throw std::invalid_argument("DenseCloudParams: " + what + ", got " + std::to_string(got));
  };
  if (num_disparities < 0 || num_disparities % 16 != 0) {
    fail("num_disparities must be 0 (from the calibration) or a positive multiple of 16", num_disparities);
  }
  if (block_size < 1 || block_size > 11 || block_size % 2 == 0) fail("block_size must be odd, in [1, 11]", block_size);
  if (uniqueness_ratio < 0 || uniqueness_ratio > 100) fail("uniqueness_ratio must be in [0, 100]", uniqueness_ratio);
  if (speckle_window_px < 0) fail("speckle_window_px must be >= 0", speckle_window_px);
  if (speckle_range_px < 0) fail("speckle_range_px must be >= 0", speckle_range_px);
  if (refine_half_size_px < 0 || refine_half_size_px > 10) {
    fail("refine_half_size_px must be in [0, 10]", refine_half_size_px);
  }
  if (!(min_correlation >= -1.0 && min_correlation <= 1.0)) fail("min_correlation must be in [-1, 1]", min_correlation);
  if (!(std::isfinite(min_depth_m) && min_depth_m > 0.0)) fail("min_depth_m must be finite and > 0", min_depth_m);
  if (!(std::isfinite(max_depth_m) && max_depth_m > min_depth_m)) {
    fail("max_depth_m must be finite and > min_depth_m", max_depth_m);
  }
  if (stride_px < 1) fail("stride_px must be >= 1", stride_px);
  if (!(std::isfinite(voxel_m) && voxel_m > 0.0)) fail("voxel_m must be finite and > 0", voxel_m);
  if (min_views < 1) fail("min_views must be >= 1", min_views);
}

DisparityRange DenseCloudParams::disparity_range(const StereoCalibration& calib) const {
  calib.validate();
  validate();
  // SGBM stores disparity · 16 in 16 bits, so the range must end below 2048 px; checked in
  // double first, since a tiny min_depth_m makes bf / min_depth_m too large for an int.
  constexpr double kMaxDisparity_px = 2048;
  const double lowest = std::floor(calib.bf() / max_depth_m), highest = std::ceil(calib.bf() / min_depth_m);
  const double count = num_disparities > 0 ? num_disparities : 16 * std::ceil((highest - lowest + 1) / 16);
  if (!(lowest + count <= kMaxDisparity_px)) {
    throw std::invalid_argument("DenseCloudParams: disparities up to " + std::to_string(lowest + count) +
                                " px (from f b = " + std::to_string(calib.bf()) + " px m, min_depth_m " +
                                std::to_string(min_depth_m) + ", max_depth_m " + std::to_string(max_depth_m) +
                                ", num_disparities " + std::to_string(num_disparities) +
                                "); expected fewer than 2048 (SGBM's 16-bit disparities)");
  }
  DisparityRange range;
  range.min_px = static_cast<int>(lowest);
  // +1: the block must still find the cost minimum's neighbour to fit its sub-pixel parabola.
  const int needed = static_cast<int>(highest) - range.min_px + 1;
  range.count = num_disparities > 0 ? num_disparities : 16 * ((needed + 15) / 16);
  return range;
}

namespace {

// Refines the disparity d of left pixel (u, v) by Gauss–Newton on the zero-mean SSD between the
// (2h+1)² left patch and the right patch at u − d, the right image and its u-gradient interpolated
// along the rows (rectified: the match is on the same row). Zero-mean so that a brightness offset
// between the cameras does not bias it. SGBM's own sub-pixel step is a parabola through three
// aggregated costs, which pulls disparities towards integers (pixel locking); at 1 m with b = 5 cm
// one pixel is 43 mm, so that bias alone is millimetres. Returns false when the window leaves the
// image, the iteration wanders off by more than a pixel, or the correlation at the last step is
// below `min_correlation` (blank texture, occlusion).
//
// With l' the zero-mean left patch, r, g the interpolated right patch and gradient, e = l' − (r −
// r̄) and J = de/dd = g − ḡ: Jᵀe = Σ g l' − Σ g r + n ḡ r̄ and JᵀJ = Σ g² − n ḡ², so one pass of
// five sums per iteration (plus two for the correlation) is enough.
bool refine_disparity(const cv::Mat& L, const cv::Mat& R, const cv::Mat& Rx, int u, int v, int h,
                      double min_correlation, double& d) {
  const int W = L.cols, side = 2 * h + 1, n = side * side;
  float left[21 * 21];  // h ≤ 10 (validated)
  double mean_l = 0.0;
  for (int j = 0; j < side; ++j) {
    const float* l = L.ptr<float>(v - h + j) + (u - h);
    for (int i = 0; i < side; ++i) mean_l += left[j * side + i] = l[i];
  }
  mean_l /= n;
  double sll = 0.0;
  for (int k = 0; k < n; ++k) left[k] -= static_cast<float>(mean_l), sll += double{left[k]} * left[k];
  if (!(sll > 0.0)) return false;  // blank patch
  const double d0 = d;
  for (int iteration = 0; iteration < 10; ++iteration) {
    // The same shift for the whole patch: one floor, one weight.
    const double s = u - h - d;
    const int x0 = static_cast<int>(std::floor(s));
    if (x0 < 0 || x0 + side >= W) return false;
    const float a = static_cast<float>(s - x0), b = 1.0f - a;
    // Float sums (half the cost of double here) of r minus the left mean, which keeps them small:
    // the differences below then lose nothing that matters (~1e-6 px per step).
    const float offset = static_cast<float>(mean_l);
    float sr = 0.0f, sg = 0.0f, sgl = 0.0f, sgr = 0.0f, sgg = 0.0f, slr = 0.0f, srr = 0.0f;
    for (int j = 0; j < side; ++j) {
      const float* r = R.ptr<float>(v - h + j) + x0;
      const float* g = Rx.ptr<float>(v - h + j) + x0;
      const float* l = left + j * side;
      for (int i = 0; i < side; ++i) {
        const float rv = b * r[i] + a * r[i + 1] - offset, gv = b * g[i] + a * g[i + 1];
        sr += rv, sg += gv, sgl += gv * l[i], sgr += gv * rv, sgg += gv * gv, slr += l[i] * rv, srr += rv * rv;
      }
    }
    const double mean_r = double{sr} / n, mean_g = double{sg} / n;
    const double jte = sgl - sgr + n * mean_g * mean_r, jtj = sgg - n * mean_g * mean_g;
    const double step = jtj > 1e-6 ? std::clamp(-jte / jtj, -0.5, 0.5) : 0.0;
    if (std::abs(step) < 5e-3) {
      d += step;
      const double var_r = srr - n * mean_r * mean_r;
      return var_r > 0.0 && slr / std::sqrt(sll * var_r) >= min_correlation;
    }
    d += step;
    if (std::abs(d - d0) > 1.0) return false;
  }
  return false;  // not converged in 10 steps
}

}  // namespace

std::vector<Eigen::Vector3d> stereo_points_C(const io::RgbImage& left, const io::RgbImage& right,
                                             const StereoCalibration& calib, const DenseCloudParams& params) {
  const DisparityRange range = params.disparity_range(calib);  // validates both
  detail::check_rgb(left, "stereo_points_C (left)");
  detail::check_rgb(right, "stereo_points_C (right)");
  const geometry::PinholeIntrinsics& K = calib.intrinsics;
  detail::check_image_size(K, left.width, left.height, "stereo_points_C (left)");
  detail::check_image_size(K, right.width, right.height, "stereo_points_C (right)");

  const cv::Mat grey_left = detail::to_grey(left), grey_right = detail::to_grey(right);
  const int bs = params.block_size;
  // 3-way SGBM: 3 of the 8 paths, close to the full 8-path result at a fraction of the time and
  // memory. disp12MaxDiff = 1: a left–right check that removes most occlusion mismatches.
  const cv::Ptr<cv::StereoSGBM> sgbm =
      cv::StereoSGBM::create(range.min_px, range.count, bs, 8 * bs * bs, 32 * bs * bs, 1, 63,
                             params.uniqueness_ratio, params.speckle_window_px, params.speckle_range_px,
                             cv::StereoSGBM::MODE_SGBM_3WAY);
  cv::Mat disparity16;  // CV_16S, disparity · 16; below min_px · 16 where invalid
  sgbm->compute(grey_left, grey_right, disparity16);

  cv::Mat L, R, Rx;
  const int h = params.refine_half_size_px;
  if (h > 0) {
    grey_left.convertTo(L, CV_32F);
    grey_right.convertTo(R, CV_32F);
    const cv::Mat central_difference = (cv::Mat_<float>(1, 3) << -0.5f, 0.0f, 0.5f);
    cv::filter2D(R, Rx, CV_32F, central_difference, cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
  }
  const double bf = calib.bf();
  std::vector<Eigen::Vector3d> points;
  points.reserve(static_cast<std::size_t>(K.width / params.stride_px + 1) * (K.height / params.stride_px + 1));
  for (int v = 0; v < K.height; v += params.stride_px) {
    if (h > 0 && (v - h < 0 || v + h >= K.height)) continue;
    const std::int16_t* row = disparity16.ptr<std::int16_t>(v);
    for (int u = 0; u < K.width; u += params.stride_px) {
      if (row[u] < range.min_px * 16) continue;  // SGBM marks invalid pixels below the range
      double d = row[u] / 16.0;
      if (h > 0) {
        if (u - h < 0 || u + h >= K.width) continue;
        if (!refine_disparity(L, R, Rx, u, v, h, params.min_correlation, d)) continue;
      }
      if (!(d > 0.0)) continue;
      const double Z = bf / d;
      if (Z < params.min_depth_m || Z > params.max_depth_m) continue;
      points.push_back(K.unproject(static_cast<double>(u), static_cast<double>(v), Z));
    }
  }
  return points;
}

std::vector<Eigen::Vector3d> depth_points_C(const io::DepthImage& depth, const StereoCalibration& calib,
                                            const DenseCloudParams& params) {
  params.validate();
  const geometry::PinholeIntrinsics& K = calib.intrinsics;
  K.validate();
  if (depth.empty() || depth.depth_m.size() != static_cast<std::size_t>(depth.width) * depth.height) {
    throw std::invalid_argument("depth_points_C: empty or inconsistent depth image (" + std::to_string(depth.width) +
                                " x " + std::to_string(depth.height) + ", " + std::to_string(depth.depth_m.size()) +
                                " values)");
  }
  detail::check_image_size(K, depth.width, depth.height, "depth_points_C");
  if (const std::string problem = check_depth_units(depth); !problem.empty()) {
    throw std::invalid_argument("depth_points_C: " + problem);
  }
  std::vector<Eigen::Vector3d> points;
  for (int v = 0; v < depth.height; v += params.stride_px) {
    for (int u = 0; u < depth.width; u += params.stride_px) {
      const double Z = depth.at(u, v);
      if (!std::isfinite(Z) || Z < params.min_depth_m || Z > params.max_depth_m) continue;
      points.push_back(K.unproject(static_cast<double>(u), static_cast<double>(v), Z));
    }
  }
  return points;
}

namespace {

constexpr int kIndexBits = 21;
constexpr std::int64_t kIndexOffset = std::int64_t{1} << (kIndexBits - 1);  // indices in [−2²⁰, 2²⁰)

std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
  const auto field = [](std::int64_t i) { return static_cast<std::uint64_t>(i + kIndexOffset); };
  return (field(x) << (2 * kIndexBits)) | (field(y) << kIndexBits) | field(z);
}

std::int64_t unpack(std::uint64_t key, int axis) {
  const std::uint64_t mask = (std::uint64_t{1} << kIndexBits) - 1;
  return static_cast<std::int64_t>((key >> ((2 - axis) * kIndexBits)) & mask) - kIndexOffset;
}

}  // namespace

DenseCloudBuilder::DenseCloudBuilder(const DenseCloudParams& params) : params_(params) { params_.validate(); }

void DenseCloudBuilder::add(const std::vector<Eigen::Vector3d>& points_C, const geometry::Posed& X_MC) {
  if (!geometry::is_rotation(X_MC.linear(), 1e-6) || !X_MC.translation().allFinite()) {
    throw std::invalid_argument("DenseCloudBuilder::add: X_MC must hold a rotation (orthonormal, det +1) and a "
                                "finite translation");
  }
  // Keys first, so that a bad point leaves the builder untouched.
  std::vector<std::pair<std::uint64_t, Eigen::Vector3d>> keyed;
  keyed.reserve(points_C.size());
  for (std::size_t i = 0; i < points_C.size(); ++i) {
    if (!points_C[i].allFinite()) {
      throw std::invalid_argument("DenseCloudBuilder::add: point " + std::to_string(i) + " is not finite");
    }
    const Eigen::Vector3d p_M = X_MC * points_C[i];
    const Eigen::Vector3d index = (p_M / params_.voxel_m).array().floor();
    if ((index.array().abs() >= static_cast<double>(kIndexOffset - 1)).any()) {
      throw std::invalid_argument("DenseCloudBuilder::add: point " + std::to_string(i) +
                                  " is too far from M's origin for the voxel grid (" +
                                  std::to_string(p_M.cwiseAbs().maxCoeff()) + " m)");
    }
    keyed.emplace_back(pack(static_cast<std::int64_t>(index.x()), static_cast<std::int64_t>(index.y()),
                            static_cast<std::int64_t>(index.z())),
                       p_M);
  }
  const std::uint64_t bit = std::uint64_t{1} << (views_ % 64);
  for (const auto& [key, p_M] : keyed) {
    Voxel& voxel = voxels_[key];
    voxel.sum_M += p_M;
    ++voxel.points;
    voxel.view_bits |= bit;
  }
  ++views_;
}

geometry::PointCloud DenseCloudBuilder::build() const {
  std::vector<std::pair<std::uint64_t, Eigen::Vector3d>> kept;
  kept.reserve(voxels_.size());
  for (const auto& [key, voxel] : voxels_) {
    if (params_.min_views > 1) {
      std::uint64_t bits = 0;
      const std::int64_t x = unpack(key, 0), y = unpack(key, 1), z = unpack(key, 2);
      for (std::int64_t dx = -1; dx <= 1; ++dx)
        for (std::int64_t dy = -1; dy <= 1; ++dy)
          for (std::int64_t dz = -1; dz <= 1; ++dz) {
            const auto it = voxels_.find(pack(x + dx, y + dy, z + dz));
            if (it != voxels_.end()) bits |= it->second.view_bits;
          }
      if (std::popcount(bits) < params_.min_views) continue;
    }
    kept.emplace_back(key, voxel.sum_M / voxel.points);
  }
  std::sort(kept.begin(), kept.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  geometry::PointCloud cloud;
  cloud.points.reserve(kept.size());
  for (const auto& [key, p_M] : kept) cloud.points.push_back(p_M);
  return cloud;
}

}  // namespace vbic::perception
