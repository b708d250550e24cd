#pragma once
/// \file
/// Choosing a Renderer backend by name, for scene files, scenarios and command lines:
/// `osmesa` (osmesa_renderer.hpp, the default while Debian 12's Mesa has it) or `egl`
/// (egl_renderer.hpp, surfaceless EGL: the one that outlives Mesa 25.1). Both draw with the
/// same OpenGL code; on a machine without a GPU both use llvmpipe and give the same images.

#include "vbic/render/renderer.hpp"

#include <array>
#include <memory>
#include <string_view>

namespace vbic::render {

enum class RendererBackend { osmesa, egl };

inline constexpr std::array<RendererBackend, 2> kRendererBackends = {RendererBackend::osmesa, RendererBackend::egl};

/// "osmesa" or "egl".
[[nodiscard]] std::string_view to_string(RendererBackend backend);

/// The backend named `name`; throws std::invalid_argument naming the value and the choices.
[[nodiscard]] RendererBackend parse_renderer_backend(std::string_view name);

/// Makes a renderer of the given backend (see make_osmesa_renderer(), make_egl_renderer() for
/// what each throws).
[[nodiscard]] std::unique_ptr<Renderer> make_renderer(RendererBackend backend, const RendererParams& params = {});

}  // namespace vbic::render
