#pragma once
// NumPy at the boundary of the Python module: arrays in, checked (shape, a real dtype, finite
// values) with messages that name the argument, expected against got; arrays out.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbic::python {

namespace py = pybind11;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// "(5, 2)" for an array of shape (5, 2).
inline std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// `obj` (a NumPy array or anything NumPy turns into one, e.g. a list) as C-contiguous float64,
/// with a ValueError naming `what` unless it holds real numbers (float, int; no bool, complex,
/// object or text), has `ndim` dimensions (the last of size `cols` when cols > 0) and every value
/// is finite.
inline Array real_array(const py::handle& obj, const std::string& what, int ndim, py::ssize_t cols,
                        const std::string& expected) {
  if (obj.is_none()) throw py::value_error(what + ": expected " + expected + ", got None");
  const py::array a = py::array::ensure(obj);
  if (!a) throw py::value_error(what + ": expected " + expected + ", got " + std::string(py::str(py::type::of(obj).attr("__name__"))));
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::value_error(what + ": expected real numbers (a float or int dtype), got dtype " +
                          std::string(py::str(a.dtype())));
  }
  if (a.ndim() != ndim || (cols > 0 && a.shape(ndim - 1) != cols)) {
    throw py::value_error(what + ": expected " + expected + ", got shape " + shape_text(a));
  }
  Array d = Array::ensure(a);
  const double* p = d.data();
  const py::ssize_t row = cols > 0 ? cols : 1;
  for (py::ssize_t i = 0; i < d.size(); ++i) {
    if (!std::isfinite(p[i])) {
      throw py::value_error(what + ": expected finite values, got " + std::to_string(p[i]) +
                            (ndim == 2 ? " in row " + std::to_string(i / row) : " at index " + std::to_string(i)));
    }
  }
  return d;
}

/// A number (then `scalar` is set and the array has one element) or an array of shape (K,).
inline Array numbers(const py::handle& obj, const std::string& what, bool& scalar) {
  const py::array a = py::array::ensure(obj);
  scalar = a && a.ndim() == 0;
  if (!scalar) return real_array(obj, what, 1, 0, "a number or an array of shape (K,)");
  return real_array(a.attr("reshape")(1), what, 1, 0, "a number");
}

/// An (N, 3) array as points (N may be 0 when allowed).
inline std::vector<Eigen::Vector3d> points3(const py::handle& obj, const std::string& what, bool allow_empty = true) {
  const Array a = real_array(obj, what, 2, 3, "an array of shape (N, 3)");
  if (!allow_empty && a.shape(0) == 0) throw py::value_error(what + ": expected at least one point, got shape (0, 3)");
  std::vector<Eigen::Vector3d> out(static_cast<std::size_t>(a.shape(0)));
  const double* p = a.data();
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = Eigen::Vector3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
  return out;
}

/// A (3,) array (or a list of three numbers) as a vector.
inline Eigen::Vector3d vector3(const py::handle& obj, const std::string& what) {
  const Array a = real_array(obj, what, 1, 3, "3 numbers (shape (3,))");
  return Eigen::Vector3d(a.data()[0], a.data()[1], a.data()[2]);
}

/// An (N, cols) float64 array, zero-filled.
inline py::array_t<double> matrix(std::size_t rows, py::ssize_t cols) {
  py::array_t<double> out({static_cast<py::ssize_t>(rows), cols});
  std::fill(out.mutable_data(), out.mutable_data() + out.size(), 0.0);
  return out;
}

/// Points as an (N, 3) float64 array.
inline py::array_t<double> to_array(const std::vector<Eigen::Vector3d>& points) {
  py::array_t<double> out = matrix(points.size(), 3);
  double* q = out.mutable_data();
  for (const Eigen::Vector3d& p : points) {
    *q++ = p.x();
    *q++ = p.y();
    *q++ = p.z();
  }
  return out;
}

inline py::array_t<double> to_array(const Eigen::Vector3d& v) {
  py::array_t<double> out(3);
  for (int i = 0; i < 3; ++i) out.mutable_data()[i] = v[i];
  return out;
}

/// The library reports a file it cannot use as std::runtime_error naming the file; from Python
/// that is bad input (as json.load raises ValueError), unless it is the filesystem's own error.
/// Safe without the GIL: py::value_error becomes a Python exception only once it is held again.
template <typename F>
auto bad_input_as_value_error(F&& f) {
  try {
    return f();
  } catch (const std::filesystem::filesystem_error&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw py::value_error(e.what());
  }
}

/// A path argument (str or os.PathLike) that must exist: FileNotFoundError naming `what` otherwise.
inline std::filesystem::path existing_path(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    PyErr_SetString(PyExc_FileNotFoundError, (what + ": '" + path.string() + "' does not exist").c_str());
    throw py::error_already_set();
  }
  return path;
}

}  // namespace vbic::python

namespace vbic::python {

/// Poses X_AB as an (N, 4, 4) float64 array of homogeneous matrices (row-major, as NumPy prints them).
template <typename PoseRange, typename GetPose>
py::array_t<double> poses_array(const PoseRange& range, GetPose get) {
  py::array_t<double> out({static_cast<py::ssize_t>(std::size(range)), py::ssize_t{4}, py::ssize_t{4}});
  double* q = out.mutable_data();
  for (const auto& item : range) {
    const Eigen::Matrix4d M = get(item).matrix();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) *q++ = M(r, c);
    }
  }
  return out;
}

}  // namespace vbic::python
