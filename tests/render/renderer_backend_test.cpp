#include "vbic/render/renderer_backend.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace vbic::render
