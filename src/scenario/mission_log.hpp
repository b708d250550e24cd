#pragma once
// What a mission records while it flies, and the writers of its output files (private).

#include "vbic/perception/feature_mapper.hpp"
#include "vbic/scenario/flight_loop.hpp"
#include "vbic/scenario/mission.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace vbic::scenario::detail {

// The mission's phases in flight order; `contact` is the part of the approach after the touch.
// Their names are what log.csv and metrics.json say.
enum class Phase : unsigned char { none, takeoff, scan, mapping, plan, rescan, approach, contact, slide, retreat };

[[nodiscard]] constexpr const char* to_string(Phase phase) {
  switch (phase) {
    case Phase::none: return "";
    case Phase::takeoff: return "takeoff";
    case Phase::scan: return "scan";
    case Phase::mapping: return "mapping";
    case Phase::plan: return "plan";
    case Phase::rescan: return "rescan";
    case Phase::approach: return "approach";
    case Phase::contact: return "contact";
    case Phase::slide: return "slide";
    case Phase::retreat: return "retreat";
  }
  return "?";
}

struct LogRow {
  LoopSample sample;
  Phase phase = Phase::none;
  double normal_force_N = 0;  ///< the true contact force along the surface normal
};

struct CameraRecord {
  double time_s = 0;
  geometry::Posed X_WC_true = geometry::Posed::Identity();
  geometry::Posed X_WC_believed = geometry::Posed::Identity();  ///< from the state the controller had then
  perception::TrackingStatus status = perception::TrackingStatus::not_initialized;
};

/// log.csv: one row per control tick.
void write_log_csv(const std::filesystem::path& path, const std::vector<LogRow>& rows);
/// metrics.json: status, phases and metrics.
void write_metrics_json(const std::filesystem::path& path, const MissionResult& result, const io::ScenarioFile& scenario);

}  // namespace vbic::scenario::detail
