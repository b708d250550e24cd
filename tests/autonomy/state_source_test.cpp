// The state sources' names: each parses back to itself, and anything else is refused by name.
#include "vbic/autonomy/state_source.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace vbic::autonomy {
namespace {

TEST(StateSource, HasTheScenarioFilesNames) {
  EXPECT_STREQ(to_string(StateSource::motion_capture), "mocap");
  EXPECT_STREQ(to_string(StateSource::visual), "visual");
}

TEST(StateSource, ParsesFromItsNamesOnly) {
  for (const StateSource s : {StateSource::motion_capture, StateSource::visual}) {
    EXPECT_EQ(parse_state_source(to_string(s)), s);
  }
  try {
    (void)parse_state_source("Mocap");
    ADD_FAILURE() << "accepted 'Mocap'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'Mocap' (expected mocap or visual)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vbic::autonomy
