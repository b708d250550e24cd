#pragma once
// Runs of consecutive triangles of a mesh ("clusters") with a bounding sphere and a cone that
// holds their normals, so that a view can skip whole runs it cannot see before they reach the
// driver: runs entirely outside the view frustum, and, where back faces are culled, runs whose
// every triangle faces away from the camera. On llvmpipe every triangle sent costs vertex
// shading, assembly and setup even when it is then culled or clipped.
//
// Runs keep the mesh's triangle order, so the triangles still drawn are drawn in the same order
// and the image is bit for bit the one drawing everything gives. Both tests are conservative
// with margins far above the driver's float error; a run they are unsure of is drawn.

#include "vbic/geometry/pinhole_camera.hpp"
#include "vbic/geometry/se3.hpp"
#include "vbic/io/triangle_mesh.hpp"
#include "vbic/render/renderer.hpp"

#include <Eigen/Core>

#include <vector>

namespace vbic::render::detail {

struct TriangleCluster {
  int first_triangle = 0;
  int triangle_count = 0;
  Eigen::Vector3d centre_T = Eigen::Vector3d::Zero();  // bounding sphere of its vertices, in the mesh frame T
  double radius = 0.0;
  // Every triangle's unit normal is within the cone's half-angle of its axis. Only meaningful
  // when `facing_known`: false if a triangle is degenerate or a sliver (its facing as the driver
  // computes it in float could differ from ours) or the normals spread too wide.
  bool facing_known = false;
  Eigen::Vector3d cone_axis_T = Eigen::Vector3d::UnitZ();
  double cone_cos = 1.0, cone_sin = 0.0;
  double min_height = 0.0;  // the smallest triangle height, metres: how well the facing is conditioned
};

/// Splits the mesh's triangles, in order, into runs of at most `max_triangles` whose normals stay
/// within ~25° of the run's first and whose vertices stay near it.
std::vector<TriangleCluster> make_triangle_clusters(const io::TriangleMesh& mesh, int max_triangles = 64);

/// True when no point of the cluster's bounding sphere is inside the view frustum of a camera
/// with intrinsics K and clip range `clip`; `centre_C` is the sphere's centre in the camera frame.
bool outside_view(const TriangleCluster& cluster, const Eigen::Vector3d& centre_C, const geometry::PinholeIntrinsics& K,
                  const ClipRange& clip);

/// True when every triangle of the cluster faces away from an eye at `eye_T` (mesh frame) by a
/// clear margin; `coordinate_scale_m` bounds the size of the coordinates the driver transforms
/// (mesh, mesh pose and camera position), which sets its float error.
bool faces_away(const TriangleCluster& cluster, const Eigen::Vector3d& eye_T, double coordinate_scale_m);

}  // namespace vbic::render::detail
