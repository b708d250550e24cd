#pragma once
/// \file
/// Text specifications of desired curves, as given on the command line:
///   circle:r=0.2            ellipse:a=0.3,b=0.1        line:length=0.5
///   lemniscate:a=0.3        raster:width=0.4,height=0.3,lines=5
///   polyline:path.csv       (the caller reads the CSV, e.g. with parse_polyline_csv)
/// Sizes are metres. The planning module does no file I/O: it parses streams it is given.

#include "vbic/planning/curve.hpp"

#include <Eigen/Core>

#include <istream>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace vbic::planning {

/// A parsed curve specification. `params` holds the numeric keys (metres, or a count for
/// `lines`); `path` is set only for kind "polyline" (everything after "polyline:", verbatim).
struct CurveSpec {
  std::string kind;
  std::map<std::string, double> params;
  std::string path;
};

/// Parses "kind:key=value,..." or "polyline:PATH". Spaces around keys and values are ignored.
/// Throws std::invalid_argument naming the problem: a missing ':', an unknown kind (the message
/// lists the known ones), an unknown, repeated or missing key (listing the expected keys), a
/// value that is not a finite number or has trailing characters, an empty parameter or path.
[[nodiscard]] CurveSpec parse_curve_spec(std::string_view text);

/// Builds the curve a spec describes. For "polyline", `polyline_points` are the points the
/// caller loaded from `spec.path`; for other kinds it must be empty. Throws
/// std::invalid_argument for an invalid spec (as parse_curve_spec would), `lines` that is not a
/// whole number, points given to a non-polyline kind, and whatever the factory rejects.
[[nodiscard]] std::unique_ptr<Curve> make_curve(
    const CurveSpec& spec, const std::vector<Eigen::Vector2d>& polyline_points = {});

/// Reads a polyline CSV: one "x,y" point per line (metres). Blank lines, '#' comments (whole
/// line or after the values), surrounding spaces, CRLF endings and one header line "x,y" before
/// the first point are accepted. Throws std::invalid_argument whose message starts with
/// "<source_name>:<line>:" for a malformed or non-finite value, one beyond ±1e6 m
/// (geometry::kMaxCoordinate_m), or a point repeating the previous one, and "<source_name>:"
/// when fewer than 2 points were read.
[[nodiscard]] std::vector<Eigen::Vector2d> parse_polyline_csv(std::istream& in,
                                                              std::string_view source_name);

}  // namespace vbic::planning
