#pragma once
// What the scenario file's reader and validate() share (private to src/scenario): the physical ranges
// of the keys that have one, and the checks of values derived from several keys.
#include "vbic/scenario/scenario_file.hpp"

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace vbic::scenario::detail {

// Physical ranges of the values a run cannot survive outside (docs/scenario.md lists them):
// a frame rate or a speed far out makes simulated time stop or a flight last for ever, and a
// position far out makes every duration derived from it infinite.
constexpr double kMaxPosition_m = 1000.0;   // |coordinate| of any position in W
constexpr double kMaxBoxSize_m = 100.0;
constexpr double kMaxFlight_s = 3600.0;      // take-off and scan together, estimated before take-off
constexpr double kMaxWindGust_N = 1.0e6;     // what the simulator takes (sim/world.hpp)

// The ranges of the keys that have one, shared by the parser (which names the line) and
// validate() (which names the key, for a ScenarioFile made in code).
struct Range {
  double lo, hi;
  const char* unit;
};
constexpr Range kControlRate{10, 2000, "Hz"};   // what the flight loop takes
constexpr Range kCameraRate{0.1, 100, "Hz"};    // a real camera's; each frame is rendered
constexpr Range kStandoff{0.1, 100, "m"};
constexpr Range kScanSpeed{0.01, 2, "m/s"};
constexpr Range kMaxTilt{0, 30, "deg"};          // well inside any friction cone worth sliding on
constexpr Range kMaxNormalSigma{0.01, 90, "deg"};
constexpr Range kMeshScale{1e-4, 1e4, "m per mesh unit"};  // millimetres, inches, ... up to kilometres  // autonomy::MissionCurve::max_normal_sigma_deg
constexpr Range kSlideSpeed{0.001, 1, "m/s"};
constexpr Range kMaxAccel{0.001, 10, "m/s²"};
constexpr Range kApproachSpeed{0.001, 1, "m/s"};
constexpr Range kTouchSpeed{0.0005, 0.1, "m/s"};
constexpr Range kForceRise{0.05, 30, "s"};
constexpr Range kForceFeedbackBandwidth{0.01, 20, "Hz"};  // control::ForceFeedbackParams; the contact mode is ~10 Hz
constexpr Range kForceSensorNoise{0, 100, "N"};            // sim::ForceSensorParams
constexpr Range kForceSensorBandwidth{0, 1e5, "Hz"};
constexpr Range kPlantRelative{0, 0.5, "(a fraction)"};       // sim::PlantTolerances' relative errors
constexpr Range kPlantOffset{0, 0.1, "m"};
constexpr Range kPlantTilt{0, 10, "deg"};
constexpr Range kPlantThrust{0, 1e6, "N"};
constexpr Range kPlantThrustRate{0, 1e9, "N/s"};
struct WholeRange {
  int lo, hi;
};
constexpr WholeRange kAnisotropy{1, 16};
constexpr WholeRange kImageSide{16, 8192};
constexpr WholeRange kPasses{1, 10};
constexpr WholeRange kSamples{2, 100000};
constexpr double kMaxTilt_deg = 80;
constexpr double kMaxHfov_deg = 170;
constexpr double kMaxArc_deg = 360;
constexpr double kMaxVisionLatency_s = 0.5;

// The names of the plant's presets, which the scenario file itself owns (ScenarioFile::Plant):
// the name if it is one, else std::invalid_argument naming it and the choices.
[[nodiscard]] std::string parse_plant_preset(std::string_view name);

/// The shortest text of a number, and of a vector, for messages.
[[nodiscard]] std::string shortest(double v);
[[nodiscard]] std::string vector_text(const Eigen::Vector3d& v);

/// A problem with a value derived from several keys, and the key it is most about.
struct Problem {
  std::string key;
  std::string message;
};

/// The start outside the box's footprint (plan_scan's condition), and a take-off and scan that
/// end in reasonable time.
[[nodiscard]] std::optional<Problem> flight_problem(const ScenarioFile& s);
/// The curve, its plane and what is drawn in the world, through planning's own parsers (a polyline
/// file is read): an error found only in the plan phase would come after the whole scan.
[[nodiscard]] std::optional<Problem> curve_problem(const ScenarioFile& s);
/// The plant's idle thrust below its top speed (and the robot's max_thrust_N).
[[nodiscard]] std::optional<Problem> plant_problem(const ScenarioFile& s);

}  // namespace vbic::scenario::detail
