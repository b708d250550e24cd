#include "vbic/perception/front_end.hpp"

#include "cv_image.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <future>
#include <limits>
#include <stdexcept>
#include <string>

namespace vbic::perception {

void FrontEndParams::validate() const {
  orb.validate();
  const auto fail = [](const std::string& what, double got) {
    throw std::invalid_argument("FrontEndParams: " + what + ", got " + std::to_string(got));
  };
  if (!(min_depth_m > 0.0 && std::isfinite(min_depth_m))) fail("min_depth_m must be finite and > 0", min_depth_m);
  if (!(max_depth_m == 0.0 || (max_depth_m > min_depth_m && std::isfinite(max_depth_m)))) {
    fail("max_depth_m must be 0 or finite and > min_depth_m", max_depth_m);
  }
  if (max_descriptor_distance < 0 || max_descriptor_distance > 256) {
    fail("max_descriptor_distance must be in [0, 256]", max_descriptor_distance);
  }
  // Pixel indices are v ± w and u ± (L + w) in int: huge ones overflow (undefined behaviour).
  if (patch_half_size_px < 1 || patch_half_size_px > 64) fail("patch_half_size_px must be in [1, 64]", patch_half_size_px);
  if (sad_search_px < 1 || sad_search_px > 64) fail("sad_search_px must be in [1, 64]", sad_search_px);
}

namespace {

// Sum of absolute differences of the (2w+1)² patches at (uL, v) and (uR, v), each patch minus its
// centre pixel so that a brightness offset between the cameras does not matter (ORB-SLAM2).
float patch_sad(const cv::Mat& L, const cv::Mat& R, int uL, int uR, int v, int w) {
  const int cL = L.at<std::uint8_t>(v, uL), cR = R.at<std::uint8_t>(v, uR);
  int sad = 0;
  for (int dy = -w; dy <= w; ++dy) {
    const std::uint8_t* l = L.ptr<std::uint8_t>(v + dy);
    const std::uint8_t* r = R.ptr<std::uint8_t>(v + dy);
    for (int dx = -w; dx <= w; ++dx) sad += std::abs((l[uL + dx] - cL) - (r[uR + dx] - cR));
  }
  return static_cast<float>(sad);
}

// Fills u_right / depth_m of `left` from the right-image features.
void match_stereo(std::vector<Feature>& left, const std::vector<Feature>& right, const cv::Mat& grey_left,
                  const cv::Mat& grey_right, const StereoCalibration& calib, const FrontEndParams& p,
                  const std::vector<double>& scale) {
  const int H = grey_left.rows, W = grey_left.cols;
  const double bf = calib.bf();
  const double min_disparity = bf / p.max_depth(calib), max_disparity = bf / p.min_depth_m;
  // Right features by row: a feature of octave o may be matched from rows v ± 2·scale(o).
  std::vector<std::vector<int>> rows(static_cast<std::size_t>(H));
  for (int j = 0; j < static_cast<int>(right.size()); ++j) {
    const double r = 2.0 * scale[static_cast<std::size_t>(right[j].octave)];
    const int lo = std::max(0, static_cast<int>(std::floor(right[j].uv.y() - r)));
    const int hi = std::min(H - 1, static_cast<int>(std::ceil(right[j].uv.y() + r)));
    for (int y = lo; y <= hi; ++y) rows[static_cast<std::size_t>(y)].push_back(j);
  }
  const int w = p.patch_half_size_px, L = p.sad_search_px;
  std::vector<std::pair<float, int>> sads;  // (patch SAD, left index) of accepted matches
  for (int i = 0; i < static_cast<int>(left.size()); ++i) {
    Feature& f = left[static_cast<std::size_t>(i)];
    const int v = static_cast<int>(std::lround(f.uv.y()));
    if (v < 0 || v >= H) continue;
    int best = std::numeric_limits<int>::max(), best_j = -1;
    for (const int j : rows[static_cast<std::size_t>(v)]) {
      const Feature& g = right[static_cast<std::size_t>(j)];
      if (std::abs(g.octave - f.octave) > 1) continue;
      const double d = f.uv.x() - g.uv.x();
      if (d < min_disparity || d > max_disparity) continue;
      const int h = hamming_distance(f.descriptor, g.descriptor);
      if (h < best) best = h, best_j = j;
    }
    if (best_j < 0 || best > p.max_descriptor_distance) continue;
    const int uL = static_cast<int>(std::lround(f.uv.x()));
    const int uR0 = static_cast<int>(std::lround(right[static_cast<std::size_t>(best_j)].uv.x()));
    if (v - w < 0 || v + w >= H || uL - w < 0 || uL + w >= W || uR0 - L - w < 0 || uR0 + L + w >= W) continue;
    float sad_best = std::numeric_limits<float>::max();
    int s_best = 0;
    std::vector<float> sad(static_cast<std::size_t>(2 * L + 1));
    for (int s = -L; s <= L; ++s) {
      sad[static_cast<std::size_t>(s + L)] = patch_sad(grey_left, grey_right, uL, uR0 + s, v, w);
      if (sad[static_cast<std::size_t>(s + L)] < sad_best) sad_best = sad[static_cast<std::size_t>(s + L)], s_best = s;
    }
    if (s_best == -L || s_best == L) continue;  // minimum at the border: not a true minimum
    const double s1 = sad[static_cast<std::size_t>(s_best + L - 1)], s2 = sad_best,
                 s3 = sad[static_cast<std::size_t>(s_best + L + 1)];
    const double denom = 2.0 * (s1 + s3 - 2.0 * s2);
    if (!(denom > 0.0)) continue;
    const double delta = (s1 - s3) / denom;
    if (delta < -1.0 || delta > 1.0) continue;
    // The patches were centred at integer pixels; carry the left feature's fractional offset over.
    const double u_right = uR0 + s_best + delta + (f.uv.x() - uL);
    const double disparity = f.uv.x() - u_right;
    if (!(disparity >= min_disparity && disparity <= max_disparity) || !(disparity > 0.0)) continue;
    f.u_right = u_right;
    f.depth_m = bf / disparity;
    sads.emplace_back(sad_best, i);
  }
  // Drop matches whose best patch difference is far above the typical one (ORB-SLAM2's 1.5 × 1.4
  // × median, a robust 1.5 σ).
  if (sads.empty()) return;
  std::vector<float> values;
  for (const auto& s : sads) values.push_back(s.first);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2), values.end());
  const float threshold = 1.5f * 1.4f * values[values.size() / 2];
  for (const auto& [s, i] : sads) {
    if (s > threshold) {
      left[static_cast<std::size_t>(i)].u_right = -1.0;
      left[static_cast<std::size_t>(i)].depth_m = 0.0;
    }
  }
}

}  // namespace

Frame make_stereo_frame(const io::RgbImage& left, const io::RgbImage& right, const StereoCalibration& calib,
                        const FrontEndParams& params, double timestamp_s) {
  calib.validate();
  params.validate();
  detail::check_rgb(left, "make_stereo_frame (left)");
  detail::check_rgb(right, "make_stereo_frame (right)");
  detail::check_image_size(calib.intrinsics, left.width, left.height, "make_stereo_frame (left)");
  detail::check_image_size(calib.intrinsics, right.width, right.height, "make_stereo_frame (right)");
  Frame frame;
  frame.timestamp_s = timestamp_s;
  frame.level_scale = level_scales(params.orb);
  // The two images are independent: their grey conversion and ORB extraction run in two threads
  // (as ORB-SLAM2 does), each as deterministic as alone, so the frame does not depend on timing.
  cv::Mat grey_left, grey_right;
  std::vector<Feature> right_features;
  const auto right_side = [&] {
    grey_right = detail::to_grey(right);
    right_features = detail::extract_orb_grey(grey_right, params.orb);
  };
  if (params.parallel_stereo_extraction) {
    std::future<void> done = std::async(std::launch::async, right_side);
    try {
      grey_left = detail::to_grey(left);
      frame.features = detail::extract_orb_grey(grey_left, params.orb);
    } catch (...) {
      done.wait();
      throw;
    }
    done.get();  // rethrows the right side's exception, if any
  } else {
    grey_left = detail::to_grey(left);
    frame.features = detail::extract_orb_grey(grey_left, params.orb);
    right_side();
  }
  match_stereo(frame.features, right_features, grey_left, grey_right, calib, params, frame.level_scale);
  return frame;
}

Frame make_rgbd_frame(const io::RgbImage& colour, const io::DepthImage& depth, const StereoCalibration& calib,
                      const FrontEndParams& params, double timestamp_s) {
  calib.validate();
  params.validate();
  detail::check_rgb(colour, "make_rgbd_frame (colour)");
  detail::check_image_size(calib.intrinsics, colour.width, colour.height, "make_rgbd_frame (colour)");
  detail::check_image_size(calib.intrinsics, depth.width, depth.height, "make_rgbd_frame (depth)");
  if (depth.depth_m.size() != static_cast<std::size_t>(depth.width) * depth.height) {
    throw std::invalid_argument("make_rgbd_frame: depth image holds " + std::to_string(depth.depth_m.size()) +
                                " values for " + std::to_string(depth.width) + " x " + std::to_string(depth.height));
  }
  if (const std::string problem = check_depth_units(depth); !problem.empty()) {
    throw std::invalid_argument("make_rgbd_frame: " + problem);
  }
  Frame frame;
  frame.timestamp_s = timestamp_s;
  frame.level_scale = level_scales(params.orb);
  frame.features = detail::extract_orb_grey(detail::to_grey(colour), params.orb);
  const double max_depth = params.max_depth(calib);
  for (Feature& f : frame.features) {
    const int u = static_cast<int>(std::lround(f.uv.x())), v = static_cast<int>(std::lround(f.uv.y()));
    if (u < 0 || v < 0 || u >= depth.width || v >= depth.height) continue;
    const double z = depth.at(u, v);
    if (!(std::isfinite(z) && z >= params.min_depth_m && z <= max_depth)) continue;
    f.depth_m = z;
    f.u_right = f.uv.x() - calib.bf() / z;
  }
  return frame;
}

}  // namespace vbic::perception
