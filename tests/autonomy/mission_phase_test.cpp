// The phases' and statuses' names are what log.csv and metrics.json have always said.
#include "vbic/autonomy/mission_phase.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace vbic::autonomy {
namespace {

TEST(MissionPhase, NamesInFlightOrder) {
  const char* expected[] = {"", "takeoff", "scan", "mapping", "plan", "rescan", "approach", "contact", "slide", "retreat"};
  for (int k = 0; k <= static_cast<int>(MissionPhase::retreat); ++k) {
    EXPECT_STREQ(to_string(static_cast<MissionPhase>(k)), expected[k]);
  }
}

TEST(PhaseStatus, EveryStatusHasItsOwnName) {
  std::set<std::string> names;
  for (int k = 0; k <= static_cast<int>(PhaseStatus::contact_lost); ++k) names.insert(to_string(static_cast<PhaseStatus>(k)));
  EXPECT_EQ(names.size(), static_cast<std::size_t>(PhaseStatus::contact_lost) + 1);
  EXPECT_STREQ(to_string(PhaseStatus::ok), "ok");
  EXPECT_STREQ(to_string(PhaseStatus::footpoint_not_ok), "footpoint_not_ok");
  EXPECT_STREQ(to_string(PhaseStatus::infeasible), "infeasible");
  EXPECT_STREQ(to_string(PhaseStatus::contact_lost), "contact_lost");
}

}  // namespace
}  // namespace vbic::autonomy
