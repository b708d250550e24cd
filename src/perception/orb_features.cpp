#include "vbic/perception/orb_features.hpp"

#include "cv_image.hpp"

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace vbic::perception {

namespace detail {
cv::Mat to_grey(const io::RgbImage& image) {
  check_rgb(image, "to_grey");
  // The cv::Mat header does not own the data; cvtColor writes a new matrix.
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  return grey;
}
}  // namespace detail

void OrbParams::validate() const {
  const auto fail = [](const std::string& what, double got) {
    throw std::invalid_argument("OrbParams: " + what + ", got " + std::to_string(got));
  };
  // OpenCV is asked for num_features · oversampling candidates, an int: keep the product small.
  if (num_features < 1 || num_features > 1'000'000) fail("num_features must be in [1, 1000000]", num_features);
  if (num_levels < 1 || num_levels > 16) fail("num_levels must be in [1, 16]", num_levels);
  if (!(scale_factor > 1.0 && scale_factor <= 2.0)) fail("scale_factor must be in (1, 2]", scale_factor);
  if (fast_threshold < 1 || fast_threshold > 255) fail("fast_threshold must be in [1, 255]", fast_threshold);
  if (fast_threshold_min < 1 || fast_threshold_min > fast_threshold) {
    fail("fast_threshold_min must be in [1, fast_threshold]", fast_threshold_min);
  }
  if (cell_size_px < 4) fail("cell_size_px must be >= 4", cell_size_px);
  if (oversampling < 1 || oversampling > 100) fail("oversampling must be in [1, 100]", oversampling);
  if (edge_threshold_px < 3) fail("edge_threshold_px must be >= 3", edge_threshold_px);
}

std::vector<double> level_scales(const OrbParams& params) {
  params.validate();
  std::vector<double> s(static_cast<std::size_t>(params.num_levels));
  for (int i = 0; i < params.num_levels; ++i) s[static_cast<std::size_t>(i)] = std::pow(params.scale_factor, i);
  return s;
}

namespace {

cv::Ptr<cv::ORB> make_orb(const OrbParams& p, int fast_threshold) {
  // patchSize 31 as ORB-SLAM2; the edge threshold keeps the descriptor patch inside the image.
  return cv::ORB::create(p.num_features * p.oversampling, static_cast<float>(p.scale_factor), p.num_levels,
                         p.edge_threshold_px, 0, 2, cv::ORB::HARRIS_SCORE, 31, fast_threshold);
}

}  // namespace

std::vector<Feature> extract_orb(const io::RgbImage& image, const OrbParams& params) {
  params.validate();
  return detail::extract_orb_grey(detail::to_grey(image), params);
}

namespace detail {
std::vector<Feature> extract_orb_grey(const cv::Mat& grey, const OrbParams& params) {
  const cv::Size size = grey.size();
  // Keypoints first, descriptors only for the ones kept after bucketing: the same descriptors as
  // detectAndCompute gives (OpenCV computes them on the same blurred pyramid), for a third of the
  // work.
  std::vector<cv::KeyPoint> keypoints;
  cv::Ptr<cv::ORB> orb = make_orb(params, params.fast_threshold);
  orb->detect(grey, keypoints);
  if (static_cast<int>(keypoints.size()) < params.num_features / 2) {
    orb = make_orb(params, params.fast_threshold_min);
    keypoints.clear();
    orb->detect(grey, keypoints);
  }

  // Bucket by grid cell, strongest first within a cell; then take round-robin over the cells so
  // that every textured cell contributes before any cell gives its second best.
  const int cols = (size.width + params.cell_size_px - 1) / params.cell_size_px;
  const int rows = (size.height + params.cell_size_px - 1) / params.cell_size_px;
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(cols * rows));
  for (int i = 0; i < static_cast<int>(keypoints.size()); ++i) {
    const int cx = std::clamp(static_cast<int>(keypoints[i].pt.x) / params.cell_size_px, 0, cols - 1);
    const int cy = std::clamp(static_cast<int>(keypoints[i].pt.y) / params.cell_size_px, 0, rows - 1);
    cells[static_cast<std::size_t>(cy * cols + cx)].push_back(i);
  }
  for (auto& cell : cells) {
    // Ties broken by index keep the order deterministic.
    std::sort(cell.begin(), cell.end(), [&](int a, int b) {
      if (keypoints[a].response != keypoints[b].response) return keypoints[a].response > keypoints[b].response;
      return a < b;
    });
  }
  std::vector<int> chosen;
  chosen.reserve(static_cast<std::size_t>(params.num_features));
  for (std::size_t round = 0; static_cast<int>(chosen.size()) < params.num_features; ++round) {
    bool any = false;
    for (const auto& cell : cells) {
      if (round < cell.size()) {
        any = true;
        if (static_cast<int>(chosen.size()) < params.num_features) chosen.push_back(cell[round]);
      }
    }
    if (!any) break;
  }

  // ORB::compute groups the keypoints by level (keeping their order within a level): hand them
  // over sorted by level, and map the rows back to the order chosen above.
  std::vector<int> by_level(chosen.size());
  for (std::size_t j = 0; j < by_level.size(); ++j) by_level[j] = static_cast<int>(j);
  std::stable_sort(by_level.begin(), by_level.end(), [&](int a, int b) {
    return keypoints[static_cast<std::size_t>(chosen[static_cast<std::size_t>(a)])].octave <
           keypoints[static_cast<std::size_t>(chosen[static_cast<std::size_t>(b)])].octave;
  });
  std::vector<cv::KeyPoint> kept;
  kept.reserve(chosen.size());
  for (const int j : by_level) kept.push_back(keypoints[static_cast<std::size_t>(chosen[static_cast<std::size_t>(j)])]);
  cv::Mat descriptors;
  if (!kept.empty()) orb->compute(grey, kept, descriptors);
  if (kept.size() != chosen.size() || descriptors.rows != static_cast<int>(kept.size())) {
    throw std::logic_error("extract_orb: ORB::compute dropped keypoints (" + std::to_string(chosen.size()) + " -> " +
                           std::to_string(kept.size()) + ")");
  }
  std::vector<int> row_of_chosen(chosen.size());
  for (std::size_t r = 0; r < by_level.size(); ++r) row_of_chosen[static_cast<std::size_t>(by_level[r])] = static_cast<int>(r);

  std::vector<Feature> features;
  features.reserve(kept.size());
  for (std::size_t j = 0; j < chosen.size(); ++j) {
    const int i = row_of_chosen[j];
    const cv::KeyPoint& k = kept[static_cast<std::size_t>(i)];
    Feature f;
    // OpenCV scales level-l corners by s = 1.2^l, but its pyramid maps pixel centres as
    // x_0 = (x_l + ½) s − ½; without this shift features of level 7 sit 1.3 px off.
    const double s = std::pow(params.scale_factor, k.octave);
    f.uv = {k.pt.x + 0.5 * (s - 1.0), k.pt.y + 0.5 * (s - 1.0)};
    f.octave = k.octave;
    f.angle_deg = k.angle;
    f.response = k.response;
    std::memcpy(f.descriptor.data(), descriptors.ptr<std::uint8_t>(i), f.descriptor.size());
    features.push_back(f);
  }
  return features;
}
}  // namespace detail

}  // namespace vbic::perception
