#pragma once
// One simulated mission (private to src/scenario): the simulator as the plant (world, motion
// capture, IMU, cameras rendered) flown by the robot's mission (autonomy/mission.hpp), and the
// truth beside it. As the mission's observer it logs every tick with the truth, dumps and
// writes what the run outputs, and measures each phase's products against the truth
// (mission_evaluator.hpp): the only place a mission's truth is read.
#include "mission_log.hpp"
#include "vbic/autonomy/mission.hpp"
#include "vbic/autonomy/mission_observer.hpp"
#include "vbic/autonomy/mission_params.hpp"
#include "vbic/io/triangle_mesh.hpp"
#include "vbic/render/camera_rig.hpp"
#include "vbic/render/renderer.hpp"
#include "vbic/scenario/flight_loop.hpp"
#include "vbic/scenario/mesh_ground_truth.hpp"
#include "vbic/scenario/mission.hpp"
#include "vbic/scenario/mission_evaluation.hpp"
#include "vbic/scenario/simulated_plant.hpp"
#include "vbic/sim/world.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vbic::scenario::detail {

class MissionRun final : public autonomy::MissionObserver {
 public:
  MissionRun(const ScenarioFile& scenario, const MissionOptions& options);
  MissionResult run();

  void on_phase(autonomy::MissionPhase phase) override;
  void on_tick(const autonomy::ControlRecord& record, autonomy::MissionPhase phase) override;
  void before_capture(int index) override;
  void on_capture(int index, const autonomy::FrameRecord& frame, const perception::CameraImages& images) override;
  void on_tracked(int index, const perception::TrackResult& result) override;
  void on_imu_calibrated(const autonomy::ImuBiases& biases) override;
  void on_map(const autonomy::MapProducts& map) override;
  void on_dense_extended(const geometry::PointCloud& dense_W, std::size_t added) override;
  void on_plan(const autonomy::ContactPlan& plan) override;
  void on_touch(const autonomy::ContactRecord& touch) override;
  void on_pressed(const autonomy::ContactRecord& touch) override;
  void on_report(const autonomy::PhaseReport& report) override;
  void on_progress(const std::string& line) override { say(line); }

 private:
  void say(const std::string& line) const;
  [[nodiscard]] double normal_force() const;  ///< the true contact force along the surface normal
  // The report's message with the truth's figures, where a phase has them.
  [[nodiscard]] std::string evaluated_message(const autonomy::PhaseReport& report);
  void third_person_view(const geometry::Posed& X_WB) const;

  const ScenarioFile& sc_;
  MissionOptions options_;
  autonomy::MissionParams params_;
  robot::MultirotorDescription robot_;
  io::TriangleMesh mesh_;
  std::unique_ptr<MeshGroundTruth> truth_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<render::CameraRig> rig_;
  std::unique_ptr<FlightLoop> loop_;
  SimulatedCamera camera_;  // what the plant renders at each capture

  std::vector<LogRow> log_;
  std::vector<CameraRecord> cameras_;
  std::vector<double> dumped_t_;  // frames written with --dump-every
  std::vector<geometry::Posed> dumped_X_WC_;
  std::optional<planning::InteractionTrajectory> trajectory_;
  std::size_t slide_first_row_ = 0;
  std::size_t touch_row_ = 0;
  autonomy::ContactRecord touch_;
  FootpointAccuracy plan_accuracy_;
  std::string attitude_note_;
  std::optional<geometry::Posed> X_WB_mid_slide_;
  MissionResult result_;
  std::chrono::steady_clock::time_point wall_start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_report_wall_ = wall_start_;
};

}  // namespace vbic::scenario::detail
