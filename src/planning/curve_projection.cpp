// The curve's samples cast onto the clouds, in interleaved shares per thread.
#include "vbic/planning/curve_projection.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>

namespace vbic::planning {

namespace {

void check_direction(const DirectedProjector& projector, const CurvePlane& plane, const char* which) {
  if ((projector.direction() - plane.direction.normalized()).norm() > 1e-9) {
    throw std::invalid_argument(std::string("project_curve: the ") + which +
                                " projector casts along another direction than the curve plane's");
  }
}

}  // namespace

CurveProjection project_curve(const std::vector<CurveSample>& samples, const CurvePlane& plane,
                              const DirectedProjector& primary, const DirectedProjector* fallback, int threads,
                              double max_normal_sigma_rad) {
  if (threads < 1 || threads > 256) {
    throw std::invalid_argument("project_curve: threads must be in [1, 256], got " + std::to_string(threads));
  }
  if (!(max_normal_sigma_rad > 0)) {
    throw std::invalid_argument("project_curve: max_normal_sigma_rad must be > 0 (infinity: no bound), got " +
                                std::to_string(max_normal_sigma_rad));
  }
  // A NaN σ (dp's normals, which have none) compares false: never called uncertain.
  const auto uncertain = [&](const Footpoint& f) { return f.ok() && f.normal_sigma_rad > max_normal_sigma_rad; };
  check_direction(primary, plane, "primary");
  if (fallback) check_direction(*fallback, plane, "fallback");
  CurveProjection out;
  out.theta.reserve(samples.size());
  out.starts_W.reserve(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    out.theta.push_back(samples[k].theta);
    out.starts_W.push_back(plane.to_world(samples[k].xy));
    if (!out.starts_W.back().allFinite() || !std::isfinite(samples[k].theta)) {
      throw std::invalid_argument("project_curve: curve sample " + std::to_string(k) +
                                  " is not finite in the world (origin or curve size too large?)");
    }
  }
  out.footpoints.resize(samples.size());
  std::vector<char> filled(samples.size(), 0), surer(samples.size(), 0);
  const auto project_share = [&](std::size_t first, std::size_t stride) {
    for (std::size_t k = first; k < samples.size(); k += stride) {
      Footpoint f = primary.project(out.starts_W[k]);
      if (f.status != FootpointStatus::ok && fallback) {
        Footpoint g = fallback->project(out.starts_W[k]);
        if (g.status == FootpointStatus::ok) {
          f = g;
          filled[k] = 1;
        }
      } else if (uncertain(f) && fallback) {
        Footpoint g = fallback->project(out.starts_W[k]);
        if (g.ok() && g.normal_sigma_rad < f.normal_sigma_rad) {
          f = g;
          surer[k] = 1;
        }
      }
      out.footpoints[k] = f;
    }
  };
  // Footpoints are independent and the projectors immutable, so threads share them; each takes
  // an interleaved share, so the output does not depend on the thread count.
  const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(threads), std::max<std::size_t>(samples.size(), 1));
  if (workers == 1) {
    project_share(0, 1);
  } else {
    std::vector<std::thread> pool;
    std::vector<std::exception_ptr> errors(workers);
    for (std::size_t w = 0; w < workers; ++w) {
      pool.emplace_back([&, w] {
        try {
          project_share(w, workers);
        } catch (...) {
          errors[w] = std::current_exception();
        }
      });
    }
    for (std::thread& t : pool) t.join();
    for (const std::exception_ptr& e : errors) {
      if (e) std::rethrow_exception(e);
    }
  }
  for (const char f : filled) out.from_fallback += f;
  for (const char f : surer) out.surer_from_fallback += f;
  for (const Footpoint& f : out.footpoints) out.uncertain += uncertain(f);
  return out;
}

}  // namespace vbic::planning
