#pragma once
/// \file
/// The pinhole camera model shared by the renderer, the simulated sensors and the vision front
/// end: intrinsics, projection and back-projection.
///
/// Camera frame C (OpenCV convention): origin at the optical centre, x_C right, y_C down, z_C
/// forward along the optical axis; metres. Pixel coordinates (u, v): u right, v down, the
/// centre of the top-left pixel at (0, 0), so pixel (i, j) covers [i − ½, i + ½] × [j − ½, j + ½]
/// and the whole image [−½, W − ½] × [−½, H − ½].
///
/// The world W is z up. A camera at p_WC looking along world +x (level, no roll) has R_WC with
/// columns x_C = −y_W, y_C = −z_W, z_C = x_W; look_at_camera_pose() builds such poses.
///
/// Scalars: project() and unproject() are templated on the scalar of their argument (Ceres
/// Jets, AutoDiff) and validate nothing; validate() checks intrinsics where they enter.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vbic::geometry {

struct PinholeIntrinsics {
  double fx = 0.0;  ///< focal length along u, pixels
  double fy = 0.0;  ///< focal length along v, pixels
  double cx = 0.0;  ///< principal point u, pixels (pixel centres at integers)
  double cy = 0.0;  ///< principal point v, pixels
  int width = 0;    ///< pixels
  int height = 0;   ///< pixels

  /// Throws std::invalid_argument naming the first bad field: a size that is not positive, a
  /// focal length that is not finite and positive, or a principal point that is not finite.
  void validate() const {
    const auto fail = [](const std::string& what, double got) {
      throw std::invalid_argument("PinholeIntrinsics: " + what + ", got " + std::to_string(got));
    };
    if (width <= 0) fail("width must be > 0", width);
    if (height <= 0) fail("height must be > 0", height);
    if (!(std::isfinite(fx) && fx > 0.0)) fail("fx must be finite and > 0", fx);
    if (!(std::isfinite(fy) && fy > 0.0)) fail("fy must be finite and > 0", fy);
    if (!std::isfinite(cx)) fail("cx must be finite", cx);
    if (!std::isfinite(cy)) fail("cy must be finite", cy);
  }

  /// Pixel (u, v) of a point p_C in the camera frame: u = fx x/z + cx, v = fy y/z + cy.
  /// Precondition: z > 0 (points behind the camera give meaningless pixels, not an error).
  template <typename Derived>
  [[nodiscard]] Eigen::Vector2<typename Derived::Scalar> project(const Eigen::MatrixBase<Derived>& p_C) const {
    EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 3);
    using S = typename Derived::Scalar;
    const S inv_z = S(1) / p_C(2);
    return {S(fx) * p_C(0) * inv_z + S(cx), S(fy) * p_C(1) * inv_z + S(cy)};
  }

  /// The point p_C at depth Z (along z_C, not along the ray) seen at pixel (u, v).
  template <typename S>
  [[nodiscard]] Eigen::Vector3<S> unproject(const S& u, const S& v, const S& Z) const {
    return {(u - S(cx)) / S(fx) * Z, (v - S(cy)) / S(fy) * Z, Z};
  }

  /// True when (u, v) lies on the image, [−½, W − ½) × [−½, H − ½).
  template <typename S>
  [[nodiscard]] bool contains(const S& u, const S& v) const {
    return u >= S(-0.5) && v >= S(-0.5) && u < S(width - 0.5) && v < S(height - 0.5);
  }

  /// K = [fx 0 cx; 0 fy cy; 0 0 1].
  [[nodiscard]] Eigen::Matrix3d K() const {
    Eigen::Matrix3d k;
    k << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
    return k;
  }

  /// Horizontal field of view, edge to edge of the image: 2 atan(W / (2 fx)) (radians).
  [[nodiscard]] double horizontal_fov() const { return 2.0 * std::atan(0.5 * width / fx); }

  /// Square pixels, principal point at the image centre ((W − 1)/2, (H − 1)/2), and fx such that
  /// the image spans `hfov_rad` horizontally edge to edge. Throws std::invalid_argument for a
  /// non-positive size or a field of view outside (0, π).
  [[nodiscard]] static PinholeIntrinsics from_horizontal_fov(int width_px, int height_px, double hfov_rad) {
    if (!(hfov_rad > 0.0 && hfov_rad < std::numbers::pi)) {
      throw std::invalid_argument("PinholeIntrinsics::from_horizontal_fov: hfov must be in (0, pi) rad, got " +
                                  std::to_string(hfov_rad));
    }
    PinholeIntrinsics k;
    k.width = width_px;
    k.height = height_px;
    k.fx = 0.5 * width_px / std::tan(0.5 * hfov_rad);
    k.fy = k.fx;
    k.cx = 0.5 * (width_px - 1);
    k.cy = 0.5 * (height_px - 1);
    k.validate();
    return k;
  }
};

/// X_WC of a camera at p_WC whose optical axis z_C points at p_W_target, with y_C (image down)
/// as close as possible to −up_W, so the image is upright. Throws std::invalid_argument when an
/// argument is not finite, up_W is zero or so long its square overflows, the target coincides
/// with p_WC or is so far from it that the squared distance overflows (beyond ~1e154 m), or the
/// viewing direction is parallel to up_W.
[[nodiscard]] inline Eigen::Isometry3d look_at_camera_pose(const Eigen::Vector3d& p_WC,
                                                           const Eigen::Vector3d& p_W_target,
                                                           const Eigen::Vector3d& up_W = Eigen::Vector3d::UnitZ()) {
  if (!p_WC.allFinite()) throw std::invalid_argument("look_at_camera_pose: p_WC must be finite");
  if (!p_W_target.allFinite()) throw std::invalid_argument("look_at_camera_pose: p_W_target must be finite");
  if (!(up_W.allFinite() && up_W.squaredNorm() > 0.0 && std::isfinite(up_W.squaredNorm()))) {
    throw std::invalid_argument("look_at_camera_pose: up_W must be a finite, non-zero vector (its squared norm finite)");
  }
  const Eigen::Vector3d d = p_W_target - p_WC;
  if (!(d.norm() > 0.0)) throw std::invalid_argument("look_at_camera_pose: target coincides with the camera");
  if (!std::isfinite(d.squaredNorm())) {
    throw std::invalid_argument("look_at_camera_pose: camera and target are too far apart (the squared distance "
                                "overflows); expected them within ~1e154 m");
  }
  const Eigen::Vector3d z_C = d.normalized();
  const Eigen::Vector3d up_perp = up_W - up_W.dot(z_C) * z_C;
  if (!(up_perp.norm() > 1e-9 * up_W.norm())) {
    throw std::invalid_argument("look_at_camera_pose: viewing direction is parallel to up_W");
  }
  const Eigen::Vector3d y_C = -up_perp.normalized();
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear().col(0) = y_C.cross(z_C);
  X_WC.linear().col(1) = y_C;
  X_WC.linear().col(2) = z_C;
  X_WC.translation() = p_WC;
  return X_WC;
}

}  // namespace vbic::geometry
