#include "vbic/perception/frame.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

namespace vbic::perception {
namespace {

Frame two_level_frame() {
  Frame f;
  f.timestamp_s = 1.0;
  f.level_scale = {1.0, 1.2};
  Feature stereo;
  stereo.uv = {10, 20};
  stereo.octave = 1;
  stereo.u_right = 5;
  stereo.depth_m = 1.5;
  Feature mono;
  mono.uv = {30, 40};
  f.features = {stereo, mono};
  return f;
}

TEST(Frame, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const auto with = [](auto change) {
    return [=] {
      Frame f = two_level_frame();
      change(f);
      validate(f);
    };
  };
  vbic::testing::expect_all_rejected({
      {"timestamp NaN", with([&](auto& f) { f.timestamp_s = kNaN; }), "timestamp_s"},
      {"level scale 0", with([](auto& f) { f.level_scale[1] = 0; }), "level_scale[1]"},
      {"level scale inf", with([&](auto& f) { f.level_scale[0] = kInf; }), "level_scale[0]"},
      {"uv NaN", with([&](auto& f) { f.features[1].uv.x() = kNaN; }), "feature 1"},
      {"uv 1e300 (its grid cell overflows an int)", with([&](auto& f) { f.features[0].uv.y() = kHuge; }), "feature 0"},
      {"octave beyond level_scale (read out of bounds)", with([](auto& f) { f.features[1].octave = 2; }), "octave 2"},
      {"octave -1", with([](auto& f) { f.features[0].octave = -1; }), "octave -1"},
      {"depth NaN", with([&](auto& f) { f.features[0].depth_m = kNaN; }), "depth_m"},
      {"depth -1", with([](auto& f) { f.features[1].depth_m = -1; }), "depth_m"},
      {"u_right inf", with([&](auto& f) { f.features[1].u_right = kInf; }), "u_right"},
      {"u_right 1e300 with depth", with([&](auto& f) { f.features[0].u_right = kHuge; }), "u_right"},
  });
  EXPECT_NO_THROW(validate(Frame{}));
  EXPECT_NO_THROW(validate(two_level_frame()));
  Frame no_scales = two_level_frame();
  no_scales.level_scale.clear();  // then every octave reads scale 1
  no_scales.features[0].octave = 7;
  EXPECT_NO_THROW(validate(no_scales));
  EXPECT_EQ(two_level_frame().stereo_count(), 1);
}

}  // namespace
}  // namespace vbic::perception
