#include "vbic/render/camera_rig.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbic::render {
namespace {

[[noreturn]] void fail(const std::string& message) { throw std::invalid_argument("CameraRigParams: " + message); }

bool finite_non_negative(double x) { return std::isfinite(x) && x >= 0.0; }

// Each sub-frame is a whole render: a few hundred already take seconds per frame.
constexpr int kMaxSubFrames = 256;

}  // namespace

void CameraRigParams::validate() const {
  validate_view(intrinsics, clip, "CameraRigParams");
  if (!(std::isfinite(baseline_m) && baseline_m > 0.0 && baseline_m <= geometry::kMaxCoordinate_m)) {
    fail("baseline_m must be in (0, 1e6] m, got " + std::to_string(baseline_m));
  }
  const DepthNoiseParams& d = depth_noise;
  if (!finite_non_negative(d.sigma_constant_m) || !finite_non_negative(d.sigma_quadratic_per_m)) {
    fail("depth noise sigmas must be finite and >= 0");
  }
  if (!(finite_non_negative(d.min_range_m) && std::isfinite(d.max_range_m) && d.max_range_m > d.min_range_m)) {
    fail("depth noise needs 0 <= min_range_m < max_range_m, got " + std::to_string(d.min_range_m) + ", " +
         std::to_string(d.max_range_m));
  }
  if (d.max_range_m > geometry::kMaxCoordinate_m) fail("depth noise max_range_m must be at most 1e6 m, got " + std::to_string(d.max_range_m));
  // Noisy depths are stored as float: their σ must leave room for a many-σ draw.
  if (!(d.sigma_at(d.max_range_m) <= geometry::kMaxCoordinate_m)) {
    fail("depth noise σ at max_range_m is " + std::to_string(d.sigma_at(d.max_range_m)) + " m; expected at most 1e6 m");
  }
  if (!finite_non_negative(image_noise.sigma)) fail("image_noise.sigma must be >= 0");
  if (motion_blur.sub_frames < 1 || motion_blur.sub_frames > kMaxSubFrames) {
    fail("motion_blur.sub_frames must be in [1, " + std::to_string(kMaxSubFrames) + "] (renders per frame), got " +
         std::to_string(motion_blur.sub_frames));
  }
  if (!finite_non_negative(motion_blur.exposure_s) || !motion_blur.V_C.allFinite()) {
    fail("motion_blur needs a finite exposure_s >= 0 and a finite twist");
  }
}

CameraRig::CameraRig(Renderer& renderer, const CameraRigParams& params)
    : renderer_(renderer), params_(params), rng_(params.seed) {
  params_.validate();
}

geometry::Posed CameraRig::right_camera_pose(const geometry::Posed& X_WC) const {
  geometry::Posed X_CR = geometry::Posed::Identity();
  X_CR.translation() = Eigen::Vector3d(params_.baseline_m, 0.0, 0.0);
  return X_WC * X_CR;
}

io::RgbImage CameraRig::render_colour(const geometry::Posed& X_WC, io::DepthImage* depth) {
  const geometry::PinholeIntrinsics& K = params_.intrinsics;
  const MotionBlurParams& blur = params_.motion_blur;
  const int n = blur.sub_frames;
  const bool blurred = n > 1 && blur.exposure_s > 0.0 && !blur.V_C.isZero();
  const RenderOutputs with_depth = depth != nullptr ? RenderOutputs::colour_and_depth : RenderOutputs::colour_only;
  if (!blurred) {
    RenderedView view = renderer_.render(K, X_WC, params_.clip, with_depth);
    if (depth != nullptr) *depth = std::move(view.depth);
    return std::move(view.colour);
  }
  // Box filter over the exposure: sub-frame k at t_k = ((k + ½)/n − ½) T. For odd n the middle
  // one is X_WC itself and gives the depth.
  std::vector<std::uint32_t> sum(3 * static_cast<std::size_t>(K.width) * K.height, 0);
  const bool middle_gives_depth = depth != nullptr && n % 2 == 1;
  for (int k = 0; k < n; ++k) {
    const double t = ((k + 0.5) / n - 0.5) * blur.exposure_s;
    const bool is_middle = middle_gives_depth && 2 * k + 1 == n;
    const geometry::Posed X_WCk = is_middle ? X_WC : geometry::Posed(X_WC * geometry::exp_se3((t * blur.V_C).eval()));
    RenderedView view = renderer_.render(K, X_WCk, params_.clip,
                                         is_middle ? RenderOutputs::colour_and_depth : RenderOutputs::colour_only);
    for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += view.colour.rgb[i];
    if (is_middle) *depth = std::move(view.depth);
  }
  if (depth != nullptr && !middle_gives_depth) {
    *depth = renderer_.render(K, X_WC, params_.clip, RenderOutputs::colour_and_depth).depth;
  }
  io::RgbImage out{K.width, K.height, std::vector<std::uint8_t>(sum.size())};
  const auto un = static_cast<std::uint32_t>(n);
  for (std::size_t i = 0; i < sum.size(); ++i) out.rgb[i] = static_cast<std::uint8_t>((sum[i] + un / 2) / un);
  return out;
}

void CameraRig::add_image_noise(io::RgbImage& image) {
  if (params_.image_noise.sigma <= 0.0) return;
  std::normal_distribution<double> noise(0.0, params_.image_noise.sigma);
  for (std::uint8_t& c : image.rgb) {
    c = static_cast<std::uint8_t>(std::clamp(std::lround(c + noise(rng_)), 0L, 255L));
  }
}

StereoFrame CameraRig::render_stereo(const geometry::Posed& X_WC, bool with_left_depth) {
  StereoFrame frame;
  frame.left = render_colour(X_WC, with_left_depth ? &frame.left_depth : nullptr);
  frame.right = render_colour(right_camera_pose(X_WC), nullptr);
  add_image_noise(frame.left);
  add_image_noise(frame.right);
  return frame;
}

RgbdFrame CameraRig::render_rgbd(const geometry::Posed& X_WC) {
  RgbdFrame frame;
  frame.colour = render_colour(X_WC, &frame.depth);
  const DepthNoiseParams& d = params_.depth_noise;
  std::normal_distribution<double> unit(0.0, 1.0);
  for (float& z : frame.depth.depth_m) {
    // Every pixel draws once, valid or not, so the noise of a pixel does not depend on others.
    const double e = unit(rng_);
    if (z <= 0.0f || z < d.min_range_m || z > d.max_range_m) {
      z = 0.0f;
      continue;
    }
    const double noisy = z + d.sigma_at(z) * e;
    z = noisy > 0.0 ? static_cast<float>(noisy) : 0.0f;
  }
  add_image_noise(frame.colour);
  return frame;
}

}  // namespace vbic::render
