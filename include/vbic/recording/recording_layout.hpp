#pragma once
/// \file
/// Where a recording keeps what: the ASL / EuRoC layout (mav0/<sensor>/data.csv with
/// `#timestamp [ns],...` rows and a sensor.yaml per sensor), so that tools which read EuRoC
/// (ORB-SLAM3, OpenVINS, evo) read its camera, IMU and ground-truth parts as they are, and
/// vbic's own streams beside them in the same style:
///
///     mav0/cam0/  data.csv, data/<t_ns>.png, sensor.yaml   left camera (colour as recorded)
///     mav0/cam1/  ...                                      right camera of a stereo pair
///     mav0/depth0/ data.csv, data/<t_ns>.png (16-bit, depth_scale per metre in sensor.yaml),
///                  data/<t_ns>.tiff (32-bit float metres, exact)   RGB-D depth
///     mav0/imu0/  data.csv (t, w_RS_S, a_RS_S), sensor.yaml
///     mav0/state_groundtruth_estimate0/data.csv            the truth (a simulator's recording)
///     mav0/mocap0/data.csv      motion capture as delivered (vbic)
///     mav0/wrench0/data.csv     the tool's force/torque sensor, in E (vbic)
///     mav0/rotors0/data.csv     rotor thrust commands (vbic)
///     mav0/plant.yaml           the vbic version, the plant's period and first step (vbic)
///
/// Timestamps are the plant's clock plus kEpochNs, so that samples taken before t = 0 (the IMU at
/// rest before take-off) stay positive. vbic's streams carry the plant period of each row and
/// every number with 17 significant digits (rotations as matrices), so that a replay gets back
/// the very bits that were recorded.

#include <cstdint>

namespace vbic::recording {

/// Added to the plant's clock (ns) in every timestamp column: 10 000 s.
inline constexpr std::int64_t kEpochNs = 10'000'000'000'000;

/// The depth PNG's units per metre (TUM RGB-D's 5000: 0.2 mm steps up to 13 m).
inline constexpr double kDepthPngScale = 5000.0;

}  // namespace vbic::recording
