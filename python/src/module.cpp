// The Python module vbic._vbic: point clouds, curves and their sampling, the directed projection
// and the interaction trajectory (this file); mapping an image sequence and running a scenario
// (mission.cpp). Arrays are checked where they enter (arrays.hpp); the library's exceptions reach
// Python with their messages: std::invalid_argument as ValueError, a file that cannot be read as
// ValueError too (bad_input_as_value_error), any other std::runtime_error (a file that cannot be
// written) as RuntimeError. Every call that reads a file or works on a cloud runs without the
// GIL, on copies made before it is released.
#include "arrays.hpp"

#include "vbic/io/point_cloud_io.hpp"
#include "vbic/planning/curve.hpp"
#include "vbic/planning/curve_plane.hpp"
#include "vbic/planning/curve_projection.hpp"
#include "vbic/planning/curve_sampling.hpp"
#include "vbic/planning/curve_spec.hpp"
#include "vbic/planning/directed_projection.hpp"
#include "vbic/planning/interaction_trajectory.hpp"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vbic::python {

void bind_mission(py::module_& m);  // mission.cpp

namespace {

// ---------------------------------------------------------------------------------- clouds

py::array_t<double> read_point_cloud(const std::filesystem::path& path) {
  existing_path(path, "read_point_cloud");
  geometry::PointCloud cloud;
  {
    py::gil_scoped_release release;
    cloud = bad_input_as_value_error([&] { return io::read_point_cloud(path); });
  }
  return to_array(cloud.points);
}

void write_point_cloud(const std::filesystem::path& path, const py::handle& points) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
  if (extension != ".ply") {
    throw py::value_error("write_point_cloud: '" + path.string() + "': expected a .ply path (the file is a binary PLY)");
  }
  const geometry::PointCloud cloud{points3(points, "write_point_cloud: points")};
  py::gil_scoped_release release;
  io::write_point_cloud_ply(path, cloud);
}

// ---------------------------------------------------------------------------------- curves

// γ_d(θ) or dγ_d/dθ: a number gives shape (2,), an array of K parameters shape (K, 2).
py::array_t<double> evaluate(const planning::Curve& curve, const py::handle& theta, bool tangent) {
  bool scalar = false;
  const Array t = numbers(theta, "theta", scalar);
  py::array_t<double> out = matrix(static_cast<std::size_t>(t.shape(0)), 2);
  for (py::ssize_t k = 0; k < t.shape(0); ++k) {
    const Eigen::Vector2d v = tangent ? curve.tangent(t.data()[k]) : curve.point(t.data()[k]);
    out.mutable_data()[2 * k] = v.x();
    out.mutable_data()[2 * k + 1] = v.y();
  }
  if (scalar) return out.attr("reshape")(2);
  return out;
}

std::vector<planning::CurveSample> sample(const planning::Curve& curve, std::optional<int> count,
                                          std::optional<double> spacing_m) {
  if (count && spacing_m) throw py::value_error("sample: give count or spacing_m, not both");
  if (spacing_m) return planning::sample_by_spacing(curve, *spacing_m);
  return planning::sample_by_count(curve, count.value_or(100));
}

py::tuple samples_tuple(const std::vector<planning::CurveSample>& samples) {
  py::array_t<double> theta(static_cast<py::ssize_t>(samples.size()));
  py::array_t<double> xy = matrix(samples.size(), 2);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    theta.mutable_data()[k] = samples[k].theta;
    xy.mutable_data()[2 * k] = samples[k].xy.x();
    xy.mutable_data()[2 * k + 1] = samples[k].xy.y();
  }
  return py::make_tuple(theta, xy);
}

std::unique_ptr<planning::Curve> curve_from_spec(const std::string& text) {
  const planning::CurveSpec spec = planning::parse_curve_spec(text);
  std::vector<Eigen::Vector2d> polyline;
  if (spec.kind == "polyline") {
    std::ifstream in(existing_path(spec.path, "curve: polyline file"));
    if (!in) throw std::runtime_error("curve: cannot open polyline file '" + spec.path + "'");
    polyline = planning::parse_polyline_csv(in, spec.path);  // std::invalid_argument: ValueError
  }
  return planning::make_curve(spec, polyline);
}

std::unique_ptr<planning::Curve> polyline(const py::handle& points) {
  const Array a = real_array(points, "polyline: points", 2, 2, "an array of shape (M, 2)");
  std::vector<Eigen::Vector2d> p(static_cast<std::size_t>(a.shape(0)));
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = Eigen::Vector2d(a.data()[2 * i], a.data()[2 * i + 1]);
  return planning::make_polyline(std::move(p));
}

// ------------------------------------------------------------------------------ projection

// The C++ projector indexes the cloud along one direction; this one keeps the cloud and builds
// (and keeps) the index for the direction it is asked about, so that a Python caller passes the
// direction to project() as it passes the origins. Thread-safe: calls may come from several
// Python threads at once, the GIL released.
class Projector {
 public:
  Projector(geometry::PointCloud cloud, const planning::ProjectionParams& params) : cloud_(std::move(cloud)), params_(params) {
    params_.validate();
    if (cloud_.size() < static_cast<std::size_t>(params_.min_points)) {
      throw py::value_error("DirectedProjector: points: expected at least min_points = " + std::to_string(params_.min_points) +
                            " points, got " + std::to_string(cloud_.size()));
    }
  }

  // The projector along `direction`: the one kept if it is the same direction, else a new one.
  std::shared_ptr<const planning::DirectedProjector> along(const Eigen::Vector3d& direction) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!current_ || direction_ != direction) {
      current_ = std::make_shared<const planning::DirectedProjector>(cloud_, direction, params_);
      direction_ = direction;
    }
    return current_;
  }

  [[nodiscard]] std::size_t size() const { return cloud_.size(); }
  [[nodiscard]] const planning::ProjectionParams& params() const { return params_; }

 private:
  geometry::PointCloud cloud_;
  planning::ProjectionParams params_;
  mutable std::mutex mutex_;
  mutable std::shared_ptr<const planning::DirectedProjector> current_;
  mutable Eigen::Vector3d direction_ = Eigen::Vector3d::Zero();
};

std::shared_ptr<const planning::DirectedProjector> projector_along(const Projector& p, const py::handle& direction) {
  const Eigen::Vector3d n = vector3(direction, "direction");
  py::gil_scoped_release release;
  return p.along(n);
}

// One projection's footpoints as arrays; `theta` and `starts` are set for a projected curve.
struct Projection {
  py::array_t<double> footpoints, normals, normal_sigma_rad, ray_parameter;
  py::array status, ok;
  py::array_t<int> points_used, iterations;
  py::object theta = py::none();
  py::object starts = py::none();
  int from_fallback = 0;
};

Projection to_projection(const std::vector<planning::Footpoint>& f) {
  const std::size_t n = f.size();
  Projection p;
  p.footpoints = matrix(n, 3);
  p.normals = matrix(n, 3);
  p.normal_sigma_rad = py::array_t<double>(static_cast<py::ssize_t>(n));
  p.ray_parameter = py::array_t<double>(static_cast<py::ssize_t>(n));
  p.points_used = py::array_t<int>(static_cast<py::ssize_t>(n));
  p.iterations = py::array_t<int>(static_cast<py::ssize_t>(n));
  py::array_t<bool> ok(static_cast<py::ssize_t>(n));
  py::list names;
  for (std::size_t k = 0; k < n; ++k) {
    for (int i = 0; i < 3; ++i) {
      p.footpoints.mutable_data()[3 * k + i] = f[k].p_WF[i];
      p.normals.mutable_data()[3 * k + i] = f[k].n_WF[i];
    }
    p.normal_sigma_rad.mutable_data()[k] = f[k].normal_sigma_rad;
    p.ray_parameter.mutable_data()[k] = f[k].ray_parameter;
    p.points_used.mutable_data()[k] = f[k].points_used;
    p.iterations.mutable_data()[k] = f[k].iterations;
    ok.mutable_data()[k] = f[k].ok();
    names.append(std::string(planning::to_string(f[k].status)));
  }
  p.ok = ok;
  p.status = py::module_::import("numpy").attr("array")(names, py::arg("dtype") = "U14");
  return p;
}

Projection project(const Projector& projector, const py::handle& origins, const py::handle& direction) {
  const std::vector<Eigen::Vector3d> p_WS = points3(origins, "origins");
  const std::shared_ptr<const planning::DirectedProjector> along = projector_along(projector, direction);
  std::vector<planning::Footpoint> footpoints;
  {
    py::gil_scoped_release release;
    footpoints = along->project(p_WS);
  }
  Projection p = to_projection(footpoints);
  p.starts = to_array(p_WS);
  return p;
}

Projection project_curve(const planning::Curve& curve, const planning::CurvePlane& plane, const Projector& projector,
                         std::optional<int> count, std::optional<double> spacing_m, const Projector* fallback, int threads) {
  const std::vector<planning::CurveSample> samples = sample(curve, count, spacing_m);
  planning::CurveProjection result;
  {
    py::gil_scoped_release release;
    const std::shared_ptr<const planning::DirectedProjector> primary = projector.along(plane.direction);
    const std::shared_ptr<const planning::DirectedProjector> second = fallback ? fallback->along(plane.direction) : nullptr;
    result = planning::project_curve(samples, plane, *primary, second.get(), threads);
  }
  Projection p = to_projection(result.footpoints);
  p.theta = py::array_t<double>(static_cast<py::ssize_t>(result.theta.size()), result.theta.data());
  p.starts = to_array(result.starts_W);
  p.from_fallback = result.from_fallback;
  return p;
}

std::string describe(const Projection& p) {
  const auto status = p.status.cast<std::vector<std::string>>();
  std::string counts;
  for (const char* name : {"ok", "miss", "hole", "edge", "grazing", "too_few_points", "no_convergence"}) {
    const auto n = std::count(status.begin(), status.end(), name);
    if (n > 0) counts += std::string(counts.empty() ? "" : ", ") + name + "=" + std::to_string(n);
  }
  return "Projection(" + std::to_string(status.size()) + " samples" + (counts.empty() ? "" : ": " + counts) + ")";
}

// ---------------------------------------------------------------------- interaction trajectory

planning::InteractionTrajectory make_trajectory(const py::handle& theta, const py::handle& footpoints, const py::handle& normals,
                                                double force_N, double stiffness_x_N_per_m, double roll_rad, double speed_mps,
                                                double max_accel_mps2) {
  const Array t = real_array(theta, "theta", 1, 0, "an array of shape (K,)");
  const std::vector<Eigen::Vector3d> p = points3(footpoints, "footpoints");
  const std::vector<Eigen::Vector3d> n = points3(normals, "normals");
  if (p.size() != static_cast<std::size_t>(t.shape(0)) || n.size() != p.size()) {
    throw py::value_error("InteractionTrajectory: expected theta (K,), footpoints (K, 3) and normals (K, 3) of one K, got " +
                          std::to_string(t.shape(0)) + ", " + std::to_string(p.size()) + " and " + std::to_string(n.size()));
  }
  std::vector<planning::Footpoint> f(p.size());
  for (std::size_t k = 0; k < f.size(); ++k) {
    f[k].status = planning::FootpointStatus::ok;
    f[k].p_WF = p[k];
    f[k].n_WF = n[k];
  }
  planning::InteractionParams params;
  params.stiffness_x_N_per_m = stiffness_x_N_per_m;
  params.timing.speed_mps = speed_mps;
  params.timing.max_accel_mps2 = max_accel_mps2;
  return {std::vector<double>(t.data(), t.data() + t.shape(0)), f, planning::constant_profile(force_N),
          planning::constant_profile(roll_rad), params};
}

// The desired states at the times `t` (a number: one state, an array of T: arrays of T rows).
py::dict trajectory_at(const planning::InteractionTrajectory& trajectory, const py::handle& t_arg) {
  bool scalar = false;
  const Array t = numbers(t_arg, "t", scalar);
  std::vector<planning::DesiredState> states(static_cast<std::size_t>(t.shape(0)));
  for (std::size_t i = 0; i < states.size(); ++i) states[i] = trajectory.at(t.data()[i]);
  const auto column = [&](auto get) {
    py::array_t<double> out(static_cast<py::ssize_t>(states.size()));
    for (std::size_t i = 0; i < states.size(); ++i) out.mutable_data()[i] = get(states[i]);
    return out;
  };
  const auto rows = [&](py::ssize_t cols, auto get) {
    py::array_t<double> out = matrix(states.size(), cols);
    for (std::size_t i = 0; i < states.size(); ++i) {
      const auto v = get(states[i]);
      for (py::ssize_t c = 0; c < cols; ++c) out.mutable_data()[static_cast<py::ssize_t>(i) * cols + c] = v[c];
    }
    return out;
  };
  py::dict d;
  d["t"] = column([](const planning::DesiredState& s) { return s.t; });
  d["theta"] = column([](const planning::DesiredState& s) { return s.theta; });
  d["arc_length"] = column([](const planning::DesiredState& s) { return s.arc_length; });
  d["f_d"] = column([](const planning::DesiredState& s) { return s.f_d; });
  d["delta_off"] = column([](const planning::DesiredState& s) { return s.delta_off; });
  d["p_WF"] = rows(3, [](const planning::DesiredState& s) { return s.p_WF; });
  d["n_W"] = rows(3, [](const planning::DesiredState& s) { return s.n_W; });
  d["X_WD"] = poses_array(states, [](const planning::DesiredState& s) { return s.X_WD; });
  d["V_WD_W"] = rows(6, [](const planning::DesiredState& s) { return s.V_WD_W; });
  d["F_D"] = rows(6, [](const planning::DesiredState& s) { return s.F_D; });
  d["F_D_W"] = rows(6, [](const planning::DesiredState& s) { return s.F_D_W; });
  if (scalar) {
    for (auto item : d) d[item.first] = item.second[py::int_(0)];
  }
  return d;
}

// ------------------------------------------------------------------------------- bindings

void bind_clouds(py::module_& m) {
  m.def("read_point_cloud", &read_point_cloud, py::arg("path"),
        "Reads the points of a cloud file as an (N, 3) float64 array (metres): .ply (ASCII or binary),\n"
        ".pcd (ascii, binary, binary_compressed), .xyz or .txt (x y z per line). All-NaN points (an\n"
        "organized cloud's pixels without depth) are left out. Raises FileNotFoundError for a missing\n"
        "file and ValueError naming the file and the problem for one that cannot be read.");
  m.def("write_point_cloud", &write_point_cloud, py::arg("path"), py::arg("points"),
        "Writes an (N, 3) array of points as a binary little-endian PLY (float32 x, y, z), atomically\n"
        "(beside the target, then renamed). Values that are float32 numbers read back bit for bit.\n"
        "Raises ValueError for a bad array (shape, dtype, a value that is not finite or beyond 1e6 m)\n"
        "or a path that does not end in .ply, RuntimeError when the file cannot be written.");
}

void bind_curves(py::module_& m) {
  py::class_<planning::Curve>(m, "Curve",
                              "A planar curve γ_d(θ), θ in [theta_begin, theta_end] (metres, in the curve plane).\n"
                              "Made by curve(spec), polyline(points) or the static factories.")
      .def_static("line", &planning::make_line, py::arg("length"), "Segment along x centred on the origin.")
      .def_static("circle", &planning::make_circle, py::arg("radius"), "Circle centred on the origin, from (r, 0).")
      .def_static("ellipse", &planning::make_ellipse, py::arg("a"), py::arg("b"), "Ellipse, semi-axes a (x) and b (y).")
      .def_static("lemniscate", &planning::make_lemniscate, py::arg("a"), "Lemniscate of Bernoulli, half-width a.")
      .def_static("raster", &planning::make_raster, py::arg("width"), py::arg("height"), py::arg("lines"),
                  "Boustrophedon raster of `lines` passes along x, arc-length parameterized.")
      .def_property_readonly("theta_begin", &planning::Curve::theta_begin)
      .def_property_readonly("theta_end", &planning::Curve::theta_end)
      .def_property_readonly("is_closed", &planning::Curve::is_closed)
      .def("point", [](const planning::Curve& c, const py::handle& theta) { return evaluate(c, theta, false); },
           py::arg("theta"), "γ_d(θ): shape (2,) for a number, (K, 2) for an array of K parameters.")
      .def("tangent", [](const planning::Curve& c, const py::handle& theta) { return evaluate(c, theta, true); },
           py::arg("theta"), "dγ_d/dθ, shaped as point().")
      .def("length", &planning::curve_length, "Arc length of the whole curve (m).")
      .def(
          "sample",
          [](const planning::Curve& c, std::optional<int> count, std::optional<double> spacing_m) {
            return samples_tuple(sample(c, count, spacing_m));
          },
          py::arg("count") = py::none(), py::kw_only(), py::arg("spacing_m") = py::none(),
          "Samples as (theta (K,), xy (K, 2)): `count` evenly in θ (default 100), or evenly in arc\n"
          "length at most `spacing_m` apart. A closed curve does not repeat its first point.")
      .def("describe", &planning::Curve::describe)
      .def("__repr__", [](const planning::Curve& c) { return "<vbic.Curve " + c.describe() + ">"; });
  m.def("curve", &curve_from_spec, py::arg("spec"),
        "The curve of a spec as `vbic project --curve` takes it: 'circle:r=0.2', 'ellipse:a=0.3,b=0.1',\n"
        "'line:length=0.5', 'lemniscate:a=0.3', 'raster:width=0.4,height=0.3,lines=5' or\n"
        "'polyline:path.csv'. Raises ValueError naming what is wrong with the spec.");
  m.def("polyline", &polyline, py::arg("points"),
        "A polyline through an (M, 2) array of points (metres), arc-length parameterized.");

  py::class_<planning::CurvePlane>(m, "CurvePlane",
                                   "The plane in W the curve is drawn in: origin, axes e1 (curve x), e2 (curve y)\n"
                                   "and the unit projection direction; e1 = e2 × direction.")
      .def(py::init([](const py::handle& origin, const py::handle& direction, const py::handle& up) {
             std::optional<Eigen::Vector3d> u;
             if (!up.is_none()) u = vector3(up, "up");
             return planning::make_curve_plane(vector3(origin, "origin"), vector3(direction, "direction"), u);
           }),
           py::arg("origin"), py::arg("direction"), py::arg("up") = py::none(),
           "origin (3,) in W (m), direction (3,) any length > 0, up (3,) the hint for e2 (default world z,\n"
           "or y when |direction · z| > 0.9).")
      .def_property_readonly("origin", [](const planning::CurvePlane& p) { return to_array(p.origin); })
      .def_property_readonly("e1", [](const planning::CurvePlane& p) { return to_array(p.e1); })
      .def_property_readonly("e2", [](const planning::CurvePlane& p) { return to_array(p.e2); })
      .def_property_readonly("direction", [](const planning::CurvePlane& p) { return to_array(p.direction); })
      .def(
          "to_world",
          [](const planning::CurvePlane& plane, const py::handle& xy) {
            const bool one = py::array::ensure(xy) && py::array::ensure(xy).ndim() == 1;
            const Array a = one ? real_array(xy, "xy", 1, 2, "shape (2,) or (K, 2)") : real_array(xy, "xy", 2, 2, "shape (2,) or (K, 2)");
            std::vector<Eigen::Vector3d> p(static_cast<std::size_t>(a.size() / 2));
            for (std::size_t k = 0; k < p.size(); ++k) p[k] = plane.to_world({a.data()[2 * k], a.data()[2 * k + 1]});
            return one ? to_array(p[0]) : to_array(p);
          },
          py::arg("xy"), "Curve-plane points (2,) or (K, 2) in W: origin + x e1 + y e2.");
}

void bind_projection(py::module_& m) {
  using planning::ProjectionParams;
  const ProjectionParams defaults;
  py::class_<ProjectionParams>(m, "ProjectionParams",
                               "Parameters of the directed projection (planning/directed_projection.hpp). Zero means\n"
                               "derived from the cloud (DirectedProjector.resolved_params shows the values used).")
      .def(py::init([](const std::string& method, double cylinder_radius_m, double tolerance_m, int max_iterations,
                       int min_points, double max_incidence_deg, int neighbourhood_points, double target_normal_noise_deg,
                       int normal_neighbours, double behind_plane_m) {
             ProjectionParams p;
             p.method = planning::parse_projection_method(method);
             p.cylinder_radius_m = cylinder_radius_m;
             p.tolerance_m = tolerance_m;
             p.max_iterations = max_iterations;
             p.min_points = min_points;
             p.max_incidence_deg = max_incidence_deg;
             p.neighbourhood_points = neighbourhood_points;
             p.target_normal_noise_deg = target_normal_noise_deg;
             p.normal_neighbours = normal_neighbours;
             p.behind_plane_m = behind_plane_m;
             return p;
           }),
           py::kw_only(), py::arg("method") = std::string(planning::to_string(defaults.method)),
           py::arg("cylinder_radius_m") = defaults.cylinder_radius_m, py::arg("tolerance_m") = defaults.tolerance_m,
           py::arg("max_iterations") = defaults.max_iterations, py::arg("min_points") = defaults.min_points,
           py::arg("max_incidence_deg") = defaults.max_incidence_deg, py::arg("neighbourhood_points") = defaults.neighbourhood_points,
           py::arg("target_normal_noise_deg") = defaults.target_normal_noise_deg,
           py::arg("normal_neighbours") = defaults.normal_neighbours, py::arg("behind_plane_m") = defaults.behind_plane_m)
      .def_property(
          "method", [](const ProjectionParams& p) { return std::string(planning::to_string(p.method)); },
          [](ProjectionParams& p, const std::string& text) { p.method = planning::parse_projection_method(text); },
          "'fit' (default), 'dp' (the paper's method as written) or 'dp_full'.")
      .def_readwrite("cylinder_radius_m", &ProjectionParams::cylinder_radius_m)
      .def_readwrite("tolerance_m", &ProjectionParams::tolerance_m)
      .def_readwrite("max_iterations", &ProjectionParams::max_iterations)
      .def_readwrite("min_points", &ProjectionParams::min_points)
      .def_readwrite("max_incidence_deg", &ProjectionParams::max_incidence_deg)
      .def_readwrite("neighbourhood_points", &ProjectionParams::neighbourhood_points)
      .def_readwrite("target_normal_noise_deg", &ProjectionParams::target_normal_noise_deg)
      .def_readwrite("normal_neighbours", &ProjectionParams::normal_neighbours)
      .def_readwrite("behind_plane_m", &ProjectionParams::behind_plane_m)
      .def("validate", &ProjectionParams::validate, "Raises ValueError naming the first bad field.")
      .def("__repr__", [](const ProjectionParams& p) {
        return "ProjectionParams(method='" + std::string(planning::to_string(p.method)) +
               "', cylinder_radius_m=" + std::to_string(p.cylinder_radius_m) + ", min_points=" + std::to_string(p.min_points) + ", ...)";
      });

  py::class_<Projection>(m, "Projection",
                         "Footpoints of one projection as arrays, one row per sample (NaN where status != 'ok').")
      .def_readonly("footpoints", &Projection::footpoints, "(K, 3) p_WF, metres")
      .def_readonly("normals", &Projection::normals, "(K, 3) unit outward normals n_WF (against the direction)")
      .def_readonly("status", &Projection::status, "(K,) str: ok, miss, hole, edge, grazing, too_few_points, no_convergence")
      .def_readonly("ok", &Projection::ok, "(K,) bool, status == 'ok'")
      .def_readonly("normal_sigma_rad", &Projection::normal_sigma_rad, "(K,) the normal's uncertainty (rad; 'fit' only)")
      .def_readonly("ray_parameter", &Projection::ray_parameter, "(K,) distance along the ray to the footpoint (m)")
      .def_readonly("points_used", &Projection::points_used, "(K,) cloud points supporting each estimate")
      .def_readonly("iterations", &Projection::iterations, "(K,) iterations each took")
      .def_readonly("theta", &Projection::theta, "(K,) the samples' curve parameters (project_curve), else None")
      .def_readonly("starts", &Projection::starts, "(K, 3) the rays' origins in W")
      .def_readonly("from_fallback", &Projection::from_fallback, "footpoints the fallback projector found")
      .def("__len__", [](const Projection& p) { return p.status.size(); })
      .def("__repr__", &describe);

  py::class_<Projector>(m, "DirectedProjector",
                        "Directed projection onto an unorganized cloud (the paper's eq. (1)): each origin is cast\n"
                        "along the direction onto the cloud. The cloud is indexed along a direction on first use\n"
                        "and the index kept while the direction stays the same. Safe to share across threads.")
      .def(py::init([](const py::handle& points, const std::optional<planning::ProjectionParams>& params) {
             return std::make_unique<Projector>(geometry::PointCloud{points3(points, "DirectedProjector: points")},
                                                params.value_or(planning::ProjectionParams{}));
           }),
           py::arg("points"), py::arg("params") = py::none(),
           "points: (N, 3) array (metres, N >= params.min_points); params: ProjectionParams (default: all\n"
           "derived from the cloud). Raises ValueError for a bad array or invalid params.")
      .def("project", &project, py::arg("origins"), py::arg("direction"),
           "Projects (K, 3) origins along `direction` (3,) (any length > 0). Returns a Projection. Every\n"
           "outcome of a ray is its status; ValueError is for bad arrays only.")
      .def(
          "resolved_params",
          [](const Projector& p, const py::handle& direction) { return projector_along(p, direction)->params(); },
          py::arg("direction"), "The params with every derived default filled in, for a direction.")
      .def(
          "scale",
          [](const Projector& p, const py::handle& direction) {
            const planning::CloudScale& s = projector_along(p, direction)->scale();
            py::dict d;
            d["median_spacing_m"] = s.median_spacing_m;
            d["extent_m"] = s.extent_m;
            d["noise_m"] = s.noise_m;
            return d;
          },
          py::arg("direction"), "The cloud's statistics behind the defaults: median_spacing_m, extent_m, noise_m.")
      .def_property_readonly("params", &Projector::params, "The params as given (zeros: derived).")
      .def("__len__", &Projector::size);

  m.def(
      "project_curve",
      [](const planning::Curve& curve, const planning::CurvePlane& plane, const Projector& projector, std::optional<int> count,
         std::optional<double> spacing_m, const Projector* fallback, int threads) {
        return project_curve(curve, plane, projector, count, spacing_m, fallback, threads);
      },
      py::arg("curve"), py::arg("plane"), py::arg("projector"), py::arg("count") = py::none(), py::kw_only(),
      py::arg("spacing_m") = py::none(), py::arg("fallback") = py::none(), py::arg("threads") = 1,
      "Samples `curve` (count, default 100, or spacing_m), places the samples on `plane` and projects them\n"
      "along plane.direction, as `vbic project` does; `fallback` (another DirectedProjector, e.g. a dense\n"
      "cloud) answers where `projector` finds no surface. `threads` in [1, 256] does not change the result.\n"
      "Returns a Projection with theta and starts set.");
  m.attr("FOOTPOINT_STATUSES") =
      py::make_tuple("ok", "miss", "hole", "edge", "grazing", "too_few_points", "no_convergence");
}

void bind_trajectory(py::module_& m) {
  py::class_<planning::InteractionTrajectory>(
      m, "InteractionTrajectory",
      "The desired pose X_WD(t), twist and wrench along projected footpoints (the paper's eqs. (7), (8)):\n"
      "a constant force f_d pressed through the stiffness K_t,x, a constant roll, a trapezoidal timing.")
      .def(py::init(&make_trajectory), py::arg("theta"), py::arg("footpoints"), py::arg("normals"), py::kw_only(),
           py::arg("force_N"), py::arg("stiffness_x_N_per_m"), py::arg("roll_rad") = 0.0, py::arg("speed_mps") = 0.05,
           py::arg("max_accel_mps2") = 0.1,
           "theta (K,) non-decreasing, footpoints (K, 3) and unit outward normals (K, 3), all ok (e.g. a\n"
           "Projection's rows where .ok). Raises ValueError for bad arrays or parameters.")
      .def_property_readonly("duration", &planning::InteractionTrajectory::duration, "seconds")
      .def("__len__", &planning::InteractionTrajectory::size)
      .def_property_readonly("degenerate_samples", &planning::InteractionTrajectory::degenerate_samples)
      .def("at", &trajectory_at, py::arg("t"),
           "The desired state at t (s, clamped to [0, duration]) as a dict: t, theta, arc_length, f_d,\n"
           "delta_off, p_WF (3,), n_W (3,), X_WD (4, 4), V_WD_W (6,) and F_D, F_D_W (6,) (angular first).\n"
           "An array of T times gives arrays with T rows.");
}

}  // namespace

void bind_module(py::module_& m) {
  m.doc() = "vbic's library from Python: clouds, curves, directed projection, trajectories, mapping, missions.";
  bind_clouds(m);
  bind_curves(m);
  bind_projection(m);
  bind_trajectory(m);
  bind_mission(m);
}

}  // namespace vbic::python

PYBIND11_MODULE(_vbic, m) { vbic::python::bind_module(m); }
