#include "vbic/planning/curve_spec.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

namespace vbic::planning {
namespace {

template <typename F>
void expect_throws_with(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "expected std::invalid_argument mentioning '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

std::vector<Eigen::Vector2d> parse_csv(const std::string& text) {
  std::istringstream in(text);
  return parse_polyline_csv(in, "path.csv");
}

TEST(ParseCurveSpec, ParsesEveryKind) {
  const CurveSpec circle = parse_curve_spec("circle:r=0.2");
  EXPECT_EQ(circle.kind, "circle");
  EXPECT_EQ(circle.params.at("r"), 0.2);
  const CurveSpec ellipse = parse_curve_spec("ellipse:a=0.3,b=0.1");
  EXPECT_EQ(ellipse.params.at("a"), 0.3);
  EXPECT_EQ(ellipse.params.at("b"), 0.1);
  EXPECT_EQ(parse_curve_spec("line:length=0.5").params.at("length"), 0.5);
  EXPECT_EQ(parse_curve_spec("lemniscate:a=3e-1").params.at("a"), 0.3);
  const CurveSpec raster = parse_curve_spec("raster: width = 0.4 , height=+0.3,lines=5");
  EXPECT_EQ(raster.params.size(), 3u);
  EXPECT_EQ(raster.params.at("lines"), 5.0);
  EXPECT_EQ(raster.params.at("height"), 0.3);
  const CurveSpec poly = parse_curve_spec("polyline:data/my path,v2.csv");
  EXPECT_EQ(poly.kind, "polyline");
  EXPECT_EQ(poly.path, "data/my path,v2.csv");
  EXPECT_TRUE(poly.params.empty());
}

TEST(ParseCurveSpec, NamesTheProblem) {
  expect_throws_with([] { (void)parse_curve_spec("spiral:r=1"); },
                     "unknown curve kind 'spiral' (known: circle, ellipse, line, lemniscate, "
                     "raster, polyline)");
  expect_throws_with([] { (void)parse_curve_spec("circle"); }, "expected 'kind:key=value");
  expect_throws_with([] { (void)parse_curve_spec(""); }, "got ''");
  expect_throws_with([] { (void)parse_curve_spec("circle:radius=1"); },
                     "unknown key 'radius' (expected: r)");
  expect_throws_with([] { (void)parse_curve_spec("ellipse:a=0.3"); }, "missing key 'b'");
  expect_throws_with([] { (void)parse_curve_spec("circle:"); }, "missing key 'r'");
  expect_throws_with([] { (void)parse_curve_spec("circle:r=abc"); }, "a finite number");
  expect_throws_with([] { (void)parse_curve_spec("circle:r=nan"); }, "got 'nan'");
  expect_throws_with([] { (void)parse_curve_spec("circle:r=inf"); }, "finite");
  expect_throws_with([] { (void)parse_curve_spec("circle:r=1e999"); }, "finite");
  expect_throws_with([] { (void)parse_curve_spec("circle:r=0.2m"); }, "trailing 'm'");
  expect_throws_with([] { (void)parse_curve_spec("circle:r="); }, "value of 'r'");
  expect_throws_with([] { (void)parse_curve_spec("circle:r=0.2,"); }, "empty parameter");
  expect_throws_with([] { (void)parse_curve_spec("ellipse:a=1,,b=2"); }, "empty parameter");
  expect_throws_with([] { (void)parse_curve_spec("circle:r"); }, "expected key=value, got 'r'");
  expect_throws_with([] { (void)parse_curve_spec("circle:r=1,r=2"); }, "given twice");
  expect_throws_with([] { (void)parse_curve_spec("polyline:"); }, "expected a CSV path");
}

TEST(MakeCurve, BuildsWhatTheSpecSays) {
  const auto circle = make_curve(parse_curve_spec("circle:r=0.2"));
  EXPECT_EQ(circle->describe(), "circle(r=0.2 m)");
  EXPECT_NEAR(circle->point(0.0).x(), 0.2, 1e-15);
  const auto raster = make_curve(parse_curve_spec("raster:width=0.4,height=0.3,lines=5"));
  EXPECT_NEAR(raster->theta_end(), 2.3, 1e-14);
  const auto line = make_curve(parse_curve_spec("line:length=0.5"));
  EXPECT_NEAR(line->theta_end(), 0.25, 1e-15);
  EXPECT_NO_THROW((void)make_curve(parse_curve_spec("ellipse:a=0.3,b=0.1")));
  EXPECT_NO_THROW((void)make_curve(parse_curve_spec("lemniscate:a=0.3")));
  const auto poly = make_curve(parse_curve_spec("polyline:p.csv"), {{0, 0}, {0.1, 0}});
  EXPECT_NEAR(poly->theta_end(), 0.1, 1e-15);
}

TEST(MakeCurve, RejectsInconsistentRequests) {
  expect_throws_with([] { (void)make_curve(parse_curve_spec("circle:r=-1")); }, "got -1");
  expect_throws_with([] { (void)make_curve(parse_curve_spec("raster:width=1,height=1,lines=2.5")); },
                     "whole number, got 2.5");
  expect_throws_with([] { (void)make_curve(parse_curve_spec("raster:width=1,height=1,lines=0")); },
                     "lines");
  expect_throws_with([] { (void)make_curve(parse_curve_spec("polyline:p.csv")); },
                     "the caller loads the file");
  expect_throws_with([] { (void)make_curve(parse_curve_spec("circle:r=1"), {{0, 0}, {1, 0}}); },
                     "expected no polyline points");
  expect_throws_with([] { (void)make_curve(CurveSpec{"circle", {}, ""}); }, "missing key 'r'");
  expect_throws_with([] { (void)make_curve(CurveSpec{"blob", {}, ""}); }, "unknown curve kind");
}

TEST(ParsePolylineCsv, AcceptsHeaderCommentsAndBlankLines) {
  const auto pts = parse_csv("# a square corner\r\n x , y \n\n0,0\n0.1, 0 # right\n\n0.1,0.2\r\n");
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_TRUE(pts[1].isApprox(Eigen::Vector2d(0.1, 0.0)));
  EXPECT_TRUE(pts[2].isApprox(Eigen::Vector2d(0.1, 0.2)));
  EXPECT_EQ(parse_csv("1,2\n3,4").size(), 2u);  // no header, no final newline
}

TEST(ParsePolylineCsv, ErrorsNameTheSourceAndLine) {
  expect_throws_with([] { (void)parse_csv("x,y\n0,0\n1;2\n"); }, "path.csv:3: expected 'x,y'");
  expect_throws_with([] { (void)parse_csv("0,0\n1,2,3\n"); }, "path.csv:2:");
  expect_throws_with([] { (void)parse_csv("0,0\n1,abc\n"); }, "path.csv:2: y: expected a finite");
  expect_throws_with([] { (void)parse_csv("0,0\ninf,1\n"); }, "path.csv:2: x");
  expect_throws_with([] { (void)parse_csv("0,0\n1,1\nx,y\n"); }, "path.csv:3:");  // late header
  expect_throws_with([] { (void)parse_csv("0,0\n\n0,0\n"); },
                     "path.csv:3: expected a point different from the previous one (line 1)");
  expect_throws_with([] { (void)parse_csv("x,y\n1,1\n"); },
                     "path.csv: expected at least 2 points, got 1");
  expect_throws_with([] { (void)parse_csv(""); }, "got 0");
  // Finite but no drawing: the arc length would overflow the curve's parameter (issue 14).
  expect_throws_with([] { (void)parse_csv("0,0\n1e300,0\n"); }, "path.csv:2: x: expected a coordinate within ±1e+06 m, got 1e+300");
  expect_throws_with([] { (void)parse_csv("0,0\n0,-2e6\n"); }, "path.csv:2: y: expected a coordinate within");
}

TEST(CurveSpec, RejectsEmptyNonFiniteAndHugeInputs) {
  const auto spec = [](std::string kind, std::map<std::string, double> params, std::string path = {}) {
    return CurveSpec{std::move(kind), std::move(params), std::move(path)};
  };
  std::istringstream empty_csv(""), nan_csv("0,0\nnan,1\n"), huge_csv("0,0\n1e300,0\n");
  vbic::testing::expect_all_rejected({
      {"empty text", [] { (void)parse_curve_spec(""); }, "kind:key=value"},
      {"only a colon", [] { (void)parse_curve_spec(":"); }, "kind"},
      {"NaN radius", [] { (void)parse_curve_spec("circle:r=nan"); }, "finite"},
      {"inf radius", [] { (void)parse_curve_spec("circle:r=inf"); }, "finite"},
      {"1e400 radius", [] { (void)parse_curve_spec("circle:r=1e400"); }, "finite"},
      {"1e300 radius", [] { (void)make_curve(parse_curve_spec("circle:r=1e300")); }, "radius"},
      {"1e300 lines", [] { (void)make_curve(parse_curve_spec("raster:width=1,height=1,lines=1e300")); }, "lines"},
      {"hand-made spec without its key", [&] { (void)make_curve(spec("circle", {})); }, "'r'"},
      {"hand-made spec with a NaN", [&] { (void)make_curve(spec("circle", {{"r", std::nan("")}})); }, "finite"},
      {"hand-made unknown kind", [&] { (void)make_curve(spec("spiral", {{"r", 1.0}})); }, "spiral"},
      {"hand-made empty kind", [&] { (void)make_curve(spec("", {})); }, "kind"},
      {"polyline without points", [&] { (void)make_curve(spec("polyline", {}, "p.csv")); }, "polyline"},
      {"points for a circle", [&] { (void)make_curve(spec("circle", {{"r", 1.0}}), {{0, 0}, {1, 0}}); }, "circle"},
      {"empty CSV", [&] { (void)parse_polyline_csv(empty_csv, "p.csv"); }, "p.csv"},
      {"NaN in CSV", [&] { (void)parse_polyline_csv(nan_csv, "p.csv"); }, "p.csv:2"},
      {"1e300 in CSV", [&] { (void)parse_polyline_csv(huge_csv, "p.csv"); }, "p.csv:2"},
  });
}

}  // namespace
}  // namespace vbic::planning
