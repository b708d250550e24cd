// vbic render: one view of a scene file (mono, stereo pair or RGB-D) dumped as a frame folder.
#include "commands.hpp"
#include "vbic/io/frame_folder.hpp"

#include "vbic/geometry/pinhole_camera.hpp"
#include "vbic/io/atomic_file.hpp"
#include "vbic/io/image.hpp"
#include "vbic/io/scene_file.hpp"
#include "vbic/io/triangle_mesh.hpp"
#include "vbic/render/camera_rig.hpp"
#include "vbic/render/renderer_backend.hpp"

#include <Eigen/Geometry>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbic::app {
namespace {

struct RenderOptions {
  std::string scene;
  std::string camera_pose;
  std::string look_at;
  std::string up = "0,0,1";
  bool stereo = false;
  bool rgbd = false;
  std::string out;
  int width = 640;
  int height = 480;
  double hfov_deg = 69.4;  // a RealSense D435 colour camera, as CameraRigParams
  double fx = 0, fy = 0, cx = NAN, cy = NAN;
  double baseline_m = 0.061;  // the paper's simulated stereo pair
  double near_m = 0.05, far_m = 50.0;
  double image_noise = 0.0;
  std::uint64_t seed = 1;
  double depth_units_per_metre = 1000.0;
  float max_anisotropy = render::RendererParams{}.max_anisotropy;
  std::string backend = "osmesa";
};

// Comma-separated finite numbers, as many as one of `counts`; the message names the option.
std::vector<double> parse_numbers(const std::string& text, const std::string& option, std::vector<std::size_t> counts,
                                  const std::string& expected) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < part.size() && std::isspace(static_cast<unsigned char>(part[used]))) ++used;
    if (used == 0 || used != part.size() || !std::isfinite(v)) {
      throw std::invalid_argument(option + ": '" + part + "' is not a finite number (expected " + expected + ")");
    }
    values.push_back(v);
  }
  const bool trailing_comma = !text.empty() && text.back() == ',';
  bool count_ok = false;
  for (const std::size_t n : counts) count_ok = count_ok || values.size() == n;
  if (!count_ok || trailing_comma) {
    throw std::invalid_argument(option + ": expected " + expected + ", got '" + text + "'");
  }
  return values;
}

Eigen::Vector3d vector3(const std::vector<double>& v, std::size_t first = 0) {
  return {v[first], v[first + 1], v[first + 2]};
}

// X_WC from --camera-pose (x,y,z,qw,qx,qy,qz) or from --camera-pose x,y,z plus --look-at.
geometry::Posed camera_pose(const RenderOptions& o) {
  if (!o.look_at.empty()) {
    const auto p = parse_numbers(o.camera_pose, "--camera-pose", {3}, "x,y,z when --look-at is given");
    const auto target = parse_numbers(o.look_at, "--look-at", {3}, "x,y,z");
    const auto up = parse_numbers(o.up, "--up", {3}, "x,y,z");
    try {
      return geometry::look_at_camera_pose(vector3(p), vector3(target), vector3(up));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--look-at: ") + e.what());
    }
  }
  const auto v = parse_numbers(o.camera_pose, "--camera-pose", {7}, "x,y,z,qw,qx,qy,qz (or x,y,z with --look-at)");
  Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  // The scene file's tolerance: close to unit is normalised, anything else is a typo.
  if (std::abs(q.norm() - 1.0) > 1e-3) {
    throw std::invalid_argument("--camera-pose: quaternion (qw,qx,qy,qz) must be unit, got norm " +
                                std::to_string(q.norm()));
  }
  q.normalize();
  return geometry::make_pose(q.toRotationMatrix(), vector3(v));
}

geometry::PinholeIntrinsics intrinsics(const RenderOptions& o) {
  geometry::PinholeIntrinsics K;
  if (o.fx > 0) {
    K.width = o.width;
    K.height = o.height;
    K.fx = o.fx;
    K.fy = o.fy > 0 ? o.fy : o.fx;
    K.cx = std::isnan(o.cx) ? 0.5 * (o.width - 1) : o.cx;
    K.cy = std::isnan(o.cy) ? 0.5 * (o.height - 1) : o.cy;
    K.validate();
    return K;
  }
  K = geometry::PinholeIntrinsics::from_horizontal_fov(o.width, o.height, o.hfov_deg * std::numbers::pi / 180.0);
  if (!std::isnan(o.cx)) K.cx = o.cx;
  if (!std::isnan(o.cy)) K.cy = o.cy;
  return K;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// The frame folder layout of README.md "Rendered frames"; frame 0 at t = 0. Images first, the
// pose and calibration last, so a folder with camera.yaml holds complete frames.
void write_frame_folder(const std::filesystem::path& dir, const io::RgbImage& colour, const io::RgbImage* right,
                        const io::DepthImage& depth, const geometry::Posed& X_WC,
                        const geometry::PinholeIntrinsics& K, double baseline_m, double depth_units_per_metre,
                        const char* mode) {
  const std::string frame = io::frame_file_name(0);
  for (const char* sub : {"colour", "depth", "right"}) {
    if (std::string(sub) != "right" || right != nullptr) std::filesystem::create_directories(dir / sub);
  }
  io::write_rgb_png(dir / "colour" / frame, colour);
  if (right != nullptr) io::write_rgb_png(dir / "right" / frame, *right);
  io::write_depth_png(dir / "depth" / frame, depth, depth_units_per_metre);
  io::write_tum_poses(dir / "poses.txt", {0.0}, {X_WC});
  io::write_camera_yaml(dir / "camera.yaml", {K, baseline_m, depth_units_per_metre, mode});
}

int run_render(const RenderOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  // Everything that can be wrong with the input is found before anything is written.
  const geometry::Posed X_WC = camera_pose(o);
  const geometry::PinholeIntrinsics K = intrinsics(o);
  if (!(o.far_m > o.near_m)) {
    throw std::invalid_argument("--far: must be greater than --near (" + number(o.near_m) + " m), got " +
                                number(o.far_m) + " m");
  }
  if (65535.0 / o.depth_units_per_metre < 0.1) {
    throw std::invalid_argument("--depth-units-per-metre: " + number(o.depth_units_per_metre) +
                                " leaves under 0.1 m of range in a 16-bit PNG");
  }
  const io::SceneDescription scene = io::load_scene_file(o.scene);

  render::RendererParams params;
  params.max_anisotropy = o.max_anisotropy;
  params.background_rgb = scene.background_rgb;
  params.light.direction_W = scene.light.direction_W;
  params.light.ambient_rgb = Eigen::Vector3f::Constant(static_cast<float>(scene.light.ambient));
  params.light.diffuse_rgb = Eigen::Vector3f::Constant(static_cast<float>(scene.light.diffuse));
  const std::unique_ptr<render::Renderer> renderer = render::make_renderer(render::parse_renderer_backend(o.backend), params);
  std::size_t triangles = 0;
  for (const io::SceneTarget& target : scene.targets) {
    const io::TriangleMesh mesh = io::load_mesh(target.mesh);
    triangles += mesh.triangles.size();
    (void)renderer->add_mesh(mesh, target.X_WT);
  }
  const auto t_loaded = std::chrono::steady_clock::now();

  render::CameraRigParams rig_params;
  rig_params.intrinsics = K;
  rig_params.clip = {o.near_m, o.far_m};
  rig_params.baseline_m = o.baseline_m;
  rig_params.image_noise.sigma = o.image_noise;
  rig_params.seed = o.seed;
  render::CameraRig rig(*renderer, rig_params);

  io::RgbImage colour, right;
  io::DepthImage depth;
  const char* mode = o.stereo ? "stereo" : o.rgbd ? "rgbd" : "mono";
  if (o.stereo) {
    render::StereoFrame f = rig.render_stereo(X_WC);
    colour = std::move(f.left);
    right = std::move(f.right);
    depth = std::move(f.left_depth);
  } else if (o.rgbd) {
    render::RgbdFrame f = rig.render_rgbd(X_WC);
    colour = std::move(f.colour);
    depth = std::move(f.depth);
  } else {
    render::RenderedView v = renderer->render(K, X_WC, rig_params.clip);
    colour = std::move(v.colour);
    depth = std::move(v.depth);
  }
  const auto t_rendered = std::chrono::steady_clock::now();

  write_frame_folder(o.out, colour, o.stereo ? &right : nullptr, depth, X_WC, K, o.stereo ? o.baseline_m : 0.0,
                     o.depth_units_per_metre, mode);
  const auto t_done = std::chrono::steady_clock::now();

  std::size_t seen = 0;
  for (const float z : depth.depth_m) seen += z > 0.0f ? 1 : 0;
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  std::fprintf(stderr,
               "vbic render: %s %dx%d, %zu target(s) (%zu triangles), %.0f %% of pixels see a target | load %.0f ms, "
               "render %.0f ms, write %.0f ms | %s\n",
               mode, K.width, K.height, scene.targets.size(), triangles, 100.0 * seen / depth.depth_m.size(),
               ms(t0, t_loaded), ms(t_loaded, t_rendered), ms(t_rendered, t_done), renderer->description().c_str());
  return 0;
}

}  // namespace

std::function<int()> add_render_command(CLI::App& app) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Render one view of a scene file into a frame folder");
  cmd->add_option("--scene", o->scene, "Scene file (YAML, docs/scene.md)")->required();
  cmd->add_option("--camera-pose", o->camera_pose,
                  "X_WC of the colour (left) camera: x,y,z,qw,qx,qy,qz (m; camera x right, y down, z forward), "
                  "or x,y,z with --look-at")
      ->required();
  auto* look_at = cmd->add_option("--look-at", o->look_at, "Point the camera at x,y,z instead of giving a quaternion");
  cmd->add_option("--up", o->up, "Up direction for --look-at (default 0,0,1)")->needs(look_at);
  auto* stereo = cmd->add_flag("--stereo", o->stereo, "Stereo pair: colour/ (left), right/, depth/ (exact, left)");
  auto* rgbd = cmd->add_flag("--rgbd", o->rgbd, "RGB-D: colour/ and depth/ with range-dependent noise");
  stereo->excludes(rgbd);
  cmd->add_option("--out", o->out, "Output folder (made if missing; files written atomically)")->required();
  cmd->add_option("--width", o->width, "Image width (px)")->check(CLI::Range(1, 16384));
  cmd->add_option("--height", o->height, "Image height (px)")->check(CLI::Range(1, 16384));
  auto* hfov = cmd->add_option("--hfov-deg", o->hfov_deg, "Horizontal field of view (deg, default 69.4)")
                   ->check(CLI::Range(0.01, 179.0));
  auto* fx = cmd->add_option("--fx", o->fx, "Focal length (px), instead of --hfov-deg")->check(kPositive);
  fx->excludes(hfov);
  cmd->add_option("--fy", o->fy, "Focal length along v (px, default fx)")->check(kPositive)->needs(fx);
  cmd->add_option("--cx", o->cx, "Principal point u (px, default (width - 1) / 2)");
  cmd->add_option("--cy", o->cy, "Principal point v (px, default (height - 1) / 2)");
  cmd->add_option("--baseline", o->baseline_m, "Stereo baseline (m, default 0.061)")->check(kPositive);
  cmd->add_option("--near", o->near_m, "Near clip distance (m, default 0.05)")->check(kPositive);
  cmd->add_option("--far", o->far_m, "Far clip distance (m, default 50)")->check(kPositive);
  cmd->add_option("--image-noise", o->image_noise, "Gaussian image noise (8-bit grey levels, default 0)")
      ->check(CLI::Range(0.0, 255.0));
  cmd->add_option("--anisotropy", o->max_anisotropy,
                  "Max anisotropic texture filtering, 1-16 (default 1 = trilinear; 8 keeps grazing texture sharp at twice the cost)")
      ->check(CLI::Range(1.0f, 16.0f));
  cmd->add_option("--backend", o->backend, "Renderer: osmesa (default) or egl (surfaceless EGL, same images)")
      ->check(CLI::IsMember({"osmesa", "egl"}));
  cmd->add_option("--seed", o->seed, "Seed of the depth and image noise (default 1)");
  cmd->add_option("--depth-units-per-metre", o->depth_units_per_metre,
                  "Depth PNG value per metre (default 1000: millimetres; 5000: TUM)")
      ->check(kPositive);
  return [o] { return run_render(*o); };
}

}  // namespace vbic::app
