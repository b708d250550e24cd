#include "vbic/planning/curve_spec.hpp"

#include "vbic/geometry/point_cloud.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <climits>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vbic::planning {
namespace {

struct KindInfo {
  std::string_view kind;
  std::vector<std::string_view> keys;  // in the order the usage text gives them
};

const std::array<KindInfo, 6>& known_kinds() {
  static const std::array<KindInfo, 6> kinds = {{{"circle", {"r"}},
                                                 {"ellipse", {"a", "b"}},
                                                 {"line", {"length"}},
                                                 {"lemniscate", {"a"}},
                                                 {"raster", {"width", "height", "lines"}},
                                                 {"polyline", {}}}};
  return kinds;
}

std::string join(const std::vector<std::string_view>& items) {
  std::string out;
  for (const auto item : items) out += (out.empty() ? "" : ", ") + std::string(item);
  return out;
}

const KindInfo& find_kind(std::string_view kind) {
  for (const auto& info : known_kinds()) {
    if (info.kind == kind) return info;
  }
  std::vector<std::string_view> names;
  for (const auto& info : known_kinds()) names.push_back(info.kind);
  throw std::invalid_argument("curve spec: unknown curve kind '" + std::string(kind) +
                              "' (known: " + join(names) + ")");
}

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

/// A finite number filling all of `text`, or an error message saying what was wrong.
double parse_number(std::string_view text, const std::string& context) {
  std::string_view t = trim(text);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);  // from_chars rejects a leading '+'
  double value = 0.0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
  if (t.empty() || ec != std::errc() || end != t.data() + t.size() || !std::isfinite(value)) {
    std::string why = "a finite number";
    if (ec == std::errc() && end != t.data() + t.size()) {
      why += " (trailing '" + std::string(end, t.data() + t.size()) + "')";
    }
    throw std::invalid_argument(context + ": expected " + why + ", got '" + std::string(text) +
                                "'");
  }
  return value;
}

/// Checks that `params` has exactly the kind's keys; shared by parsing and make_curve.
void check_keys(const KindInfo& info, const std::map<std::string, double>& params) {
  for (const auto& [key, value] : params) {
    if (std::find(info.keys.begin(), info.keys.end(), key) == info.keys.end()) {
      throw std::invalid_argument(std::string(info.kind) + ": unknown key '" + key +
                                  "' (expected: " + join(info.keys) + ")");
    }
  }
  for (const auto key : info.keys) {
    if (params.find(std::string(key)) == params.end()) {
      throw std::invalid_argument(std::string(info.kind) + ": missing key '" + std::string(key) +
                                  "' (expected: " + join(info.keys) + ")");
    }
  }
}

}  // namespace

CurveSpec parse_curve_spec(std::string_view text) {
  const auto colon = text.find(':');
  if (colon == std::string_view::npos) {
    throw std::invalid_argument(
        "curve spec: expected 'kind:key=value,...' (e.g. circle:r=0.2) or 'polyline:PATH', got '" +
        std::string(text) + "'");
  }
  CurveSpec spec;
  const KindInfo& info = find_kind(trim(text.substr(0, colon)));
  spec.kind = info.kind;
  const std::string_view rest = trim(text.substr(colon + 1));
  if (spec.kind == "polyline") {
    if (rest.empty()) throw std::invalid_argument("polyline: expected a CSV path after ':'");
    spec.path = rest;
    return spec;
  }
  std::string_view items = rest;
  while (!items.empty()) {
    const auto comma = items.find(',');
    const std::string_view item = trim(items.substr(0, comma));
    items = comma == std::string_view::npos ? std::string_view{} : items.substr(comma + 1);
    if (item.empty() || (comma != std::string_view::npos && trim(items).empty())) {
      throw std::invalid_argument(spec.kind + ": empty parameter in '" + std::string(text) +
                                  "' (expected: " + join(info.keys) + ")");
    }
    const auto eq = item.find('=');
    if (eq == std::string_view::npos) {
      throw std::invalid_argument(spec.kind + ": expected key=value, got '" + std::string(item) +
                                  "'");
    }
    const std::string key(trim(item.substr(0, eq)));
    if (std::find(info.keys.begin(), info.keys.end(), key) == info.keys.end()) {
      throw std::invalid_argument(spec.kind + ": unknown key '" + key +
                                  "' (expected: " + join(info.keys) + ")");
    }
    const double value = parse_number(item.substr(eq + 1), spec.kind + ": value of '" + key + "'");
    if (!spec.params.emplace(key, value).second) {
      throw std::invalid_argument(spec.kind + ": key '" + key + "' given twice");
    }
  }
  check_keys(info, spec.params);
  return spec;
}

std::unique_ptr<Curve> make_curve(const CurveSpec& spec,
                                  const std::vector<Eigen::Vector2d>& polyline_points) {
  const KindInfo& info = find_kind(spec.kind);
  check_keys(info, spec.params);
  if (spec.kind == "polyline") {
    if (polyline_points.empty()) {
      throw std::invalid_argument("polyline: expected the points read from '" + spec.path +
                                  "', got none (the caller loads the file)");
    }
    return make_polyline(polyline_points);
  }
  if (!polyline_points.empty()) {
    throw std::invalid_argument(spec.kind + ": expected no polyline points, got " +
                                std::to_string(polyline_points.size()));
  }
  const auto& p = spec.params;
  if (spec.kind == "circle") return make_circle(p.at("r"));
  if (spec.kind == "ellipse") return make_ellipse(p.at("a"), p.at("b"));
  if (spec.kind == "line") return make_line(p.at("length"));
  if (spec.kind == "lemniscate") return make_lemniscate(p.at("a"));
  const double lines = p.at("lines");  // raster: the only kind left
  if (!(std::floor(lines) == lines && std::abs(lines) <= INT_MAX)) {
    std::ostringstream got;
    got << lines;
    throw std::invalid_argument("raster: expected 'lines' to be a whole number, got " + got.str());
  }
  return make_raster(p.at("width"), p.at("height"), static_cast<int>(lines));
}

std::vector<Eigen::Vector2d> parse_polyline_csv(std::istream& in, std::string_view source_name) {
  const std::string source(source_name);
  std::vector<Eigen::Vector2d> points;
  std::string raw;
  bool header_allowed = true;
  int previous_line = 0;
  for (int line_no = 1; std::getline(in, raw); ++line_no) {
    std::string_view line(raw);
    line = trim(line.substr(0, line.find('#')));
    if (line.empty()) continue;
    const std::string where = source + ":" + std::to_string(line_no);
    const auto comma = line.find(',');
    if (header_allowed && comma != std::string_view::npos) {
      const auto is = [](std::string_view s, char c) { return s.size() == 1 && (s[0] | 0x20) == c; };
      header_allowed = false;
      if (is(trim(line.substr(0, comma)), 'x') && is(trim(line.substr(comma + 1)), 'y')) continue;
    }
    header_allowed = false;
    if (comma == std::string_view::npos || line.find(',', comma + 1) != std::string_view::npos) {
      throw std::invalid_argument(where + ": expected 'x,y' (two numbers, metres), got '" +
                                  std::string(line) + "'");
    }
    const Eigen::Vector2d p(parse_number(line.substr(0, comma), where + ": x"),
                            parse_number(line.substr(comma + 1), where + ": y"));
    // A 1e300 is finite but no drawing: its arc length overflows the curve's parameter range.
    for (int k = 0; k < 2; ++k) {
      if (std::abs(p[k]) > geometry::kMaxCoordinate_m) {
        std::ostringstream text;
        text << where << ": " << (k == 0 ? 'x' : 'y') << ": expected a coordinate within ±" << geometry::kMaxCoordinate_m
             << " m, got " << p[k];
        throw std::invalid_argument(text.str());
      }
    }
    if (!points.empty() && (p - points.back()).norm() <= 1e-12) {
      throw std::invalid_argument(where + ": expected a point different from the previous one (line " +
                                  std::to_string(previous_line) + "), got the same point");
    }
    points.push_back(p);
    previous_line = line_no;
  }
  if (in.bad()) throw std::invalid_argument(source + ": read error");
  if (points.size() < 2) {
    throw std::invalid_argument(source + ": expected at least 2 points, got " +
                                std::to_string(points.size()));
  }
  return points;
}

}  // namespace vbic::planning
