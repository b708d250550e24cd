#pragma once
/// \file
/// Mapping an image sequence on disk (io/image_sequence.hpp) with a MappingSession, as `vbic map`
/// and Python's `vbic.map_dataset` do: the sequence's calibration file made into the mapping's,
/// the first frame checked against it, then every frame's images read and handed to the session
/// while it works on the one before.
///
///     const io::ImageSequence seq = io::read_image_sequence(dir, format);
///     const StereoCalibration calib = sequence_calibration(io::read_camera_calibration(file), seq.stereo, file);
///     MappingSession session(calib, params);
///     feed_sequence(session, seq, calib, depth_scale, 0, [](const SequenceFrameReport& r) { ... });
///     const MapperSummary summary = session.finish();
#include "vbic/io/image_sequence.hpp"
#include "vbic/perception/image_rectifier.hpp"
#include "vbic/perception/mapping_session.hpp"
#include "vbic/perception/stereo_calibration.hpp"

#include <functional>
#include <string>

namespace vbic::perception {

/// ORB-SLAM2's TUM setting, fx · b = 40 px: how much the bundle adjustment trusts RGB-D depth
/// relative to pixels when the calibration names no (virtual) baseline.
inline constexpr double kRgbdVirtualBaselinePx = 40.0;

/// The mapping's calibration from a sequence's calibration file: its intrinsics, and its
/// baseline, which a stereo sequence needs (> 0); an RGB-D one without a baseline gets the
/// virtual kRgbdVirtualBaselinePx / fx. Throws std::invalid_argument "calibration '<source>':
/// ..." for a stereo sequence without a baseline and for what StereoCalibration::validate()
/// rejects.
[[nodiscard]] StereoCalibration sequence_calibration(const io::CameraCalibration& calibration, bool stereo,
                                                     const std::string& source);

/// The mapping's calibration from a rectifier (image_rectifier.hpp) of any calibration file
/// io::read_calibration reads: the rectified pinhole camera and baseline, an RGB-D one without a
/// baseline given the virtual kRgbdVirtualBaselinePx / fx. Throws std::invalid_argument
/// "calibration '<source>': ..." for what StereoCalibration::validate() rejects.
[[nodiscard]] StereoCalibration sequence_calibration(const ImageRectifier& rectifier, bool stereo, const std::string& source);

/// One frame of feed_sequence(), with its result.
struct SequenceFrameReport {
  int index = 0;                          ///< in the sequence, from 0
  const io::SequenceFrame* frame = nullptr;  ///< its image paths (in the sequence given)
  SessionFrameResult result;
  double read_ms = 0.0;                   ///< reading its images, in the caller's thread (first frame: and checking them)
};

/// Feeds the first n frames of `sequence` (n = `max_frames` when it is > 0 and fewer, else all)
/// to `session`, a new one, in order: each frame's images are read (depth PNGs at `depth_scale`
/// values per metre) while the session works on the frame before, and `on_frame`, if given, is
/// called with each result in frame order, in the caller's thread. Before anything is fed, the
/// first frame's images are checked against `calibration` (the session's): std::invalid_argument
/// naming the image when its size differs, or when its depth does not look like metres (naming
/// the depth_scale it was read with). Returns n. Throws std::invalid_argument for max_frames < 0
/// or a session frames were added to before, std::runtime_error for an image that cannot be
/// read (naming it), and the session's std::invalid_argument for a frame prefixed with
/// "frame <i> ('<colour image>'): ". With a `rectifier`, each frame's images are undistorted and
/// rectified by it after reading (distorted, unrectified sequences: `calibration` is then the
/// rectifier's), and the first frame's sizes are checked against the raw cameras by it.
int feed_sequence(MappingSession& session, const io::ImageSequence& sequence, const StereoCalibration& calibration,
                  double depth_scale, int max_frames,
                  const std::function<void(const SequenceFrameReport&)>& on_frame = {},
                  const ImageRectifier* rectifier = nullptr);

}  // namespace vbic::perception
