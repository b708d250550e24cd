#pragma once
// A synthetic world for the mapper's tests: points with random descriptors, projected exactly
// into stereo frames at given poses; no images needed.

#include "vbic/perception/feature_mapper.hpp"
#include "vbic/perception/frame.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <random>
#include <vector>

namespace vbic::perception::testing {

struct SyntheticWorld {
  StereoCalibration calib{geometry::PinholeIntrinsics::from_horizontal_fov(640, 480, 1.2), 0.05};
  std::vector<Eigen::Vector3d> points;
  std::vector<Descriptor> descriptors;
  explicit SyntheticWorld(std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-0.6, 0.6);
    std::uniform_int_distribution<int> byte(0, 255);
    for (int i = 0; i < 600; ++i) {
      points.emplace_back(u(rng), 0.75 * u(rng), 1.2 + 0.1 * u(rng));
      Descriptor d;
      for (auto& x : d) x = static_cast<std::uint8_t>(byte(rng));
      descriptors.push_back(d);
    }
  }
  Frame frame(const geometry::Posed& X_WC, double t) const {
    Frame f;
    f.timestamp_s = t;
    f.level_scale = {1.0};
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d p_C = X_WC.inverse() * points[i];
      const Eigen::Vector2d uv = calib.intrinsics.project(p_C);
      if (p_C.z() < 0.1 || !calib.intrinsics.contains(uv.x(), uv.y())) continue;
      Feature feature;
      feature.uv = uv;
      feature.descriptor = descriptors[i];
      feature.depth_m = p_C.z();
      feature.u_right = uv.x() - calib.bf() / p_C.z();
      f.features.push_back(feature);
    }
    return f;
  }
};

}  // namespace vbic::perception::testing
