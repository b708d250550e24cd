// ImageRectifier against ground truth: known 3D points projected through a known lens and a
// pair that is not rectified (cv::projectPoints, cv::fisheye::projectPoints), drawn as small
// blobs into the raw images; after rectification each blob must land on the same row in both
// images, at the disparity fx' b / Z the baseline implies, and where the rectified camera
// projects the point, within a fraction of a pixel.
#include "vbic/perception/image_rectifier.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbic::perception {
namespace {

io::CameraModel camera(double fx, double fy, double cx, double cy, io::DistortionModel model, std::vector<double> k) {
  io::CameraModel c;
  c.width = 640, c.height = 480;
  c.fx = fx, c.fy = fy, c.cx = cx, c.cy = cy;
  c.distortion = model;
  c.coefficients = std::move(k);
  return c;
}

geometry::Posed pose(double roll_deg, double pitch_deg, double yaw_deg, const Eigen::Vector3d& t) {
  const double d = 3.14159265358979323846 / 180.0;
  geometry::Posed X = geometry::Posed::Identity();
  X.linear() = (Eigen::AngleAxisd(yaw_deg * d, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch_deg * d, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll_deg * d, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = t;
  return X;
}

// Points of the left camera's frame on a grid across the view, at depths 0.6–2.5 m.
std::vector<Eigen::Vector3d> grid_points() {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double Z = 0.6 + 0.08 * (i * 4 + j);
      p.emplace_back((-0.45 + 0.18 * i) * Z, (-0.3 + 0.2 * j) * Z, Z);
    }
  }
  return p;
}

// Raw pixels of p_C through the camera's lens, by OpenCV's own projection.
std::vector<Eigen::Vector2d> project(const io::CameraModel& c, const std::vector<Eigen::Vector3d>& p_C) {
  cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  cv::Mat D(1, static_cast<int>(c.coefficients.size()), CV_64F);
  for (int k = 0; k < D.cols; ++k) D.at<double>(0, k) = c.coefficients[static_cast<std::size_t>(k)];
  std::vector<cv::Point3d> obj;
  for (const Eigen::Vector3d& p : p_C) obj.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> px;
  if (c.distortion == io::DistortionModel::equidistant) {
    cv::fisheye::projectPoints(obj, px, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D);
  } else {
    cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, px);
  }
  std::vector<Eigen::Vector2d> out;
  for (const cv::Point2d& q : px) out.emplace_back(q.x, q.y);
  return out;
}

// Gaussian blobs (σ 1.5 px) at sub-pixel centres on black.
io::RgbImage blobs(const std::vector<Eigen::Vector2d>& centres) {
  io::RgbImage im{640, 480, std::vector<std::uint8_t>(640 * 480 * 3, 0)};
  std::vector<double> acc(640 * 480, 0.0);
  for (const Eigen::Vector2d& c : centres) {
    for (int v = static_cast<int>(c.y()) - 6; v <= static_cast<int>(c.y()) + 6; ++v) {
      for (int u = static_cast<int>(c.x()) - 6; u <= static_cast<int>(c.x()) + 6; ++u) {
        if (u < 0 || v < 0 || u >= 640 || v >= 480) continue;
        const double r2 = (u - c.x()) * (u - c.x()) + (v - c.y()) * (v - c.y());
        acc[static_cast<std::size_t>(v) * 640 + u] += 250.0 * std::exp(-r2 / (2 * 1.5 * 1.5));
      }
    }
  }
  for (std::size_t i = 0; i < acc.size(); ++i) {
    const auto g = static_cast<std::uint8_t>(std::min(255.0, std::round(acc[i])));
    im.rgb[3 * i] = im.rgb[3 * i + 1] = im.rgb[3 * i + 2] = g;
  }
  return im;
}

// The intensity centroid of the blob near `guess` (a 11 x 11 window).
Eigen::Vector2d centroid(const io::RgbImage& im, const Eigen::Vector2d& guess) {
  double s = 0, su = 0, sv = 0;
  for (int v = static_cast<int>(std::round(guess.y())) - 5; v <= static_cast<int>(std::round(guess.y())) + 5; ++v) {
    for (int u = static_cast<int>(std::round(guess.x())) - 5; u <= static_cast<int>(std::round(guess.x())) + 5; ++u) {
      if (u < 0 || v < 0 || u >= im.width || v >= im.height) continue;
      const double w = im.pixel(u, v)[0];
      s += w, su += w * u, sv += w * v;
    }
  }
  return s > 0 ? Eigen::Vector2d(su / s, sv / s) : Eigen::Vector2d(-1e9, -1e9);
}

struct PairCase {
  io::RigCalibration rig;
  std::vector<Eigen::Vector3d> p_L;
};

PairCase radtan_pair() {
  PairCase c;
  c.rig.format = "test";
  c.rig.left = camera(460, 459, 322, 238, io::DistortionModel::radial_tangential, {-0.28, 0.08, 0.0003, -0.0002});
  c.rig.right = camera(464, 463, 317, 242, io::DistortionModel::radial_tangential, {-0.27, 0.075, -0.0002, 0.0001, 0.001});
  c.rig.X_LR = pose(0.6, -0.8, 0.5, {0.05, 0.0006, -0.0004});
  c.p_L = grid_points();
  return c;
}

// Every point: same row in both rectified images, the disparity fx' b / Z_Q, and where the
// rectified pinhole puts it.
void expect_rectified(const PairCase& c, const ImageRectifier& rectifier, double tolerance_px) {
  const StereoCalibration& K = rectifier.calibration();
  std::vector<Eigen::Vector3d> p_R;
  const geometry::Posed X_RL = c.rig.X_LR->inverse();
  for (const Eigen::Vector3d& p : c.p_L) p_R.push_back(X_RL * p);
  CameraImages raw;
  raw.colour = blobs(project(c.rig.left, c.p_L));
  raw.right = blobs(project(*c.rig.right, p_R));
  const CameraImages out = rectifier.rectify(raw);
  ASSERT_EQ(out.colour.width, 640);
  int checked = 0;
  for (const Eigen::Vector3d& p : c.p_L) {
    const Eigen::Vector3d q = rectifier.R_LQ().transpose() * p;  // the point in Q
    const Eigen::Vector2d expect_l = K.intrinsics.project(q);
    const Eigen::Vector2d expect_r = expect_l - Eigen::Vector2d(K.bf() / q.z(), 0);
    if (!(expect_r.x() > 8 && expect_l.x() < 632 && expect_l.y() > 8 && expect_l.y() < 472)) continue;  // cropped away
    const Eigen::Vector2d l = centroid(out.colour, expect_l), r = centroid(out.right, expect_r);
    EXPECT_NEAR(l.x(), expect_l.x(), tolerance_px) << "left u, Z " << p.z();
    EXPECT_NEAR(l.y(), expect_l.y(), tolerance_px) << "left v, Z " << p.z();
    EXPECT_NEAR(r.y(), l.y(), tolerance_px) << "same row, Z " << p.z();
    EXPECT_NEAR(l.x() - r.x(), K.bf() / q.z(), tolerance_px) << "disparity, Z " << p.z();
    ++checked;
  }
  EXPECT_GE(checked, 16);
}

TEST(ImageRectifier, RadialTangentialPairLandsOnRowsAtTheBaselinesDisparity) {
  const PairCase c = radtan_pair();
  const ImageRectifier rectifier(c.rig, CameraKind::stereo);
  EXPECT_FALSE(rectifier.identity());
  // The baseline is |t| (the rectified cameras keep their centres).
  EXPECT_NEAR(rectifier.calibration().baseline_m, c.rig.X_LR->translation().norm(), 1e-9);
  EXPECT_NO_THROW(rectifier.calibration().validate());
  expect_rectified(c, rectifier, 0.15);
  EXPECT_NE(rectifier.description().find("stereoRectify"), std::string::npos) << rectifier.description();
}

TEST(ImageRectifier, EquidistantPairThroughFisheye) {
  PairCase c = radtan_pair();
  c.rig.left = camera(300, 300, 321, 239, io::DistortionModel::equidistant, {0.02, -0.01, 0.003, -0.0005});
  c.rig.right = camera(302, 301, 318, 241, io::DistortionModel::equidistant, {0.015, -0.008, 0.002, -0.0004});
  const ImageRectifier rectifier(c.rig, CameraKind::stereo);
  expect_rectified(c, rectifier, 0.15);
}

TEST(ImageRectifier, TheFilesOwnRectificationIsUsedAsGiven) {
  // R and P as a ROS camera_info (or ORB-SLAM2's LEFT/RIGHT blocks) hold them: OpenCV's own.
  PairCase c = radtan_pair();
  const auto K = [](const io::CameraModel& m) { return cv::Mat((cv::Mat_<double>(3, 3) << m.fx, 0, m.cx, 0, m.fy, m.cy, 0, 0, 1)); };
  const auto D = [](const io::CameraModel& m) { return cv::Mat(m.coefficients, true).reshape(1, 1); };
  const geometry::Posed X_RL = c.rig.X_LR->inverse();
  cv::Mat R(3, 3, CV_64F), T(3, 1, CV_64F), R1, R2, P1, P2, Q;
  for (int i = 0; i < 3; ++i) {
    T.at<double>(i) = X_RL.translation()[i];
    for (int j = 0; j < 3; ++j) R.at<double>(i, j) = X_RL.linear()(i, j);
  }
  cv::stereoRectify(K(c.rig.left), D(c.rig.left), K(*c.rig.right), D(*c.rig.right), cv::Size(640, 480), R, T, R1, R2, P1, P2, Q,
                    cv::CALIB_ZERO_DISPARITY, 0.3);
  io::GivenRectification l, r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) l.R(i, j) = R1.at<double>(i, j), r.R(i, j) = R2.at<double>(i, j);
    for (int j = 0; j < 4; ++j) l.P(i, j) = P1.at<double>(i, j), r.P(i, j) = P2.at<double>(i, j);
  }
  c.rig.left_rect = l;
  c.rig.right_rect = r;
  const ImageRectifier rectifier(c.rig, CameraKind::stereo);
  EXPECT_DOUBLE_EQ(rectifier.calibration().intrinsics.fx, P1.at<double>(0, 0));
  EXPECT_NE(rectifier.description().find("the file's"), std::string::npos);
  expect_rectified(c, rectifier, 0.15);
}

TEST(ImageRectifier, RgbdColourUndistortedAndDepthRemappedWithIt) {
  io::RigCalibration rig;
  rig.left = camera(460, 459, 322, 238, io::DistortionModel::radial_tangential, {-0.28, 0.08, 0.0003, -0.0002});
  const ImageRectifier rectifier(rig, CameraKind::rgbd);
  EXPECT_TRUE(rectifier.R_LQ().isIdentity(1e-12));
  const std::vector<Eigen::Vector3d> p = grid_points();
  CameraImages raw;
  raw.colour = blobs(project(rig.left, p));
  // Depth registered to the raw colour image: its pixels' u as the depth, to follow the map.
  raw.depth = io::DepthImage{640, 480, std::vector<float>(640 * 480)};
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) raw.depth.at(u, v) = 1.0f + static_cast<float>(u) / 640.0f;
  }
  const CameraImages out = rectifier.rectify(raw);
  const geometry::PinholeIntrinsics& K = rectifier.calibration().intrinsics;
  int checked = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d e = K.project(p[i]);
    if (!(e.x() > 8 && e.x() < 632 && e.y() > 8 && e.y() < 472)) continue;
    const Eigen::Vector2d got = centroid(out.colour, e);
    EXPECT_NEAR(got.x(), e.x(), 0.15);
    EXPECT_NEAR(got.y(), e.y(), 0.15);
    // The depth at that pixel is the raw pixel's value it came from (nearest: within a pixel).
    const Eigen::Vector2d raw_px = project(rig.left, {p[i]})[0];
    EXPECT_NEAR(out.depth.at(static_cast<int>(std::round(e.x())), static_cast<int>(std::round(e.y()))),
                1.0 + raw_px.x() / 640.0, 1.5 / 640.0);
    ++checked;
  }
  EXPECT_GE(checked, 16);
  // A depth edge (1 m left of column 320, 2 m right of it) is not blended: every remapped
  // depth is one side's or the other's.
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) raw.depth.at(u, v) = u < 320 ? 1.0f : 2.0f;
  }
  const io::DepthImage step = rectifier.rectify(raw).depth;
  int blended = 0;
  for (const float d : step.depth_m) blended += d != 1.0f && d != 2.0f && d != 0.0f;
  EXPECT_EQ(blended, 0);
}

TEST(ImageRectifier, RectifiedPinholePassesThroughAndOutputsTurnBack) {
  io::RigCalibration rig;
  rig.left = camera(460, 460, 319.5, 239.5, io::DistortionModel::none, {});
  rig.right = rig.left;
  rig.X_LR = pose(0, 0, 0, {0.05, 0, 0});
  const ImageRectifier same(rig, CameraKind::stereo);
  EXPECT_TRUE(same.identity());
  EXPECT_DOUBLE_EQ(same.calibration().baseline_m, 0.05);
  CameraImages im;
  im.colour = io::RgbImage{2, 2, std::vector<std::uint8_t>(12, 7)};
  im.right = im.colour;
  EXPECT_EQ(same.rectify(im).colour.rgb, im.colour.rgb);

  const PairCase c = radtan_pair();
  const ImageRectifier rectifier(c.rig, CameraKind::stereo);
  // A motion of Q turned back into L's frame: the same rotation angle, the centre turned by R_LQ.
  const geometry::Posed X_Q0Q = pose(2, 3, -4, {0.1, -0.2, 0.3});
  const geometry::Posed X_L0L = rectifier.to_left_camera(X_Q0Q);
  EXPECT_NEAR(Eigen::AngleAxisd(X_L0L.linear()).angle(), Eigen::AngleAxisd(X_Q0Q.linear()).angle(), 1e-12);
  EXPECT_TRUE(X_L0L.translation().isApprox(rectifier.R_LQ() * X_Q0Q.translation()));
  EXPECT_TRUE(rectifier.to_left_camera(Eigen::Vector3d(1, 2, 3)).isApprox(rectifier.R_LQ() * Eigen::Vector3d(1, 2, 3)));
}

TEST(ImageRectifier, RejectsWhatItCannotRectify) {
  PairCase c = radtan_pair();
  io::RigCalibration mono = c.rig;
  mono.right.reset();
  mono.X_LR.reset();
  EXPECT_THROW(ImageRectifier(mono, CameraKind::stereo), std::invalid_argument);
  io::RigCalibration vertical = c.rig;
  vertical.X_LR = pose(0.6, -0.8, 0.5, {0.0, 0.05, 0.0});
  try {
    const ImageRectifier r(vertical, CameraKind::stereo);
    ADD_FAILURE() << "a vertical pair was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not horizontal"), std::string::npos) << e.what();
  }
  io::RigCalibration mixed = c.rig;
  mixed.right->distortion = io::DistortionModel::equidistant;
  mixed.right->coefficients = {0, 0, 0, 0};
  EXPECT_THROW(ImageRectifier(mixed, CameraKind::stereo), std::invalid_argument);
  EXPECT_THROW(ImageRectifier(c.rig, CameraKind::stereo, {.alpha = 2.0}), std::invalid_argument);
  const ImageRectifier ok(c.rig, CameraKind::stereo);
  CameraImages small;
  small.colour = io::RgbImage{320, 240, std::vector<std::uint8_t>(320 * 240 * 3)};
  small.right = small.colour;
  try {
    (void)ok.rectify(small);
    ADD_FAILURE() << "a wrong size was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("320x240"), std::string::npos) << e.what();
  }
}

TEST(ImageRectifier, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const PairCase c = radtan_pair();
  const auto with = [&](auto change) {
    io::RigCalibration rig = c.rig;
    change(rig);
    return [rig] { (void)ImageRectifier(rig, CameraKind::stereo); };
  };
  vbic::testing::expect_all_rejected({
      {"empty left camera", with([](io::RigCalibration& r) { r.left = io::CameraModel{}; }), "left camera"},
      {"NaN fx", with([](io::RigCalibration& r) { r.left.fx = kNaN; }), "fx"},
      {"huge fy", with([](io::RigCalibration& r) { r.right->fy = kHuge; }), "right camera"},
      {"infinite cx", with([](io::RigCalibration& r) { r.left.cx = kInf; }), "cx"},
      {"NaN coefficient", with([](io::RigCalibration& r) { r.left.coefficients[1] = kNaN; }), "coefficients"},
      {"three coefficients", with([](io::RigCalibration& r) { r.left.coefficients.resize(3); }), "3 coefficients"},
      {"huge baseline", with([](io::RigCalibration& r) { r.X_LR->translation().x() = kHuge; }), "X_LR"},
      {"NaN rotation", with([](io::RigCalibration& r) { r.X_LR->linear()(0, 1) = kNaN; }), "X_LR"},
      {"alpha NaN", [&] { (void)ImageRectifier(c.rig, CameraKind::stereo, {.alpha = kNaN}); }, "alpha"},
      {"no images", [&] { (void)ImageRectifier(c.rig, CameraKind::stereo).rectify({}); }, "colour"},
  });
}

}  // namespace
}  // namespace vbic::perception
