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
// --layout euroc writes the EuRoC / ASL layout instead (mav0/cam0, cam1 or depth0 with data.csv,
// data/<ns>.png and sensor.yaml; state_groundtruth_estimate0/data.csv; poses.txt, the true X_WC of
// cam0, for tools/ate.py; camera_pinhole.yaml, the same cameras read as undistorted pinholes), and
// can render cameras as they come: --distortion radtan:k1,k2,p1,p2[,k3] or equidistant:k1,..,k4
// (each view rendered as a pinhole on a wider canvas, then warped through the lens), a right
// camera turned by --right-rpy-deg and placed at --right-offset, with its own
// --right-intrinsics and --right-distortion, and cam0 placed in the body by --body-rpy-deg,
// --body-offset (T_BS); a distorted view is rendered --supersample times finer and averaged over
// each pixel (lens_warp.hpp). The EuRoC layout's images carry no noise (--image-noise is ignored).
//
//   render_scan --scene data/scenes/pipe.yaml --centre 1.65,0,1.5 --towards -1,0,0 --axis 0,1,0
//               --distance 0.6 --sweep-deg 360 --frames 76 --ease-in 5 --wave 0.05 --stereo --out /tmp/pipe360
#include "lens_warp.hpp"

#include "vbic/geometry/pinhole_camera.hpp"
#include "vbic/io/calibration.hpp"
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
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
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

std::vector<double> numbers(const std::string& text, const char* option) {
  std::stringstream in(text);
  std::vector<double> v;
  std::string part;
  while (std::getline(in, part, ',')) {
    std::size_t used = 0;
    v.push_back(std::stod(part, &used));
    if (used != part.size()) throw std::invalid_argument(std::string(option) + ": '" + part + "' is not a number");
  }
  return v;
}

// "radtan:k1,k2,p1,p2[,k3]", "equidistant:k1,k2,k3,k4" or "" (none).
void set_distortion(vbic::io::CameraModel& c, const std::string& text, const char* option) {
  c.coefficients.clear();
  c.distortion = vbic::io::DistortionModel::none;
  if (text.empty() || text == "none") return;
  const std::size_t colon = text.find(':');
  const std::string model = text.substr(0, colon);
  if (colon == std::string::npos || (model != "radtan" && model != "equidistant")) {
    throw std::invalid_argument(std::string(option) + ": expected radtan:k1,k2,p1,p2[,k3] or equidistant:k1,k2,k3,k4, got '" + text + "'");
  }
  c.distortion = model == "radtan" ? vbic::io::DistortionModel::radial_tangential : vbic::io::DistortionModel::equidistant;
  c.coefficients = numbers(text.substr(colon + 1), option);
  if (c.distortion == vbic::io::DistortionModel::equidistant ? c.coefficients.size() != 4
                                                             : c.coefficients.size() != 4 && c.coefficients.size() != 5) {
    throw std::invalid_argument(std::string(option) + ": wrong number of coefficients in '" + text + "'");
  }
}

Eigen::Matrix3d rpy_deg(const std::string& text, const char* option) {
  const Eigen::Vector3d r = vector3(text, option) * (std::numbers::pi / 180.0);
  return (Eigen::AngleAxisd(r[2], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(r[1], Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r[0], Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// EuRoC's sensor.yaml for a camera (the layout of the dataset's own files).
void write_sensor_yaml(const std::filesystem::path& path, const char* comment, const vbic::geometry::Posed& X_BS,
                       const vbic::io::CameraModel& c, const char* extra = "") {
  std::ofstream out(path);
  out << "# General sensor definitions.\nsensor_type: camera\ncomment: " << comment
      << "\n\n# Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: [";
  const Eigen::Matrix4d T = X_BS.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int k = 0; k < 4; ++k) out << (k ? ", " : "") << exact(T(r, k));
    out << (r < 3 ? ",\n         " : "");
  }
  out << "]\n\n# Camera specific definitions.\nrate_hz: 10\nresolution: [" << c.width << ", " << c.height
      << "]\ncamera_model: pinhole\nintrinsics: [" << exact(c.fx) << ", " << exact(c.fy) << ", " << exact(c.cx) << ", "
      << exact(c.cy) << "] #fu, fv, cu, cv\ndistortion_model: "
      << (c.distortion == vbic::io::DistortionModel::equidistant ? "equidistant" : "radial-tangential")
      << "\ndistortion_coefficients: [";
  if (c.coefficients.empty()) out << "0.0, 0.0, 0.0, 0.0";
  for (std::size_t k = 0; k < c.coefficients.size(); ++k) out << (k ? ", " : "") << exact(c.coefficients[k]);
  out << "]\n" << extra;
}

// One camera of the EuRoC layout: its model, and the lens it renders through (if distorted).
struct LensCamera {
  vbic::io::CameraModel model;
  std::unique_ptr<vbic::tools::LensWarp> warp;
  [[nodiscard]] vbic::geometry::PinholeIntrinsics render_intrinsics() const {
    if (warp) return warp->canvas();
    return {model.fx, model.fy, model.cx, model.cy, model.width, model.height};
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Render a scan sequence around a target into a vbic frame folder"};
  std::string scene_file, centre_text, towards_text = "-1,0,0", axis_text = "0,0,1", out;
  int ease_in = 0, supersample = 2;
  double distance_m = 1.0, sweep_deg = 50.0, baseline_m = 0.05, wave_m = 0.08, image_noise = 0.0;
  int frames = 40;
  bool stereo = false, rgbd = false, out_and_back = false;
  float anisotropy = vbic::render::RendererParams{}.max_anisotropy;
  std::string backend = "osmesa";
  std::string layout = "vbic", distortion_text, right_distortion_text = "same", right_rpy_text = "0,0,0",
              right_offset_text, right_intrinsics_text, body_rpy_text = "0,0,0", body_offset_text = "0,0,0";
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
  app.add_option("--layout", layout, "vbic (default: colour/, right/ or depth/, poses.txt) or euroc (mav0/...)")
      ->check(CLI::IsMember({"vbic", "euroc"}));
  app.add_option("--distortion", distortion_text, "euroc: lens of the cameras, radtan:k1,k2,p1,p2[,k3] or equidistant:k1,k2,k3,k4");
  app.add_option("--right-distortion", right_distortion_text, "euroc: the right camera's lens (default: --distortion)");
  app.add_option("--right-rpy-deg", right_rpy_text, "euroc: the right camera turned in the left's frame, roll,pitch,yaw (deg)");
  app.add_option("--right-offset", right_offset_text, "euroc: the right camera's centre in the left's frame (m; default baseline,0,0)");
  app.add_option("--right-intrinsics", right_intrinsics_text, "euroc: the right camera's fx,fy,cx,cy (default the left's)");
  app.add_option("--supersample", supersample, "euroc: a distorted view rendered this many times finer, then averaged per pixel (default 2)")
      ->check(CLI::Range(1, 4));
  app.add_option("--body-rpy-deg", body_rpy_text, "euroc: cam0 turned in the body frame (T_BS), roll,pitch,yaw (deg)");
  app.add_option("--body-offset", body_offset_text, "euroc: cam0's position in the body frame (m)");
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
    // Frame i's camera: s runs 0 → 1 along the arc (and back to 0 with --return), looking at the
    // centre with the image's up along the axis.
    const auto pose_of = [&](int i) {
      double s_arc = s_of_step[static_cast<std::size_t>(std::min(i, one_way - 1))];
      double lift = 0.0;
      if (out_and_back && i >= one_way) {
        s_arc = 1.0 - static_cast<double>(i - one_way + 1) / (frames - one_way);
        lift = 0.04;
      }
      const double a = (s_arc - 0.5) * sweep_deg * std::numbers::pi / 180.0;
      const Eigen::Vector3d d = Eigen::AngleAxisd(a, axis) * towards;
      const Eigen::Vector3d offset = (wave_m * std::sin(2.0 * std::numbers::pi * s_arc) + lift) * axis;
      return vbic::geometry::look_at_camera_pose(centre + distance_m * d + offset, centre, axis);
    };
    if (layout == "euroc") {
      LensCamera left, right;
      left.model = {K.width, K.height, K.fx, K.fy, K.cx, K.cy, vbic::io::DistortionModel::none, {}};
      set_distortion(left.model, distortion_text, "--distortion");
      right.model = left.model;
      if (!right_intrinsics_text.empty()) {
        const std::vector<double> k = numbers(right_intrinsics_text, "--right-intrinsics");
        if (k.size() != 4) throw std::invalid_argument("--right-intrinsics: expected fx,fy,cx,cy");
        right.model.fx = k[0], right.model.fy = k[1], right.model.cx = k[2], right.model.cy = k[3];
      }
      if (right_distortion_text != "same") set_distortion(right.model, right_distortion_text, "--right-distortion");
      if (left.model.distortion != vbic::io::DistortionModel::none) left.warp = std::make_unique<vbic::tools::LensWarp>(left.model, supersample);
      if (right.model.distortion != vbic::io::DistortionModel::none) right.warp = std::make_unique<vbic::tools::LensWarp>(right.model, supersample);
      vbic::geometry::Posed X_LR = vbic::geometry::Posed::Identity();
      X_LR.linear() = rpy_deg(right_rpy_text, "--right-rpy-deg");
      X_LR.translation() = right_offset_text.empty() ? Eigen::Vector3d(baseline_m, 0, 0) : vector3(right_offset_text, "--right-offset");
      vbic::geometry::Posed X_BL = vbic::geometry::Posed::Identity();
      X_BL.linear() = rpy_deg(body_rpy_text, "--body-rpy-deg");
      X_BL.translation() = vector3(body_offset_text, "--body-offset");
      const fs::path mav0 = dir / "mav0";
      const char* second = stereo ? "cam1" : "depth0";
      for (const char* cam : {"cam0", second}) fs::create_directories(mav0 / cam / "data");
      fs::create_directories(mav0 / "state_groundtruth_estimate0");
      write_sensor_yaml(mav0 / "cam0" / "sensor.yaml", "left camera (render_scan)", X_BL, left.model);
      if (stereo) {
        write_sensor_yaml(mav0 / "cam1" / "sensor.yaml", "right camera (render_scan)", X_BL * X_LR, right.model);
      } else {
        write_sensor_yaml(mav0 / "depth0" / "sensor.yaml", "depth registered to cam0 (render_scan)", X_BL, left.model,
                          "depth_scale_per_metre: 1000\n");
      }
      std::ofstream csv0(mav0 / "cam0" / "data.csv"), csv1(mav0 / second / "data.csv"),
          truth(mav0 / "state_groundtruth_estimate0" / "data.csv");
      csv0 << "#timestamp [ns],filename\n";
      csv1 << "#timestamp [ns],filename\n";
      truth << "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], "
               "v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], "
               "b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]\n";
      std::vector<double> t_s;
      std::vector<vbic::geometry::Posed> poses;
      for (int i = 0; i < frames; ++i) {
        const vbic::geometry::Posed X_WC = pose_of(i);
        const std::int64_t ns = 1'000'000'000LL + 100'000'000LL * i;
        const std::string name = std::to_string(ns) + ".png";
        vbic::render::RenderedView l = renderer->render(left.render_intrinsics(), X_WC);
        if (left.warp) {
          l.colour = left.warp->warp(l.colour);
          l.depth = left.warp->warp(l.depth);
        }
        vbic::io::write_rgb_png(mav0 / "cam0" / "data" / name, l.colour);
        if (stereo) {
          vbic::render::RenderedView rv =
              renderer->render(right.render_intrinsics(), X_WC * X_LR, {}, vbic::render::RenderOutputs::colour_only);
          if (right.warp) rv.colour = right.warp->warp(rv.colour);
          vbic::io::write_rgb_png(mav0 / "cam1" / "data" / name, rv.colour);
        } else {
          vbic::io::write_depth_png(mav0 / "depth0" / "data" / name, l.depth, 1000.0);
        }
        csv0 << ns << "," << name << "\n";
        csv1 << ns << "," << name << "\n";
        const vbic::geometry::Posed X_WB = X_WC * X_BL.inverse();
        const Eigen::Quaterniond q(X_WB.linear());
        truth << ns << "," << exact(X_WB.translation().x()) << "," << exact(X_WB.translation().y()) << ","
              << exact(X_WB.translation().z()) << "," << exact(q.w()) << "," << exact(q.x()) << "," << exact(q.y()) << ","
              << exact(q.z()) << ",0,0,0,0,0,0,0,0,0\n";
        t_s.push_back(static_cast<double>(ns) * 1e-9);
        poses.push_back(X_WC);
        if ((i + 1) % 20 == 0 || i + 1 == frames) std::fprintf(stderr, "render_scan: %d/%d\n", i + 1, frames);
      }
      vbic::io::write_tum_poses(dir / "poses.txt", t_s, poses);
      // The same cameras, read as if they were undistorted and rectified (for comparison).
      vbic::io::write_camera_yaml(dir / "camera_pinhole.yaml",
                                  {K, stereo ? X_LR.translation().norm() : 0.0, 1000.0, stereo ? "stereo" : "rgbd"});
      std::fprintf(stderr, "render_scan: wrote %d %s frames (EuRoC layout, lens %s%s) to %s in %.1f s\n", frames,
                   stereo ? "stereo" : "RGB-D", vbic::io::to_string(left.model.distortion),
                   left.warp ? (", rendered on a " + std::to_string(left.warp->canvas().width) + "x" +
                                std::to_string(left.warp->canvas().height) + " canvas").c_str()
                             : "",
                   dir.string().c_str(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      return 0;
    }
    fs::create_directories(dir / "colour");
    fs::create_directories(dir / "depth");
    if (stereo) fs::create_directories(dir / "right");
    std::vector<double> t_s;
    std::vector<vbic::geometry::Posed> poses;
    for (int i = 0; i < frames; ++i) {
      const vbic::geometry::Posed X_WC = pose_of(i);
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
