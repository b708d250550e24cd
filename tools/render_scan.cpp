// render_scan: renders a scan sequence around a bundled target into a vbic frame folder
// (colour/, right/ or depth/, poses.txt with the true X_WC, camera.yaml), the input of
// `vbic map --format vbic`, of tools/colmap_compare.sh and of the mapping benchmarks.
//
// The camera moves on a horizontal arc of --sweep-deg about the vertical through --centre, at
// --distance from it, starting from the direction --towards (rotated about world z), always looking
// at the centre, with a gentle vertical wave (the motion of tests/perception). --return flies the
// arc out and back (half the frames each way, the way back 4 cm higher), so the scan ends where it
// started: a loop. --axis turns the arc about another axis through the centre (the image's up
// along it, the wave along it): --axis 0,1,0 --sweep-deg 360 orbits the horizontal pipe, ending
// where it began. --ease-in N makes the first N steps grow from 1/N of a step to a full one (the
// arc keeps its length), as a vehicle starting off.
//
//   render_scan --scene data/scenes/half_cylinder.yaml --centre 1.5,0,1.5 --towards -1,0,0
//               --sweep-deg 100 --frames 160 --return --stereo --out /tmp/hc160
//   render_scan --scene data/scenes/pipe.yaml --centre 1.65,0,1.5 --towards -1,0,0 --axis 0,1,0
//               --distance 0.6 --sweep-deg 360 --frames 76 --ease-in 5 --wave 0.05 --stereo --out /tmp/pipe360
#include "vbic/geometry/pinhole_camera.hpp"
#include "vbic/io/frame_folder.hpp"
#include "vbic/io/image.hpp"
#include "vbic/io/scene_file.hpp"
#include "vbic/io/triangle_mesh.hpp"
#include "vbic/render/camera_rig.hpp"
#include "vbic/render/renderer_backend.hpp"

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

Eigen::Vector3d vector3(const std::string& text, const char* option) {
  std::stringstream in(text);
  std::vector<double> v;
  std::string part;
  while (std::getline(in, part, ',')) v.push_back(std::stod(part));
  if (v.size() != 3) throw std::invalid_argument(std::string(option) + ": expected x,y,z, got '" + text + "'");
  return {v[0], v[1], v[2]};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Render a scan sequence around a target into a vbic frame folder"};
  std::string scene_file, centre_text, towards_text = "-1,0,0", axis_text = "0,0,1", out;
  int ease_in = 0;
  double distance_m = 1.0, sweep_deg = 50.0, baseline_m = 0.05, wave_m = 0.08, image_noise = 0.0;
  int frames = 40;
  bool stereo = false, rgbd = false, out_and_back = false;
  float anisotropy = vbic::render::RendererParams{}.max_anisotropy;
  std::string backend = "osmesa";
  app.add_option("--scene", scene_file, "Scene file (YAML)")->required();
  app.add_option("--centre", centre_text, "Point looked at, x,y,z in W (m)")->required();
  app.add_option("--towards", towards_text, "Direction from the centre to the camera at mid-arc (default -1,0,0)");
  app.add_option("--distance", distance_m, "Distance to the centre (m, default 1)")->check(CLI::PositiveNumber);
  app.add_option("--sweep-deg", sweep_deg, "Arc about the vertical (deg, default 50)")->check(CLI::Range(0.0, 360.0));
  app.add_option("--frames", frames, "Number of frames (default 40)")->check(CLI::Range(1, 100000));
  app.add_option("--wave", wave_m, "Amplitude of the vertical wave (m, default 0.08)");
  app.add_option("--axis", axis_text, "Axis of the arc through the centre, x,y,z in W (default 0,0,1: vertical)");
  app.add_option("--ease-in", ease_in, "Steps over which the speed ramps up at the start (default 0)")
      ->check(CLI::Range(0, 100000));
  app.add_flag("--return", out_and_back, "Fly the arc out and back: the scan ends where it started");
  auto* s = app.add_flag("--stereo", stereo, "Stereo pair: colour/ (left), right/, depth/ (exact)");
  auto* r = app.add_flag("--rgbd", rgbd, "RGB-D: colour/ and depth/ with the rig's range-dependent noise");
  s->excludes(r);
  app.add_option("--baseline", baseline_m, "Stereo baseline (m, default 0.05)")->check(CLI::PositiveNumber);
  app.add_option("--image-noise", image_noise, "Gaussian image noise (grey levels, default 0)");
  app.add_option("--anisotropy", anisotropy, "Max anisotropic filtering, 1-16 (default 1 = trilinear)")
      ->check(CLI::Range(1.0f, 16.0f));
  app.add_option("--backend", backend, "Renderer: osmesa (default) or egl (same images)")
      ->check(CLI::IsMember({"osmesa", "egl"}));
  app.add_option("--out", out, "Output folder")->required();
  CLI11_PARSE(app, argc, argv);
  if (!stereo && !rgbd) stereo = true;

  try {
    const auto t0 = std::chrono::steady_clock::now();
    const Eigen::Vector3d centre = vector3(centre_text, "--centre");
    const Eigen::Vector3d axis = vector3(axis_text, "--axis").normalized();
    const Eigen::Vector3d towards = vector3(towards_text, "--towards").normalized();
    // Arc parameter of each frame along one way: uniform, or with the first steps ramping up.
    const int one_way = out_and_back ? (frames + 1) / 2 : frames;
    std::vector<double> s_of_step(static_cast<std::size_t>(std::max(one_way, 1)), 0.0);
    for (int j = 1; j < one_way; ++j) {
      const double step = ease_in > 0 ? std::min(1.0, static_cast<double>(j) / ease_in) : 1.0;
      s_of_step[static_cast<std::size_t>(j)] = s_of_step[static_cast<std::size_t>(j - 1)] + step;
    }
    if (one_way > 1) {
      for (double& v : s_of_step) v /= s_of_step.back();
    }
    const vbic::io::SceneDescription scene = vbic::io::load_scene_file(scene_file);
    vbic::render::RendererParams params;
    params.max_anisotropy = anisotropy;
    params.background_rgb = scene.background_rgb;
    params.light.direction_W = scene.light.direction_W;
    params.light.ambient_rgb = Eigen::Vector3f::Constant(static_cast<float>(scene.light.ambient));
    params.light.diffuse_rgb = Eigen::Vector3f::Constant(static_cast<float>(scene.light.diffuse));
    const auto renderer = vbic::render::make_renderer(vbic::render::parse_renderer_backend(backend), params);
    for (const vbic::io::SceneTarget& t : scene.targets) (void)renderer->add_mesh(vbic::io::load_mesh(t.mesh), t.X_WT);

    vbic::render::CameraRigParams rig_params;
    rig_params.baseline_m = baseline_m;
    rig_params.image_noise.sigma = image_noise;
    vbic::render::CameraRig rig(*renderer, rig_params);
    const vbic::geometry::PinholeIntrinsics& K = rig_params.intrinsics;

    namespace fs = std::filesystem;
    const fs::path dir(out);
    fs::create_directories(dir / "colour");
    fs::create_directories(dir / "depth");
    if (stereo) fs::create_directories(dir / "right");
    std::vector<double> t_s;
    std::vector<vbic::geometry::Posed> poses;
    for (int i = 0; i < frames; ++i) {
      // s runs 0 → 1 along the arc (and back to 0 with --return).
      double s_arc = s_of_step[static_cast<std::size_t>(std::min(i, one_way - 1))];
      double lift = 0.0;
      if (out_and_back && i >= one_way) {
        s_arc = 1.0 - static_cast<double>(i - one_way + 1) / (frames - one_way);
        lift = 0.04;
      }
      const double a = (s_arc - 0.5) * sweep_deg * std::numbers::pi / 180.0;
      const Eigen::Vector3d d = Eigen::AngleAxisd(a, axis) * towards;
      const Eigen::Vector3d offset = (wave_m * std::sin(2.0 * std::numbers::pi * s_arc) + lift) * axis;
      const Eigen::Vector3d p_WC = centre + distance_m * d + offset;
      // Looking at the centre, the image's up along the axis.
      const vbic::geometry::Posed X_WC = vbic::geometry::look_at_camera_pose(p_WC, centre, axis);
      const std::string name = vbic::io::frame_file_name(i);
      if (stereo) {
        const vbic::render::StereoFrame f = rig.render_stereo(X_WC);
        vbic::io::write_rgb_png(dir / "colour" / name, f.left);
        vbic::io::write_rgb_png(dir / "right" / name, f.right);
        vbic::io::write_depth_png(dir / "depth" / name, f.left_depth, 1000.0);
      } else {
        const vbic::render::RgbdFrame f = rig.render_rgbd(X_WC);
        vbic::io::write_rgb_png(dir / "colour" / name, f.colour);
        vbic::io::write_depth_png(dir / "depth" / name, f.depth, 1000.0);
      }
      t_s.push_back(0.1 * i);
      poses.push_back(X_WC);
      if ((i + 1) % 20 == 0 || i + 1 == frames) std::fprintf(stderr, "render_scan: %d/%d\n", i + 1, frames);
    }
    vbic::io::write_tum_poses(dir / "poses.txt", t_s, poses);
    vbic::io::write_camera_yaml(dir / "camera.yaml", {K, stereo ? baseline_m : 0.0, 1000.0, stereo ? "stereo" : "rgbd"});
    std::fprintf(stderr, "render_scan: wrote %d %s frames to %s in %.1f s\n", frames, stereo ? "stereo" : "RGB-D",
                 dir.string().c_str(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render_scan: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
