#include "vbic/planning/footpoint.hpp"

#include <gtest/gtest.h>


#include <set>

namespace vbic::planning {
namespace {

TEST(Footpoint, StatusNamesAreDistinctLowerCaseWords) {
  std::set<std::string> names;
  for (auto s : {FootpointStatus::ok, FootpointStatus::miss, FootpointStatus::hole, FootpointStatus::edge,
                 FootpointStatus::grazing, FootpointStatus::too_few_points, FootpointStatus::no_convergence}) {
    const std::string n(to_string(s));
    for (char c : n) EXPECT_TRUE((c >= 'a' && c <= 'z') || c == '_') << n;
    names.insert(n);
  }
  EXPECT_EQ(names.size(), 7u);
  const Footpoint f;
  EXPECT_FALSE(f.ok());
  EXPECT_TRUE(f.p_WF.array().isNaN().all());
}

// footpoint.hpp holds plain data; its one function names every status, and a value outside the
// enumeration (a corrupt byte) gets a name too rather than undefined behaviour.
TEST(Footpoint, AStatusOutsideTheEnumerationStillHasAName) {
  EXPECT_FALSE(to_string(static_cast<FootpointStatus>(200)).empty());
  const Footpoint none;
  EXPECT_FALSE(none.ok());
  EXPECT_FALSE(none.p_WF.allFinite());
}

}  // namespace
}  // namespace vbic::planning
