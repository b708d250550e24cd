#include "vbic/perception/stereo_calibration.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <vector>

namespace vbic::perception {
namespace {

TEST(StereoCalibration, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const geometry::PinholeIntrinsics K = geometry::PinholeIntrinsics::from_horizontal_fov(64, 48, 1.2);
  vbic::testing::expect_all_rejected({
      {"baseline NaN", [&] { StereoCalibration{K, kNaN}.validate(); }, "baseline_m"},
      {"baseline inf", [&] { StereoCalibration{K, kInf}.validate(); }, "baseline_m"},
      {"baseline 0", [&] { StereoCalibration{K, 0.0}.validate(); }, "baseline_m"},
      {"baseline 1e300", [&] { StereoCalibration{K, kHuge}.validate(); }, "baseline_m"},
      {"baseline in millimetres", [&] { StereoCalibration{K, 60.0}.validate(); }, "millimetres"},
      {"intrinsics empty", [] { StereoCalibration{geometry::PinholeIntrinsics{}, 0.05}.validate(); }, "width"},
  });
  EXPECT_NO_THROW((StereoCalibration{K, 0.05}.validate()));
  // check_depth_units reports (it does not throw) on empty, inconsistent or non-finite depth.
  EXPECT_FALSE(check_depth_units(io::DepthImage{}).empty());
  EXPECT_FALSE(check_depth_units(io::DepthImage{4, 4, std::vector<float>(3)}).empty());
  EXPECT_FALSE(check_depth_units(io::DepthImage{-2, -2, std::vector<float>(4, 1.0f)}).empty());
  EXPECT_FALSE(check_depth_units(io::DepthImage{2, 2, std::vector<float>(4, std::nanf(""))}).empty());
  EXPECT_FALSE(check_depth_units(io::DepthImage{2, 2, std::vector<float>(4, 1e30f)}).empty());
  EXPECT_TRUE(check_depth_units(io::DepthImage{2, 2, std::vector<float>(4, 1.5f)}).empty());
}

}  // namespace
}  // namespace vbic::perception
