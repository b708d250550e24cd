#pragma once
/// \file
/// Image sequences on disk, for mapping users' own recordings: the TUM RGB-D layout, the EuRoC
/// stereo layout and vbic's own frame folders (README "Rendered frames"), read into a list of
/// frames with their image paths; and the camera calibration YAML that goes with them.
///
/// Only the file lists are read here, not the images: a 160-frame sequence stays a few kB in
/// memory, and the caller loads (and drops) each frame's images as it goes.
///
/// Every error is a std::runtime_error naming the file and, for a malformed line, its number.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace vbic::io {

enum class SequenceFormat {
  tum_rgbd,  ///< DIR/rgb.txt, DIR/depth.txt: `timestamp path` lines, '#' comments, paths relative to DIR
  euroc,     ///< DIR/mav0/cam{0,1}/data.csv: `timestamp_ns,filename`, images in mav0/cam{0,1}/data/
  vbic,      ///< DIR/colour/NNNNNN.png, DIR/right/ or DIR/depth/, DIR/poses.txt (one line per frame)
};

/// "tum-rgbd", "euroc", "vbic".
[[nodiscard]] const char* to_string(SequenceFormat format);
/// The inverse of to_string; throws std::invalid_argument listing the formats for anything else.
[[nodiscard]] SequenceFormat parse_sequence_format(const std::string& name);

/// One frame: the colour (left) image and either the right image (stereo) or the depth image
/// (RGB-D); the other path is empty.
struct SequenceFrame {
  double timestamp_s = 0.0;
  std::filesystem::path colour;
  std::filesystem::path right;
  std::filesystem::path depth;
};

struct ImageSequence {
  SequenceFormat format = SequenceFormat::vbic;
  bool stereo = false;  ///< right images (else depth images)
  std::vector<SequenceFrame> frames;  ///< in time order, never empty
  /// Frames of the source left without a partner (no depth within the tolerance, no right image
  /// at the same time): reported so a user sees when the association dropped much.
  int unmatched = 0;
};

/// TUM RGB-D: each rgb.txt entry is associated with the nearest unused depth.txt entry within
/// `max_difference_s` as TUM's associate.py does (all candidate pairs, closest first, each image
/// used once), then sorted by the colour timestamp; the frame takes the colour timestamp.
/// Throws std::invalid_argument for a max_difference_s that is not finite and >= 0.
[[nodiscard]] ImageSequence read_tum_rgbd_sequence(const std::filesystem::path& dir, double max_difference_s = 0.02);

/// EuRoC: cam0 (left) and cam1 (right) entries with equal timestamps (ns) form a frame; without
/// cam1, cam0 and depth0 (16-bit depth PNGs, as `vbic run --record` writes for an RGB-D camera)
/// do. Raw (distorted, unrectified) images are fine: read_calibration (io/calibration.hpp)
/// reads their sensor.yaml files and perception::ImageRectifier rectifies them for the mapper.
[[nodiscard]] ImageSequence read_euroc_sequence(const std::filesystem::path& dir);

/// vbic frame folder: line k of poses.txt (comments aside) is frame k, files NNNNNN.png with
/// k in 6 digits; stereo when DIR/right/ exists, else RGB-D from DIR/depth/.
[[nodiscard]] ImageSequence read_vbic_sequence(const std::filesystem::path& dir);

/// Dispatches on `format`; std::invalid_argument for a value outside the enumeration.
[[nodiscard]] ImageSequence read_image_sequence(const std::filesystem::path& dir, SequenceFormat format);

/// A pinhole calibration of rectified images (pixels, OpenCV convention: pixel centres at
/// integers). YAML keys: fx, fy, cx, cy, width, height (required), baseline (metres),
/// depth_scale (depth PNG value per metre) and mode (as `vbic render` writes it; ignored). Any
/// other key is an error, so a misspelt one is not silently dropped.
struct CameraCalibration {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::optional<double> baseline_m;   ///< absent: none given (fine for RGB-D)
  std::optional<double> depth_scale;  ///< absent: the layout's default (default_depth_scale)
};

/// Reads and checks (one YAML document, no key repeated; numbers finite; sizes whole and
/// positive; focal lengths in (0, 1e6] px; the principal point inside the image, cx in
/// [0, width] and cy in [0, height]; depth_scale > 0; baseline >= 0, its plausibility is
/// perception::StereoCalibration::validate's job). Throws std::runtime_error naming the key and line.
[[nodiscard]] CameraCalibration read_camera_calibration(const std::filesystem::path& path);

/// The calibration of a EuRoC folder from its own sensor.yaml files (mav0/cam0, and cam1 or
/// depth0): `intrinsics: [fu, fv, cu, cv]`, `resolution: [w, h]`, `T_BS` (row-major 4 x 4
/// `data:`); the baseline is the distance between cam0 and cam1, the depth scale depth0's
/// `depth_scale_per_metre`. Only rectified pinhole images are taken: a pair that is not
/// rectified (cam1 not a pure translation along cam0's x) or non-zero distortion coefficients
/// are refused (they need undistortion and rectification first: read_calibration in
/// io/calibration.hpp reads them, with their distortion). Throws std::runtime_error naming the
/// file, the key and its line.
[[nodiscard]] CameraCalibration read_euroc_calibration(const std::filesystem::path& dir);

/// The depth_scale a layout implies when the calibration gives none: 5000 for TUM RGB-D (its
/// documented scale), 1000 for vbic folders (what `vbic render` writes by default), 0 for EuRoC
/// (no depth).
[[nodiscard]] double default_depth_scale(SequenceFormat format);

}  // namespace vbic::io
