#pragma once
/// \file
/// Simulated cameras on top of a Renderer: a rectified stereo pair and an RGB-D sensor with a
/// range-dependent depth noise, optional image noise and motion blur.
///
/// Frames: the left (or only) camera C is at X_WC; the right camera R of the stereo pair is
/// X_WR = X_WC · (I, (b, 0, 0)): shifted by the baseline b along +x_C, same orientation and
/// intrinsics, so the pair is rectified and a point at depth Z has disparity u_C − u_R = fx b / Z.
///
/// Randomness: one std::mt19937_64 per rig, seeded from CameraRigParams::seed, drawn in a fixed
/// order (per frame: depth noise, then image noise of the left/colour image, then the right),
/// so the sequence of frames is the same for a seed on a given standard library.

#include "vbic/geometry/pinhole_camera.hpp"
#include "vbic/geometry/se3.hpp"
#include "vbic/io/image.hpp"
#include "vbic/render/renderer.hpp"

#include <cstdint>
#include <random>

namespace vbic::render {

/// Depth noise of an active stereo / structured-light sensor: Gaussian, σ_z = a + b z², as
/// stereo matching with a fixed disparity error gives (δz = z² δd / (f b)). The defaults
/// (a = 1 mm, b = 1 mm/m²: σ = 2 mm at 1 m, 5 mm at 2 m, 10 mm at 3 m) are of the order of
/// an Intel RealSense D435 at 640 × 480. Pixels outside [min_range_m, max_range_m] (or seeing
/// only background) read 0, as invalid.
struct DepthNoiseParams {
  double sigma_constant_m = 0.001;      ///< a (metres)
  double sigma_quadratic_per_m = 0.001; ///< b (1/metre), σ_z = a + b z²
  double min_range_m = 0.2;             ///< along z_C
  double max_range_m = 6.0;

  [[nodiscard]] double sigma_at(double z_m) const { return sigma_constant_m + sigma_quadratic_per_m * z_m * z_m; }
};

/// Additive Gaussian noise on every colour channel, in 8-bit grey levels; 0 = off (default).
struct ImageNoiseParams {
  double sigma = 0.0;
};

/// The colour image is the average of `sub_frames` renders at X_WC · exp(t V_C) for t evenly
/// spread over the exposure, centred on the frame time (so X_WC is the mid-exposure pose). V_C
/// is the camera's twist (ω; v) expressed in C, rad/s and m/s (geometry/se3.hpp). Depth is
/// rendered at X_WC, unblurred. sub_frames = 1 (default) is off.
struct MotionBlurParams {
  int sub_frames = 1;  ///< 1–256 renders per frame
  double exposure_s = 0.01;
  geometry::Twistd V_C = geometry::Twistd::Zero();
};

struct CameraRigParams {
  /// 640 × 480, 69.4° horizontal (a RealSense D435 colour camera).
  geometry::PinholeIntrinsics intrinsics = geometry::PinholeIntrinsics::from_horizontal_fov(640, 480, 1.2112585);
  ClipRange clip;
  double baseline_m = 0.05;
  DepthNoiseParams depth_noise;
  ImageNoiseParams image_noise;
  MotionBlurParams motion_blur;
  std::uint64_t seed = 1;

  /// Throws std::invalid_argument naming the first bad field: the view (validate_view), a
  /// baseline outside (0, 1e6] m, depth noise with a range beyond 1e6 m or a σ there beyond
  /// 1e6 m, negative or non-finite noise, sub_frames outside [1, 256], a non-finite blur.
  void validate() const;
};

/// Left and right colour images; `left_depth` is the exact depth of the left camera (empty when
/// render_stereo was asked for none).
struct StereoFrame {
  io::RgbImage left;
  io::RgbImage right;
  io::DepthImage left_depth;
};

/// Colour and noisy depth of the same camera (pixel-aligned); 0 marks invalid depth.
struct RgbdFrame {
  io::RgbImage colour;
  io::DepthImage depth;
};

/// Not thread-safe (it holds the random generator); uses `renderer`, which must outlive it.
class CameraRig {
 public:
  /// Throws std::invalid_argument for invalid params.
  CameraRig(Renderer& renderer, const CameraRigParams& params);

  /// The pair for a left camera at X_WC; the left depth is read back only when asked for (the
  /// colour is the same either way). Throws std::invalid_argument for a pose the renderer
  /// rejects (Renderer::render).
  [[nodiscard]] StereoFrame render_stereo(const geometry::Posed& X_WC, bool with_left_depth = true);
  [[nodiscard]] RgbdFrame render_rgbd(const geometry::Posed& X_WC);

  /// X_WR of the right camera for a left camera at X_WC.
  [[nodiscard]] geometry::Posed right_camera_pose(const geometry::Posed& X_WC) const;
  [[nodiscard]] const CameraRigParams& params() const { return params_; }

 private:
  // Colour (blurred if asked) at X_WC; depth at X_WC into *depth when it is not null.
  io::RgbImage render_colour(const geometry::Posed& X_WC, io::DepthImage* depth);
  void add_image_noise(io::RgbImage& image);

  Renderer& renderer_;
  CameraRigParams params_;
  std::mt19937_64 rng_;
};

}  // namespace vbic::render
