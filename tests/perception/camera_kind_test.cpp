// The camera kinds' names: each parses back to itself, and anything else is refused by name.
#include "vbic/perception/camera_kind.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace vbic::perception {
namespace {

TEST(CameraKind, ParsesEachOfItsNames) {
  for (const CameraKind k : kCameraKinds) EXPECT_EQ(parse_camera_kind(to_string(k)), k);
  EXPECT_EQ(to_string(CameraKind::stereo), "stereo");
  EXPECT_EQ(to_string(CameraKind::rgbd), "rgbd");
}

TEST(CameraKind, RefusesOtherNamesSayingWhatItTakes) {
  for (const char* bad : {"RGBD", "mono", "", "stereo "}) {
    try {
      (void)parse_camera_kind(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + std::string(bad) + "' (expected stereo or rgbd)"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace vbic::perception
