#pragma once
// What a mission records while it flies, and the writers of its output files (private).

#include "vbic/autonomy/mission_phase.hpp"
#include "vbic/perception/feature_mapper.hpp"
#include "vbic/scenario/flight_loop.hpp"
#include "vbic/scenario/mission.hpp"
#include "vbic/sim/plant_deviation.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace vbic::scenario::detail {

using autonomy::MissionPhase;

struct LogRow {
  LoopSample sample;
  MissionPhase phase = MissionPhase::none;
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
/// metrics.json: the vbic version that wrote it, status, phases and metrics; with a plant that is not exact, the build drawn
/// (`plant`: its scales, offsets and limits; absent for the exact plant).
void write_metrics_json(const std::filesystem::path& path, const MissionResult& result, const ScenarioFile& scenario,
                        const sim::PlantDeviation& plant);

}  // namespace vbic::scenario::detail
