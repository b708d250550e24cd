// mission.yaml: what is written is read back to the bit, and a broken file names its key.
#include "vbic/recording/mission_file.hpp"

#include "support/mission_params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace vbic::recording {
namespace {

namespace fs = std::filesystem;

std::string text_of(const autonomy::MissionParams& p) {
  std::ostringstream out;
  write_mission_params(out, p);
  return out.str();
}

fs::path write_to(const std::string& name, const std::string& text) {
  const fs::path path = fs::temp_directory_path() / ("vbic_mission_file_" + name + ".yaml");
  std::ofstream(path) << text;
  return path;
}

TEST(MissionFile, ReadsBackEveryBit) {
  autonomy::MissionParams p = testing::valid_mission_params();
  // Values that a short decimal would not carry: thirds, an irrational rotation, a polyline.
  p.X_WB_start.linear() = Eigen::AngleAxisd(1.0 / 3.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  p.vehicle.mass_kg = 2.0 + 1.0 / 3.0;
  p.curve.spec = planning::parse_curve_spec("polyline:curve.csv");
  p.curve.polyline = {{0.0, 0.0}, {0.1 / 3.0, 0.05}, {0.2, std::sqrt(2.0) / 20.0}};
  p.curve.up_W = Eigen::Vector3d(0, 0, 1);
  p.state_source = autonomy::StateSource::visual;
  p.curve.roll_free = false;
  const std::string text = text_of(p);
  const autonomy::MissionParams q = read_mission_params(write_to("round_trip", text));
  EXPECT_EQ(text_of(q), text);
  EXPECT_EQ(q.vehicle.mass_kg, p.vehicle.mass_kg);
  EXPECT_TRUE(q.X_WB_start.matrix() == p.X_WB_start.matrix());
  EXPECT_EQ(q.curve.polyline, p.curve.polyline);
  EXPECT_EQ(q.curve.spec.kind, "polyline");
  EXPECT_EQ(q.state_source, autonomy::StateSource::visual);
  EXPECT_FALSE(q.curve.roll_free);
  ASSERT_TRUE(q.curve.up_W);
}

TEST(MissionFile, NamesAMissingOrBadKey) {
  const std::string text = text_of(testing::valid_mission_params());
  const auto expect_error = [](const std::string& name, const std::string& broken, const std::string& key) {
    try {
      (void)read_mission_params(write_to(name, broken));
      ADD_FAILURE() << "read a broken file (" << key << ")";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  std::string no_rate = text;
  no_rate.replace(no_rate.find("control_rate_hz"), 15, "control_rate_xx");
  expect_error("missing", no_rate, "control_rate_hz");
  std::string bad_source = text;
  bad_source.replace(bad_source.find("state_source: mocap"), 19, "state_source: gps  ");
  expect_error("source", bad_source, "state_source");
  std::string slow = text;
  slow.replace(slow.find("control_rate_hz: 200"), 20, "control_rate_hz: 2  ");
  expect_error("range", slow, "control_rate_hz");
  EXPECT_THROW((void)read_mission_params(fs::temp_directory_path() / "vbic_no_such_mission.yaml"), std::runtime_error);
}

}  // namespace
}  // namespace vbic::recording
