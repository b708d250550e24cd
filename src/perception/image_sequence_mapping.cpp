#include "vbic/perception/image_sequence_mapping.hpp"

#include "vbic/io/image.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace vbic::perception {
namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

CameraImages load(const io::SequenceFrame& f, bool stereo, double depth_scale) {
  CameraImages im;
  im.colour = io::read_rgb_image(f.colour);
  if (stereo) {
    im.right = io::read_rgb_image(f.right);
  } else {
    im.depth = io::read_depth_png(f.depth, depth_scale);
  }
  im.timestamp_s = f.timestamp_s;
  return im;
}

// Before mapping anything: the first frame's images against the calibration, and its depth units.
void check_first_frame(const CameraImages& im, const io::SequenceFrame& f, const StereoCalibration& calib, bool stereo,
                       double depth_scale, bool check_sizes) {
  const auto size_check = [&](int w, int h, const std::filesystem::path& path) {
    if (w != calib.intrinsics.width || h != calib.intrinsics.height) {
      throw std::invalid_argument("image '" + path.string() + "' is " + std::to_string(w) + "x" + std::to_string(h) +
                                  " but the calibration says " + std::to_string(calib.intrinsics.width) + "x" +
                                  std::to_string(calib.intrinsics.height));
    }
  };
  if (check_sizes) size_check(im.colour.width, im.colour.height, f.colour);
  if (stereo) {
    if (check_sizes) size_check(im.right.width, im.right.height, f.right);
    return;
  }
  if (check_sizes) size_check(im.depth.width, im.depth.height, f.depth);
  const std::string units = check_depth_units(im.depth);
  if (!units.empty()) {
    throw std::invalid_argument("depth '" + f.depth.string() + "' read with depth_scale " + number(depth_scale) +
                                " per metre: " + units + " (set 'depth_scale' in the calibration)");
  }
}

}  // namespace

StereoCalibration sequence_calibration(const io::CameraCalibration& c, bool stereo, const std::string& source) {
  StereoCalibration calib;
  calib.intrinsics.fx = c.fx;
  calib.intrinsics.fy = c.fy;
  calib.intrinsics.cx = c.cx;
  calib.intrinsics.cy = c.cy;
  calib.intrinsics.width = c.width;
  calib.intrinsics.height = c.height;
  if (stereo) {
    if (!c.baseline_m || !(*c.baseline_m > 0)) {
      throw std::invalid_argument("calibration '" + source + "': a stereo dataset needs 'baseline' (metres, > 0)");
    }
    calib.baseline_m = *c.baseline_m;
  } else {
    calib.baseline_m = c.baseline_m && *c.baseline_m > 0 ? *c.baseline_m : kRgbdVirtualBaselinePx / c.fx;
  }
  try {
    calib.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("calibration '" + source + "': " + e.what());
  }
  return calib;
}

StereoCalibration sequence_calibration(const ImageRectifier& rectifier, bool stereo, const std::string& source) {
  StereoCalibration calib = rectifier.calibration();
  if (!stereo && !(calib.baseline_m > 0)) calib.baseline_m = kRgbdVirtualBaselinePx / calib.intrinsics.fx;
  try {
    calib.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("calibration '" + source + "': " + e.what());
  }
  return calib;
}

int feed_sequence(MappingSession& session, const io::ImageSequence& sequence, const StereoCalibration& calibration,
                  double depth_scale, int max_frames, const std::function<void(const SequenceFrameReport&)>& on_frame,
                  const ImageRectifier* rectifier) {
  if (max_frames < 0) throw std::invalid_argument("feed_sequence: max_frames must be >= 0 (0: all), got " + std::to_string(max_frames));
  if (session.frames_added() != 0) {
    throw std::invalid_argument("feed_sequence: expected a new session, got one " + std::to_string(session.frames_added()) +
                                " frame(s) were added to");
  }
  const int all = static_cast<int>(sequence.frames.size());
  const int n = max_frames > 0 ? std::min(max_frames, all) : all;
  std::vector<double> read_ms(static_cast<std::size_t>(n), 0.0);
  const auto take = [&] {
    SequenceFrameReport report;
    report.index = session.results_taken();
    report.frame = &sequence.frames[static_cast<std::size_t>(report.index)];
    report.read_ms = read_ms[static_cast<std::size_t>(report.index)];
    try {
      report.result = session.take_result();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("frame " + std::to_string(report.index) + " ('" + report.frame->colour.string() + "'): " + e.what());
    }
    if (on_frame) on_frame(report);
  };
  for (int i = 0; i < n; ++i) {
    const io::SequenceFrame& f = sequence.frames[static_cast<std::size_t>(i)];
    const auto t0 = std::chrono::steady_clock::now();
    CameraImages images = load(f, sequence.stereo, depth_scale);
    // A rectifier checks the raw images against its cameras itself (naming the image below).
    if (i == 0) check_first_frame(images, f, calibration, sequence.stereo, depth_scale, rectifier == nullptr);
    if (rectifier) {
      try {
        images = rectifier->rectify(std::move(images));
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("image '" + f.colour.string() + "': " + e.what());
      }
    }
    read_ms[static_cast<std::size_t>(i)] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    (void)session.add_frame(std::move(images));
    while (session.frames_added() - session.results_taken() > 1) take();  // one frame behind the reading
  }
  while (session.results_taken() < session.frames_added()) take();
  return n;
}

}  // namespace vbic::perception
