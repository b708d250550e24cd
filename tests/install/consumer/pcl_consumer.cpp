// A PCL program using vbic through the installed package: an organized depth cloud of a wall
// (NaN where a pixel has no depth) into the planner, the footpoints back as pcl::PointNormal.
#include <vbic/pcl/cloud_adapter.hpp>
#include <vbic/planning/directed_projection.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

int main() {
  pcl::PointCloud<pcl::PointXYZ> depth(80, 60);
  for (std::uint32_t v = 0; v < depth.height; ++v) {
    for (std::uint32_t u = 0; u < depth.width; ++u) {
      pcl::PointXYZ& p = depth.at(u, v);
      if ((u + v) % 5 == 0) {
        p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
      } else {
        p = pcl::PointXYZ(1.0f, -0.2f + 0.005f * static_cast<float>(u), 1.35f + 0.005f * static_cast<float>(v));
      }
    }
  }
  const auto map = vbic::pcl_adapter::from_pcl(depth);
  const vbic::planning::DirectedProjector projector(map.cloud, Eigen::Vector3d::UnitX());
  const std::vector<Eigen::Vector3d> starts_W{{0.5, 0.0, 1.5}, {0.5, 0.05, 1.5}};
  const auto plan = vbic::pcl_adapter::to_pcl(projector.project(starts_W));
  for (const pcl::PointNormal& q : plan.points) {
    if (!(std::abs(q.x - 1.0f) < 1e-3f && q.normal_x < -0.999f)) {
      std::fprintf(stderr, "pcl consumer: footpoint (%g, %g, %g) normal x %g, expected on the wall x = 1 facing -x\n", q.x, q.y, q.z,
                   q.normal_x);
      return 1;
    }
  }
  std::printf("pcl consumer: %zu points in (%zu missing pixels dropped), %zu footpoints on the wall\n", map.cloud.size(),
              map.dropped_non_finite, plan.points.size());
  return 0;
}
