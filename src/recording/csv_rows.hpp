#pragma once
// Private to vbic::recording: the number formats of its rows, shared by the writer and reader.

#include "vbic/recording/recording_layout.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace vbic::recording::detail {

/// 17 significant digits: strtod gives back the same double.
inline std::string exact(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

/// The timestamp column of plant period `step`.
inline std::int64_t stamp_ns(std::int64_t step, double step_s) {
  return kEpochNs + std::llround(static_cast<double>(step) * step_s * 1e9);
}

/// The period of a timestamp column (the inverse of stamp_ns for any sane period).
inline std::int64_t step_of(std::int64_t stamp_ns, double step_s) {
  return std::llround(static_cast<double>(stamp_ns - kEpochNs) * 1e-9 / step_s);
}

}  // namespace vbic::recording::detail
