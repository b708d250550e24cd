#pragma once
/// \file
/// The surfaceless EGL backend of Renderer: the same OpenGL drawing as the OSMesa backend
/// (detail::GlScene, into its own framebuffer object) in a context made by EGL on Mesa's
/// surfaceless platform (EGL_MESA_platform_surfaceless), so no display, window or GPU is
/// needed. On a machine without a GPU, Mesa draws with llvmpipe as OSMesa does, and the images
/// are the same (tests/render/egl_renderer_test.cpp). It is the way forward: OSMesa is removed
/// from Mesa 25.1 on, EGL is not; where a GPU and its driver are present, Mesa picks it.
///
/// Threads. Each renderer owns an EGL context and a mutex: its calls run one at a time and may
/// come from any thread (the context is made current for the call and released after), and
/// unlike OSMesa's, two EGL renderers may render at the same time from two threads.
///
/// The EGL display is initialised when the first EGL renderer is made and terminated when the
/// last one is destroyed.

#include "vbic/render/renderer.hpp"

#include <memory>

namespace vbic::render {

/// Makes a surfaceless EGL renderer. Throws std::invalid_argument for invalid params and
/// std::runtime_error naming the EGL call that failed (and its error code) when no display or
/// desktop-OpenGL context can be had.
[[nodiscard]] std::unique_ptr<Renderer> make_egl_renderer(const RendererParams& params = {});

}  // namespace vbic::render
