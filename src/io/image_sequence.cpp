// Image sequence layouts on disk (TUM RGB-D, EuRoC, vbic frame folders) and the calibration YAML.
// Only lists of files are read; every image named must exist, so a broken dataset is reported
// before hours of mapping rather than at its last frame.
#include "vbic/io/image_sequence.hpp"

#include <Eigen/Core>
#include <Eigen/LU>

#include "yaml_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace vbic::io {

namespace fs = std::filesystem;

const char* to_string(SequenceFormat format) {
  switch (format) {
    case SequenceFormat::tum_rgbd: return "tum-rgbd";
    case SequenceFormat::euroc: return "euroc";
    case SequenceFormat::vbic: return "vbic";
  }
  return "?";
}

SequenceFormat parse_sequence_format(const std::string& name) {
  for (const SequenceFormat f : {SequenceFormat::tum_rgbd, SequenceFormat::euroc, SequenceFormat::vbic}) {
    if (name == to_string(f)) return f;
  }
  throw std::invalid_argument("unknown dataset format '" + name + "' (expected tum-rgbd, euroc or vbic)");
}

double default_depth_scale(SequenceFormat format) {
  switch (format) {
    case SequenceFormat::tum_rgbd: return 5000.0;
    case SequenceFormat::vbic: return 1000.0;
    case SequenceFormat::euroc: return 0.0;
  }
  return 0.0;
}

namespace {

[[noreturn]] void fail_at(const fs::path& file, int line, const std::string& what) {
  throw std::runtime_error("'" + file.string() + "'" + (line > 0 ? " line " + std::to_string(line) : "") + ": " + what);
}

void require_dir(const fs::path& dir, const std::string& what) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(what + " '" + dir.string() + "' not found (not a folder)");
}

// The lines of a text file with their numbers, '#' comments and blank lines dropped, '\r' of
// files written on Windows stripped.
std::vector<std::pair<int, std::string>> content_lines(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) fail_at(file, 0, "no such file");
  std::ifstream in(file);
  if (!in) fail_at(file, 0, "cannot be opened");
  std::vector<std::pair<int, std::string>> lines;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    lines.emplace_back(number, line.substr(first));
  }
  return lines;
}

double parse_seconds(const fs::path& file, int line, const std::string& token) {
  double t = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), t);
  if (ec != std::errc() || end != token.data() + token.size() || !std::isfinite(t)) {
    fail_at(file, line, "expected a timestamp in seconds, got '" + token + "'");
  }
  return t;
}

fs::path existing_image(const fs::path& list, int line, const fs::path& image) {
  std::error_code ec;
  if (!fs::is_regular_file(image, ec)) fail_at(list, line, "image '" + image.string() + "' not found");
  return image;
}

struct Stamped {
  double t = 0;
  fs::path path;
};

// A TUM list: `timestamp path` per line (more columns are an error: a wrong file given).
std::vector<Stamped> read_tum_list(const fs::path& dir, const char* name) {
  const fs::path file = dir / name;
  std::vector<Stamped> out;
  for (const auto& [number, line] : content_lines(file)) {
    std::istringstream in(line);
    std::string t, path, extra;
    in >> t >> path;
    if (path.empty() || (in >> extra)) fail_at(file, number, "expected 'timestamp path', got '" + line + "'");
    out.push_back({parse_seconds(file, number, t), existing_image(file, number, dir / path)});
  }
  if (out.empty()) fail_at(file, 0, "lists no images");
  return out;
}

// A EuRoC data.csv: `timestamp_ns,filename`.
std::vector<std::pair<std::int64_t, fs::path>> read_euroc_list(const fs::path& cam_dir) {
  const fs::path file = cam_dir / "data.csv";
  std::vector<std::pair<std::int64_t, fs::path>> out;
  for (const auto& [number, line] : content_lines(file)) {
    const std::size_t comma = line.find(',');
    if (comma == std::string::npos) fail_at(file, number, "expected 'timestamp_ns,filename', got '" + line + "'");
    std::string stamp = line.substr(0, comma), name = line.substr(comma + 1);
    const auto trim = [](std::string& s) {
      const std::size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
      s = a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
    };
    trim(stamp);
    trim(name);
    std::int64_t ns = 0;
    const auto [end, ec] = std::from_chars(stamp.data(), stamp.data() + stamp.size(), ns);
    if (ec != std::errc() || end != stamp.data() + stamp.size() || ns < 0) {
      fail_at(file, number, "expected a timestamp in nanoseconds, got '" + stamp + "'");
    }
    if (name.empty() || name.find(',') != std::string::npos) {
      fail_at(file, number, "expected 'timestamp_ns,filename', got '" + line + "'");
    }
    out.emplace_back(ns, existing_image(file, number, cam_dir / "data" / name));
  }
  if (out.empty()) fail_at(file, 0, "lists no images");
  return out;
}

void sort_by_time(ImageSequence& seq) {
  std::stable_sort(seq.frames.begin(), seq.frames.end(),
                   [](const SequenceFrame& a, const SequenceFrame& b) { return a.timestamp_s < b.timestamp_s; });
}

}  // namespace

ImageSequence read_tum_rgbd_sequence(const fs::path& dir, double max_difference_s) {
  if (!(std::isfinite(max_difference_s) && max_difference_s >= 0)) {
    throw std::invalid_argument("read_tum_rgbd_sequence: max_difference_s must be finite and >= 0 (seconds), got " +
                                std::to_string(max_difference_s));
  }
  require_dir(dir, "TUM RGB-D dataset folder");
  const std::vector<Stamped> rgb = read_tum_list(dir, "rgb.txt");
  std::vector<Stamped> depth = read_tum_list(dir, "depth.txt");
  std::sort(depth.begin(), depth.end(), [](const Stamped& a, const Stamped& b) { return a.t < b.t; });

  // associate.py: every pair closer than the tolerance is a candidate; the closest pairs are
  // taken first and each image is used at most once. The tolerance window on the sorted depth
  // times keeps this O(n log n) for the usual 30 Hz streams.
  struct Candidate {
    double dt;
    std::size_t r, d;
  };
  std::vector<Candidate> candidates;
  for (std::size_t r = 0; r < rgb.size(); ++r) {
    auto it = std::lower_bound(depth.begin(), depth.end(), rgb[r].t - max_difference_s,
                               [](const Stamped& s, double t) { return s.t < t; });
    for (; it != depth.end() && it->t <= rgb[r].t + max_difference_s; ++it) {
      candidates.push_back({std::abs(it->t - rgb[r].t), r, static_cast<std::size_t>(it - depth.begin())});
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.dt < b.dt; });
  std::vector<bool> rgb_used(rgb.size(), false), depth_used(depth.size(), false);
  ImageSequence seq;
  seq.format = SequenceFormat::tum_rgbd;
  seq.stereo = false;
  for (const Candidate& c : candidates) {
    if (rgb_used[c.r] || depth_used[c.d]) continue;
    rgb_used[c.r] = depth_used[c.d] = true;
    seq.frames.push_back({rgb[c.r].t, rgb[c.r].path, {}, depth[c.d].path});
  }
  if (seq.frames.empty()) {
    char tol[32];
    std::snprintf(tol, sizeof tol, "%g", max_difference_s * 1000.0);
    throw std::runtime_error("TUM RGB-D dataset '" + dir.string() + "': no colour image has a depth image within " +
                             tol + " ms (empty sequence)");
  }
  seq.unmatched = static_cast<int>(rgb.size() - seq.frames.size());
  sort_by_time(seq);
  return seq;
}

ImageSequence read_euroc_sequence(const fs::path& dir) {
  require_dir(dir, "EuRoC dataset folder");
  require_dir(dir / "mav0", "EuRoC mav0 folder");
  auto left = read_euroc_list(dir / "mav0" / "cam0");
  std::error_code ec;
  const bool stereo = !fs::exists(dir / "mav0" / "depth0", ec) || fs::exists(dir / "mav0" / "cam1", ec);
  auto right = read_euroc_list(dir / "mav0" / (stereo ? "cam1" : "depth0"));
  const auto by_time = [](const auto& a, const auto& b) { return a.first < b.first; };
  std::sort(left.begin(), left.end(), by_time);
  std::sort(right.begin(), right.end(), by_time);
  ImageSequence seq;
  seq.format = SequenceFormat::euroc;
  seq.stereo = stereo;
  // The two cameras are hardware-synchronised: a pair has exactly equal timestamps.
  std::size_t j = 0;
  for (const auto& [ns, path] : left) {
    while (j < right.size() && right[j].first < ns) ++j;
    if (j < right.size() && right[j].first == ns) {
      SequenceFrame frame{static_cast<double>(ns) * 1e-9, path, {}, {}};
      (stereo ? frame.right : frame.depth) = right[j].second;
      seq.frames.push_back(frame);
      ++j;
    }
  }
  if (seq.frames.empty()) {
    throw std::runtime_error("EuRoC dataset '" + dir.string() + "': no cam0 image has a " + (stereo ? "cam1" : "depth0") +
                             " image with the same timestamp (empty sequence)");
  }
  seq.unmatched = static_cast<int>(left.size() - seq.frames.size());
  return seq;
}

ImageSequence read_vbic_sequence(const fs::path& dir) {
  require_dir(dir, "vbic frame folder");
  require_dir(dir / "colour", "colour image folder");
  std::error_code ec;
  ImageSequence seq;
  seq.format = SequenceFormat::vbic;
  seq.stereo = fs::is_directory(dir / "right", ec);
  if (!seq.stereo) require_dir(dir / "depth", "depth image folder (no right/ folder, so RGB-D)");
  const fs::path poses = dir / "poses.txt";
  int k = 0;
  for (const auto& [number, line] : content_lines(poses)) {
    std::istringstream in(line);
    std::vector<std::string> tokens;
    for (std::string t; in >> t;) tokens.push_back(t);
    if (tokens.size() != 8) fail_at(poses, number, "expected 't tx ty tz qx qy qz qw', got '" + line + "'");
    for (std::size_t i = 1; i < tokens.size(); ++i) {
      double v = 0;
      const auto [end, err] = std::from_chars(tokens[i].data(), tokens[i].data() + tokens[i].size(), v);
      if (err != std::errc() || end != tokens[i].data() + tokens[i].size() || !std::isfinite(v)) {
        fail_at(poses, number, "expected a number, got '" + tokens[i] + "'");
      }
    }
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", k);
    SequenceFrame f;
    f.timestamp_s = parse_seconds(poses, number, tokens[0]);
    f.colour = existing_image(poses, number, dir / "colour" / name);
    if (seq.stereo) {
      f.right = existing_image(poses, number, dir / "right" / name);
    } else {
      f.depth = existing_image(poses, number, dir / "depth" / name);
    }
    if (!seq.frames.empty() && !(f.timestamp_s > seq.frames.back().timestamp_s)) {
      fail_at(poses, number, "timestamps must increase (frame " + std::to_string(k) + " is not after the previous)");
    }
    seq.frames.push_back(std::move(f));
    ++k;
  }
  if (seq.frames.empty()) fail_at(poses, 0, "lists no frames (empty sequence)");
  return seq;
}

ImageSequence read_image_sequence(const fs::path& dir, SequenceFormat format) {
  switch (format) {
    case SequenceFormat::tum_rgbd: return read_tum_rgbd_sequence(dir);
    case SequenceFormat::euroc: return read_euroc_sequence(dir);
    case SequenceFormat::vbic: return read_vbic_sequence(dir);
  }
  throw std::invalid_argument("unknown dataset format");
}

namespace {

// One EuRoC sensor.yaml: intrinsics, resolution and T_BS of a pinhole camera without distortion.
struct EurocCamera {
  CameraCalibration calib;
  Eigen::Matrix4d T_BS = Eigen::Matrix4d::Identity();
  std::optional<double> depth_scale;
};

EurocCamera read_euroc_camera(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw std::runtime_error("EuRoC calibration '" + path.string() + "': no such file");
  const detail::YamlReader reader("EuRoC calibration", path);
  const YAML::Node root = reader.load();
  if (!root.IsMap()) reader.fail(root, "expected a map (a EuRoC sensor.yaml)");
  const auto list = [&](const char* key, std::size_t n) {
    const YAML::Node node = root[key];
    if (!node) reader.fail(root, std::string("missing '") + key + "'");
    if (!node.IsSequence() || node.size() != n) reader.fail(node, std::string("'") + key + "': expected a list of " + std::to_string(n) + " numbers");
    std::vector<double> out;
    for (const YAML::Node& v : node) out.push_back(reader.number(v, key));
    return out;
  };
  if (root["camera_model"] && root["camera_model"].Scalar() != "pinhole") {
    reader.fail(root["camera_model"], "camera_model '" + root["camera_model"].Scalar() + "': only pinhole images are read");
  }
  if (root["distortion_coefficients"]) {
    for (const double k : list("distortion_coefficients", root["distortion_coefficients"].size())) {
      if (k != 0) {
        reader.fail(root["distortion_coefficients"],
                    "distortion_coefficients are not all zero: the images must be undistorted and rectified first");
      }
    }
  }
  EurocCamera cam;
  const std::vector<double> K = list("intrinsics", 4), size = list("resolution", 2);
  for (const double v : size) {
    if (v != std::floor(v) || v < 1 || v > 65536) reader.fail(root["resolution"], "'resolution': expected whole pixels in [1, 65536]");
  }
  cam.calib.width = static_cast<int>(size[0]);
  cam.calib.height = static_cast<int>(size[1]);
  cam.calib.fx = K[0], cam.calib.fy = K[1], cam.calib.cx = K[2], cam.calib.cy = K[3];
  if (!(K[0] > 0 && K[1] > 0 && K[0] <= 1e6 && K[1] <= 1e6)) reader.fail(root["intrinsics"], "'intrinsics': focal lengths must be in (0, 1e6] px");
  const YAML::Node T = root["T_BS"];
  if (!T || !T.IsMap()) reader.fail(root, "missing 'T_BS' (cols, rows, data)");
  const YAML::Node data = T["data"];
  if (!data || !data.IsSequence() || data.size() != 16) reader.fail(T, "'T_BS': expected 'data' with 16 numbers (row-major 4 x 4)");
  for (int k = 0; k < 16; ++k) cam.T_BS(k / 4, k % 4) = reader.number(data[static_cast<std::size_t>(k)], "T_BS");
  if (root["depth_scale_per_metre"]) {
    cam.depth_scale = reader.number(root["depth_scale_per_metre"], "depth_scale_per_metre");
    if (!(*cam.depth_scale > 0)) reader.fail(root["depth_scale_per_metre"], "'depth_scale_per_metre': expected a number > 0");
  }
  return cam;
}

}  // namespace

CameraCalibration read_euroc_calibration(const fs::path& dir) {
  const fs::path mav0 = dir / "mav0";
  const EurocCamera left = read_euroc_camera(mav0 / "cam0" / "sensor.yaml");
  CameraCalibration out = left.calib;
  std::error_code ec;
  if (fs::exists(mav0 / "cam1", ec) || !fs::exists(mav0 / "depth0", ec)) {
    const fs::path right_yaml = mav0 / "cam1" / "sensor.yaml";
    const EurocCamera right = read_euroc_camera(right_yaml);
    if (right.calib.width != left.calib.width || right.calib.height != left.calib.height || right.calib.fx != left.calib.fx ||
        right.calib.fy != left.calib.fy || right.calib.cx != left.calib.cx || right.calib.cy != left.calib.cy) {
      throw std::runtime_error("EuRoC calibration '" + right_yaml.string() +
                               "': cam1's intrinsics differ from cam0's: the pair is not rectified");
    }
    // cam1 in cam0: a translation along x alone for a rectified pair.
    const Eigen::Matrix4d T_01 = left.T_BS.inverse() * right.T_BS;
    const bool rectified = (T_01.topLeftCorner<3, 3>() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
                           std::abs(T_01(1, 3)) < 1e-6 && std::abs(T_01(2, 3)) < 1e-6 && T_01(0, 3) > 0;
    if (!rectified) {
      throw std::runtime_error("EuRoC calibration '" + right_yaml.string() +
                               "': cam1 is not cam0 moved along its x axis (T_BS): the pair is not rectified");
    }
    out.baseline_m = T_01(0, 3);
  } else {
    const EurocCamera depth = read_euroc_camera(mav0 / "depth0" / "sensor.yaml");
    if (!depth.depth_scale) {
      throw std::runtime_error("EuRoC calibration '" + (mav0 / "depth0" / "sensor.yaml").string() + "': missing 'depth_scale_per_metre'");
    }
    out.depth_scale = depth.depth_scale;
  }
  return out;
}

CameraCalibration read_camera_calibration(const fs::path& path) {
  const detail::YamlReader reader("calibration", path);
  const YAML::Node root = reader.load();
  reader.check_map(root, "calibration", {"fx", "fy", "cx", "cy", "width", "height", "baseline", "depth_scale", "mode"});
  const auto required = [&](const char* key) {
    const YAML::Node n = root[key];
    if (!n) reader.fail(root, std::string("missing '") + key + "' (needed: fx, fy, cx, cy, width, height)");
    return std::make_pair(n, reader.number(n, key));
  };
  const auto positive = [&](const char* key) {
    const auto [n, v] = required(key);
    if (!(v > 0)) reader.fail(n, std::string("'") + key + "': expected a number > 0, got " + n.Scalar());
    return v;
  };
  const auto size = [&](const char* key) {
    const auto [n, v] = required(key);
    if (v != std::floor(v) || v < 1 || v > 65536) {
      reader.fail(n, std::string("'") + key + "': expected a whole number of pixels in [1, 65536], got " + n.Scalar());
    }
    return static_cast<int>(v);
  };
  CameraCalibration c;
  c.width = size("width");
  c.height = size("height");
  // A focal length of a million pixels is a 0.04° view of a 640 px image: beyond it, a typo.
  const auto focal = [&](const char* key) {
    const double f = positive(key);
    if (f > 1e6) reader.fail(root[key], std::string("'") + key + "': expected a focal length in (0, 1e6] px, got " + root[key].Scalar());
    return f;
  };
  c.fx = focal("fx");
  c.fy = focal("fy");
  // The principal point lies in the image (in pixels, 0 at the first pixel's corner or centre).
  const auto principal = [&](const char* key, int extent, const char* side) {
    const auto [n, v] = required(key);
    if (v < 0 || v > extent) {
      reader.fail(n, std::string("'") + key + "': expected a principal point inside the image, in [0, " +
                         std::to_string(extent) + "] px (the " + side + "), got " + n.Scalar());
    }
    return v;
  };
  c.cx = principal("cx", c.width, "width");
  c.cy = principal("cy", c.height, "height");
  if (const YAML::Node n = root["baseline"]) {
    const double b = reader.number(n, "baseline");
    if (b < 0) reader.fail(n, "'baseline': expected metres >= 0, got " + n.Scalar());
    c.baseline_m = b;
  }
  if (const YAML::Node n = root["depth_scale"]) {
    const double s = reader.number(n, "depth_scale");
    if (!(s > 0)) reader.fail(n, "'depth_scale': expected a depth PNG value per metre > 0, got " + n.Scalar());
    c.depth_scale = s;
  }
  return c;
}

}  // namespace vbic::io
