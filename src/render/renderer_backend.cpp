#include "vbic/render/renderer_backend.hpp"

#include "vbic/render/egl_renderer.hpp"
#include "vbic/render/osmesa_renderer.hpp"

#include <stdexcept>
#include <string>

namespace vbic::render {

std::string_view to_string(RendererBackend backend) {
  switch (backend) {
    case RendererBackend::osmesa: return "osmesa";
    case RendererBackend::egl: return "egl";
  }
  return "?";
}

RendererBackend parse_renderer_backend(std::string_view name) {
  for (const RendererBackend b : kRendererBackends) {
    if (name == to_string(b)) return b;
  }
  throw std::invalid_argument("unknown renderer backend '" + std::string(name) + "' (expected osmesa or egl)");
}

std::unique_ptr<Renderer> make_renderer(RendererBackend backend, const RendererParams& params) {
  switch (backend) {
    case RendererBackend::osmesa: return make_osmesa_renderer(params);
    case RendererBackend::egl: return make_egl_renderer(params);
  }
  throw std::invalid_argument("make_renderer: invalid backend value " + std::to_string(static_cast<int>(backend)));
}

}  // namespace vbic::render
