#include "vbic/scenario/robot_model.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>
#include <string>
#include <numbers>

namespace vbic::scenario {
namespace {

// A closed cylinder from a to b of radius r with n sides, appended to `mesh`.
void add_cylinder(io::TriangleMesh& mesh, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, int n = 16) {
  if (!((b - a).norm() > 0)) return;  // nothing to draw (a rotor or tip at the hub): no NaN axis
  const Eigen::Vector3d axis = (b - a).normalized();
  const Eigen::Vector3d u = axis.unitOrthogonal();
  const Eigen::Vector3d v = axis.cross(u);
  const int base = static_cast<int>(mesh.positions.size());
  for (int k = 0; k < n; ++k) {
    const double phi = 2 * std::numbers::pi * k / n;
    const Eigen::Vector3d offset = r * (std::cos(phi) * u + std::sin(phi) * v);
    mesh.positions.push_back((a + offset).cast<float>());
    mesh.positions.push_back((b + offset).cast<float>());
  }
  mesh.positions.push_back(a.cast<float>());
  mesh.positions.push_back(b.cast<float>());
  const int ca = base + 2 * n, cb = ca + 1;
  for (int k = 0; k < n; ++k) {
    const int i0 = base + 2 * k, i1 = base + 2 * ((k + 1) % n);
    mesh.triangles.emplace_back(i0, i1, i1 + 1);  // side, outward
    mesh.triangles.emplace_back(i0, i1 + 1, i0 + 1);
    mesh.triangles.emplace_back(ca, i1, i0);        // caps
    mesh.triangles.emplace_back(cb, i0 + 1, i1 + 1);
  }
}

void add_sphere(io::TriangleMesh& mesh, const Eigen::Vector3d& c, double r, int rings = 8, int sides = 12) {
  const int base = static_cast<int>(mesh.positions.size());
  for (int i = 0; i <= rings; ++i) {
    const double theta = std::numbers::pi * i / rings;
    for (int k = 0; k < sides; ++k) {
      const double phi = 2 * std::numbers::pi * k / sides;
      mesh.positions.push_back(
          (c + r * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)))
              .cast<float>());
    }
  }
  for (int i = 0; i < rings; ++i) {
    for (int k = 0; k < sides; ++k) {
      const int a = base + i * sides + k, b = base + i * sides + (k + 1) % sides;
      const int c2 = a + sides, d = b + sides;
      if (i > 0) mesh.triangles.emplace_back(a, c2, b);
      if (i + 1 < rings) mesh.triangles.emplace_back(b, c2, d);
    }
  }
}

}  // namespace

std::vector<io::TriangleMesh> make_robot_model(const robot::MultirotorDescription& robot) {
  robot.validate();
  // The meshes hold float positions: the parts must lie well within the coordinate bound.
  const auto reach = [](const Eigen::Vector3d& p, double r) { return p.cwiseAbs().maxCoeff() + r; };
  for (std::size_t i = 0; i < robot.rotors.size(); ++i) {
    if (reach(robot.rotors[i].p_BR, 0.2) > geometry::kMaxCoordinate_m) {
      throw std::invalid_argument("make_robot_model: rotor " + std::to_string(i) + " is beyond ±1e6 m of the body");
    }
  }
  if (reach(robot.tool.p_B_tip_centre(), 2.0 * robot.tool.tip_radius_m) > geometry::kMaxCoordinate_m) {
    throw std::invalid_argument("make_robot_model: the tool's tip is beyond ±1e6 m of the body");
  }
  io::TriangleMesh frame, rotors, tool;
  frame.diffuse_rgb = Eigen::Vector3f(0.2f, 0.2f, 0.22f);
  rotors.diffuse_rgb = Eigen::Vector3f(0.75f, 0.75f, 0.78f);
  tool.diffuse_rgb = Eigen::Vector3f(0.95f, 0.5f, 0.1f);
  add_cylinder(frame, Eigen::Vector3d(0, 0, -0.04), Eigen::Vector3d(0, 0, 0.04), 0.1, 24);  // hub
  for (const robot::Rotor& r : robot.rotors) {
    add_cylinder(frame, Eigen::Vector3d::Zero(), r.p_BR, 0.012, 8);  // arm
    // The disc spans the propeller (≈ 0.23 m for this size), thin, normal along the thrust.
    add_cylinder(rotors, r.p_BR, r.p_BR + 0.01 * r.n_B, 0.115, 24);
  }
  const Eigen::Vector3d tip = robot.tool.p_B_tip_centre();
  add_cylinder(tool, Eigen::Vector3d::Zero(), tip, 0.008, 10);
  add_sphere(tool, tip, robot.tool.tip_radius_m * 2.0);  // drawn twice its size to be seen
  return {frame, rotors, tool};
}

}  // namespace vbic::scenario
