#include "vbic/render/renderer_backend.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <limits>
#include <stdexcept>
#include <string>

namespace vbic::render {
namespace {

TEST(RendererBackend, NamesRoundTripAndUnknownNamesAreRejectedWithTheChoices) {
  for (const RendererBackend b : kRendererBackends) EXPECT_EQ(parse_renderer_backend(to_string(b)), b);
  try {
    (void)parse_renderer_backend("vulkan");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("vulkan"), std::string::npos) << what;
    EXPECT_NE(what.find("osmesa or egl"), std::string::npos) << what;
  }
  EXPECT_THROW((void)parse_renderer_backend("EGL"), std::invalid_argument);  // names are exact
}

TEST(RendererBackend, MakesARendererOfTheNamedBackend) {
  EXPECT_EQ(make_renderer(RendererBackend::osmesa)->description().rfind("OSMesa", 0), 0u);
  EXPECT_EQ(make_renderer(RendererBackend::egl)->description().rfind("EGL", 0), 0u);
}

TEST(RendererBackend, RejectsEmptyNonFiniteAndHugeInputs) {
  RendererParams bad;
  bad.max_anisotropy = std::numeric_limits<float>::quiet_NaN();
  vbic::testing::expect_all_rejected({
      {"empty name", [] { (void)parse_renderer_backend(""); }, "osmesa"},
      {"name with a NUL", [] { (void)parse_renderer_backend(std::string_view("egl\0x", 5)); }, "egl"},
      {"unknown backend value", [] { (void)make_renderer(static_cast<RendererBackend>(9)); }, "backend"},
      {"invalid params (osmesa)", [&] { (void)make_renderer(RendererBackend::osmesa, bad); }, "max_anisotropy"},
      {"invalid params (egl)", [&] { (void)make_renderer(RendererBackend::egl, bad); }, "max_anisotropy"},
  });
  EXPECT_FALSE(to_string(static_cast<RendererBackend>(9)).empty());
}

}  // namespace
}  // namespace vbic::render
