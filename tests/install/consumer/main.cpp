// A program outside the vbic tree, built against the installed package: it projects a line
// onto a small plane and checks the footpoint, so linking and running are both exercised.
#include <vbic/planning/curve.hpp>
#include <vbic/planning/directed_projection.hpp>

#include <cmath>
#include <cstdio>

int main() {
  vbic::geometry::PointCloud cloud;
  for (int i = -50; i <= 50; ++i)
    for (int j = -50; j <= 50; ++j) cloud.points.emplace_back(0.004 * i, 0.004 * j, 0.1);
  const vbic::planning::DirectedProjector projector(cloud, Eigen::Vector3d(0, 0, -1));
  const auto line = vbic::planning::make_line(0.1);
  const Eigen::Vector2d xy = line->point(0.02);
  const vbic::planning::Footpoint f = projector.project(Eigen::Vector3d(xy.x(), xy.y(), 1.0));
  if (!f.ok() || std::abs(f.p_WF.z() - 0.1) > 1e-6) {
    std::fprintf(stderr, "unexpected footpoint (status %d, z %.9f)\n", static_cast<int>(f.status), f.p_WF.z());
    return 1;
  }
  std::printf("consumer: footpoint z = %.6f\n", f.p_WF.z());
  return 0;
}
