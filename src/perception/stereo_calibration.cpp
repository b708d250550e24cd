#include "vbic/perception/stereo_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace vbic::perception {

void StereoCalibration::validate() const {
  intrinsics.validate();
  if (!(std::isfinite(baseline_m) && baseline_m > 0.0)) {
    throw std::invalid_argument("StereoCalibration: baseline_m must be finite and > 0, got " +
                                std::to_string(baseline_m));
  }
  // A real rig is millimetres to a metre or so apart; 50 "metres" is a baseline in millimetres.
  if (baseline_m > 2.0) {
    throw std::invalid_argument("StereoCalibration: baseline_m = " + std::to_string(baseline_m) +
                                " m is implausibly large; is it in millimetres? (expected metres, 0.001-2)");
  }
  if (baseline_m < 0.001) {
    throw std::invalid_argument("StereoCalibration: baseline_m = " + std::to_string(baseline_m) +
                                " m is implausibly small; is it in kilometres, or fx*b? (expected metres, 0.001-2)");
  }
}

std::string check_depth_units(const io::DepthImage& depth) {
  // Sizes are checked positive first: (size_t)(−2) · (−2) wraps round to 4.
  if (depth.width <= 0 || depth.height <= 0 ||
      depth.depth_m.size() != static_cast<std::size_t>(depth.width) * static_cast<std::size_t>(depth.height)) {
    return "depth image is empty or inconsistent";
  }
  std::vector<float> valid;
  // Every 3rd pixel is plenty for a median and keeps this cheap per frame.
  for (std::size_t i = 0; i < depth.depth_m.size(); i += 3) {
    const float z = depth.depth_m[i];
    if (std::isfinite(z) && z > 0.0f) valid.push_back(z);
  }
  if (valid.empty()) return "depth image has no valid (finite, > 0) pixel";
  auto mid = valid.begin() + static_cast<std::ptrdiff_t>(valid.size() / 2);
  std::nth_element(valid.begin(), mid, valid.end());
  const double median = *mid;
  std::ostringstream msg;
  if (median > 50.0) {
    msg << "median depth " << median << " m is implausibly far: the depth looks like millimetres or raw sensor "
        << "units (e.g. a TUM depth PNG needs depth_scale 5000)";
  } else if (median < 0.05) {
    msg << "median depth " << median << " m is implausibly close: the depth scale looks too large "
        << "(is depth_scale in units per metre, e.g. 1000 for millimetres?)";
  }
  return msg.str();
}

}  // namespace vbic::perception
