#pragma once
// Reading YAML files whose every value is checked against what its key expects, with the line
// of each error (yaml-cpp's Mark), so a typo is found without guessing. Private to vbic_io.

#include "vbic/geometry/se3.hpp"
#include "yaml_documents.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace vbic::io::detail {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxDepth = 64;  // of nested maps and lists: a few suffice for every file read here

class YamlReader {
 public:
  /// `kind` names the file in messages ("scene", "scenario").
  YamlReader(std::string kind, std::filesystem::path path) : kind_(std::move(kind)), path_(std::move(path)) {}

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const {
    for (const auto& [value, origin] : origins_) {
      if (holds(value, at)) throw std::runtime_error(origin + ": " + what);
    }
    fail(at.Mark(), what);
  }

  /// Marks `value`, and everything under it, as given elsewhere than in the file (a command
  /// line's "--set 'key=value'"): an error found in it names `origin`, not a line of the file
  /// (its marks count lines of the override's own text).
  void add_origin(const YAML::Node& value, std::string origin) { origins_.emplace_back(value, std::move(origin)); }
  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& what) const {
    std::string where = kind_ + " '" + path_.string() + "'";
    if (mark.line >= 0) where += " line " + std::to_string(mark.line + 1);
    throw std::runtime_error(where + ": " + what);
  }

  /// `node` must be a map whose keys are all in `allowed`.
  void check_map(const YAML::Node& node, const std::string& what, std::initializer_list<const char*> allowed) const {
    if (!node.IsMap()) fail(node, what + ": expected a map");
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.Scalar();
      bool known = false;
      std::string list;
      for (const char* a : allowed) {
        known = known || key == a;
        list += list.empty() ? a : std::string(", ") + a;
      }
      if (!known) fail(it->first, "unknown key '" + key + "' in " + what + " (expected one of: " + list + ")");
    }
  }

  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, "'" + key + "': expected a number");
    double value = 0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, "'" + key + "': expected a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(value)) fail(node, "'" + key + "': expected a finite number, got '" + node.Scalar() + "'");
    return value;
  }

  double fraction(const YAML::Node& node, const std::string& key) const {
    const double value = number(node, key);
    if (value < 0 || value > 1) fail(node, "'" + key + "': expected a value in [0, 1], got " + node.Scalar());
    return value;
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != N) {
      fail(node, "'" + key + "': expected a list of " + std::to_string(N) + " numbers");
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = number(node[i], key);
    return v;
  }

  geometry::Posed pose(const YAML::Node& node) const {
    check_map(node, "pose", {"position", "orientation_wxyz", "rpy_deg"});
    geometry::Posed X = geometry::Posed::Identity();
    if (node["position"]) X.translation() = vector<3>(node["position"], "position");
    if (node["orientation_wxyz"] && node["rpy_deg"]) {
      fail(node["rpy_deg"], "pose: give either 'orientation_wxyz' or 'rpy_deg', not both");
    }
    if (const YAML::Node q_node = node["orientation_wxyz"]) {
      const Eigen::Vector4d wxyz = vector<4>(q_node, "orientation_wxyz");
      if (std::abs(wxyz.norm() - 1) > 1e-3) {
        fail(q_node, "'orientation_wxyz': expected a unit quaternion, got norm " + std::to_string(wxyz.norm()));
      }
      X.linear() = Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized().toRotationMatrix();
    }
    if (const YAML::Node rpy_node = node["rpy_deg"]) {
      // Fixed axes x, y, z (REP-103): R = Rz(yaw) Ry(pitch) Rx(roll).
      const Eigen::Vector3d rpy = vector<3>(rpy_node, "rpy_deg") * (kPi / 180);
      X.linear() = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
    }
    return X;
  }

  std::string text(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, "'" + key + "': expected a string");
    return node.Scalar();
  }

  bool boolean(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, "'" + key + "': expected true or false");
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      fail(node, "'" + key + "': expected true or false, got '" + node.Scalar() + "'");
    }
  }

  /// A file path relative to this file's folder, which must exist.
  std::filesystem::path existing_file(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar() || node.Scalar().empty()) fail(node, "'" + key + "': expected a file path");
    std::filesystem::path p(node.Scalar());
    if (p.is_relative()) p = path_.parent_path() / p;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec)) fail(node, "'" + key + "': file '" + p.string() + "' not found");
    return p;
  }

  /// Parses the file; syntax errors carry their line. The file must hold one YAML document
  /// whose maps never repeat a key (see check_unique_keys).
  [[nodiscard]] YAML::Node load() const {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path_, ec)) fail(YAML::Mark::null_mark(), "no such file");
    std::ifstream in(path_, std::ios::binary);
    if (!in) fail(YAML::Mark::null_mark(), "cannot open for reading");
    std::ostringstream buffer;
    buffer << in.rdbuf();
    const std::string text = buffer.str();
    YamlDocuments documents;
    YAML::Node root;
    try {
      documents = scan_yaml_documents(text);
      if (documents.stuck) {
        const std::size_t at = static_cast<std::size_t>(std::max(documents.stuck_at.pos, 0));
        std::string snippet;
        for (std::size_t i = at; i < text.size() && snippet.size() < 20 && text[i] != '\n'; ++i) {
          snippet += (text[i] >= 32 && text[i] < 127) ? text[i] : '?';
        }
        fail(documents.stuck_at, "YAML syntax error: cannot read what starts here ('" + snippet +
                                     "'); expected a key, a value or '- ' item");
      }
      // A second document would be ignored by every reader of the first: reject it.
      if (documents.count > 1) {
        fail(documents.second, "a second YAML document (after '---'); expected one document per file");
      }
      if (documents.count == 1) root = YAML::Load(text);
    } catch (const YAML::DeepRecursion& e) {
      fail(e.mark, "nested " + std::to_string(e.depth()) + " levels deep, more than the YAML reader takes; "
                   "expected a few levels of maps and lists");
    } catch (const YAML::ParserException& e) {
      fail(e.mark, "YAML syntax error: " + e.msg);
    } catch (const YAML::Exception& e) {
      fail(e.mark, e.msg);
    }
    check_unique_keys(root, [this](const YAML::Mark& mark, const std::string& what) { fail(mark, what); });
    return root;
  }

  /// yaml-cpp keeps every pair of a map, but `map[key]` finds the first: a repeated key would
  /// be taken silently (the first winning). Rejects one anywhere under `node`, through
  /// `report(mark, message)`, which must throw.
  // Whether `at` is `tree` or a node under it (by identity, not by value).
  static bool holds(const YAML::Node& tree, const YAML::Node& at, int depth = 0) {
    try {
      if (tree.is(at)) return true;
    } catch (const YAML::Exception&) {
      return false;  // an invalid node is under nothing
    }
    if (depth > kMaxDepth) return false;
    if (tree.IsMap()) {
      for (auto it = tree.begin(); it != tree.end(); ++it) {
        if (holds(it->first, at, depth + 1) || holds(it->second, at, depth + 1)) return true;
      }
    } else if (tree.IsSequence()) {
      for (const YAML::Node& item : tree) {
        if (holds(item, at, depth + 1)) return true;
      }
    }
    return false;
  }

  template <class Report>
  static void check_unique_keys(const YAML::Node& node, const Report& report, int depth = 0) {
    if (depth > kMaxDepth) report(node.Mark(), "nested deeper than " + std::to_string(kMaxDepth) + " levels");
    if (node.IsMap()) {
      std::map<std::string, int> first_line;
      for (auto it = node.begin(); it != node.end(); ++it) {
        const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string();
        if (!it->first.IsScalar()) report(it->first.Mark(), "a map key must be a plain name");
        const auto [at, fresh] = first_line.emplace(key, it->first.Mark().line + 1);
        if (!fresh) {
          report(it->first.Mark(), "duplicate key '" + key + "' (first given on line " + std::to_string(at->second) +
                                       "); expected each key once");
        }
        check_unique_keys(it->second, report, depth + 1);
      }
    } else if (node.IsSequence()) {
      for (const YAML::Node& item : node) check_unique_keys(item, report, depth + 1);
    }
  }

 private:
  std::string kind_;
  std::filesystem::path path_;
  std::vector<std::pair<YAML::Node, std::string>> origins_;
};

}  // namespace vbic::io::detail
