// What the robot is told: a valid set passes, and each kind of bad value is named.
#include "vbic/autonomy/mission_params.hpp"

#include "support/mission_params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

namespace vbic::autonomy {
namespace {

void expect_rejected(const std::function<void(MissionParams&)>& change, const std::string& field) {
  MissionParams p = testing::valid_mission_params();
  change(p);
  try {
    p.validate();
    ADD_FAILURE() << "accepted a bad " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(MissionParams, AValidSetPasses) { EXPECT_NO_THROW(testing::valid_mission_params().validate()); }

TEST(MissionParams, NamesTheFirstBadField) {
  expect_rejected([](MissionParams& p) { p.control_rate_hz = 5; }, "control_rate_hz");
  expect_rejected([](MissionParams& p) { p.gravity_mps2 = NAN; }, "gravity_mps2");
  expect_rejected([](MissionParams& p) { p.X_WB_start.linear() *= 2.0; }, "X_WB_start");
  expect_rejected([](MissionParams& p) { p.camera.X_BC.translation().x() = INFINITY; }, "camera.X_BC");
  expect_rejected([](MissionParams& p) { p.camera.rate_hz = 0; }, "camera.rate_hz");
  expect_rejected([](MissionParams& p) { p.box_size.y() = -1; }, "box_size");
  expect_rejected([](MissionParams& p) { p.curve.direction_W.setZero(); }, "curve.direction_W");
  expect_rejected([](MissionParams& p) { p.curve.samples = 1; }, "curve.samples");
  expect_rejected([](MissionParams& p) { p.curve.max_tilt_deg = 45; }, "curve.max_tilt_deg");
  expect_rejected([](MissionParams& p) { p.timing.touch_speed_mps = 0; }, "timing.touch_speed_mps");
  expect_rejected([](MissionParams& p) { p.force_end_N = -1; }, "force_end_N");
  expect_rejected([](MissionParams& p) { p.vision_latency_s = -0.1; }, "vision_latency_s");
}

TEST(MissionParams, RejectsWhatTheModulesReject) {
  MissionParams p = testing::valid_mission_params();
  p.camera.calibration.baseline_m = 61;  // millimetres
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = testing::valid_mission_params();
  p.curve.spec = planning::CurveSpec{"polyline", {}, "a.csv"};  // a polyline without its points
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = testing::valid_mission_params();
  p.tank.min_J = 2 * p.tank.initial_J;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace vbic::autonomy
