// The calibration readers, each on a file laid out as the format's own tool writes it (key
// order, comments, OpenCV's %YAML:1.0 and !!opencv-matrix, ROS's {rows, cols, data}, Kalibr's
// nested rows, EuRoC's T_BS), with numbers of our own.
#include "vbic/io/calibration.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace vbic::io {
namespace {

namespace fs = std::filesystem;

class CalibrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbic_calibration_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path text(const fs::path& rel, const std::string& content) const {
    fs::create_directories((dir_ / rel).parent_path());
    std::ofstream(dir_ / rel) << content;
    return dir_ / rel;
  }
  fs::path dir_;
};

// ORB-SLAM3's Examples/Stereo/EuRoC.yaml layout (File.version 1.0, PinHole, Stereo.T_c1_c2).
const char* kOrbSlam3Stereo = R"(%YAML:1.0

#--------------------------------------------------------------------------------------------
# System config
#--------------------------------------------------------------------------------------------

# When the variables are commented, the system doesn't load a previous session or not store the current one

# If the LoadFile doesn't exist, the system give a message and create a new Atlas from scratch
#System.LoadAtlasFromFile: "Session_MH01_MH02_MH03_Stereo60_Pseudo"

File.version: "1.0"

#--------------------------------------------------------------------------------------------
# Camera Parameters. Adjust them!
#--------------------------------------------------------------------------------------------
Camera.type: "PinHole"

# Camera calibration and distortion parameters (OpenCV)
Camera1.fx: 461.25
Camera1.fy: 460.5
Camera1.cx: 366.0
Camera1.cy: 249.75

Camera1.k1: -0.2834
Camera1.k2: 0.0739
Camera1.p1: 0.00019
Camera1.p2: 1.76e-05

Camera2.fx: 457.5
Camera2.fy: 456.25
Camera2.cx: 379.0
Camera2.cy: 255.25

Camera2.k1: -0.2837
Camera2.k2: 0.0745
Camera2.p1: -0.0001
Camera2.p2: -3.5e-05

Camera.width: 752
Camera.height: 480

# Camera frames per second
Camera.fps: 20

# Color order of the images (0: BGR, 1: RGB. It is ignored if images are grayscale)
Camera.RGB: 1

Stereo.ThDepth: 60.0
Stereo.T_c1_c2: !!opencv-matrix
  rows: 4
  cols: 4
  dt: f
  data: [0.999997256477797,-0.002317135723275,-0.000343393120620,0.110074137800478,
         0.002312067192432,0.999898048507103,-0.014090668452683,-0.000156612054392,
         0.000376008102320,0.014089835846691,0.999900662638081,0.000889382785432,
         0,0,0,1.000000000000000]

#--------------------------------------------------------------------------------------------
# ORB Parameters
#--------------------------------------------------------------------------------------------

# ORB Extractor: Number of features per image
ORBextractor.nFeatures: 1200

# ORB Extractor: Scale factor between levels in the scale pyramid
ORBextractor.scaleFactor: 1.2
)";

TEST_F(CalibrationTest, OrbSlam3StereoPinHoleWithItsExtrinsics) {
  const RigCalibration rig = read_calibration({text("EuRoC.yaml", kOrbSlam3Stereo)});
  EXPECT_EQ(rig.format, "orb-slam3");
  EXPECT_EQ(rig.left.width, 752);
  EXPECT_EQ(rig.left.height, 480);
  EXPECT_DOUBLE_EQ(rig.left.fx, 461.25);
  EXPECT_DOUBLE_EQ(rig.left.cy, 249.75);
  EXPECT_EQ(rig.left.distortion, DistortionModel::radial_tangential);
  ASSERT_EQ(rig.left.coefficients.size(), 4u);
  EXPECT_DOUBLE_EQ(rig.left.coefficients[3], 1.76e-05);
  ASSERT_TRUE(rig.right && rig.X_LR);
  EXPECT_DOUBLE_EQ(rig.right->cx, 379.0);
  EXPECT_NEAR(rig.X_LR->translation().x(), 0.110074137800478, 1e-7);  // dt: f, single precision
  EXPECT_NEAR(rig.X_LR->linear()(1, 2), -0.014090668452683, 1e-6);  // re-orthonormalised
  EXPECT_FALSE(rig.rectified_pinhole());
  EXPECT_FALSE(rig.depth_scale.has_value());
}

TEST_F(CalibrationTest, OrbSlam3KannalaBrandtAndRgbd) {
  std::string kb = kOrbSlam3Stereo;
  kb.replace(kb.find("\"PinHole\""), 9, "\"KannalaBrandt8\"");
  for (const char* cam : {"Camera1.", "Camera2."}) {
    for (const char* k : {"p1", "p2"}) {
      const std::size_t at = kb.find(std::string(cam) + k);
      kb.replace(at, std::string(cam).size() + 2, std::string(cam) + (std::string(k) == "p1" ? "k3" : "k4"));
    }
  }
  const RigCalibration f = read_calibration({text("fisheye.yaml", kb)});
  EXPECT_EQ(f.left.distortion, DistortionModel::equidistant);
  ASSERT_EQ(f.right->coefficients.size(), 4u);
  EXPECT_DOUBLE_EQ(f.right->coefficients[2], -0.0001);

  // ORB-SLAM3's Examples/RGB-D/TUM1.yaml: Camera1 with k3, RGBD.DepthMapFactor, a virtual Stereo.b.
  const RigCalibration d = read_calibration({text("TUM1.yaml", R"(%YAML:1.0

File.version: "1.0"

Camera.type: "PinHole"

# Camera calibration and distortion parameters (OpenCV)
Camera1.fx: 517.25
Camera1.fy: 516.5
Camera1.cx: 318.6
Camera1.cy: 255.3

Camera1.k1: 0.2624
Camera1.k2: -0.9531
Camera1.p1: -0.0054
Camera1.p2: 0.0026
Camera1.k3: 1.1633

Camera.width: 640
Camera.height: 480

# Camera frames per second
Camera.fps: 30

# Color order of the images (0: BGR, 1: RGB. It is ignored if images are grayscale)
Camera.RGB: 1

# Close/Far threshold. Baseline times.
Stereo.ThDepth: 40.0
Stereo.b: 0.07732

# Depth map values factor
RGBD.DepthMapFactor: 5000.0
)")});
  EXPECT_EQ(d.left.coefficients.size(), 5u);
  EXPECT_DOUBLE_EQ(d.left.coefficients[4], 1.1633);
  ASSERT_TRUE(d.depth_scale.has_value());
  EXPECT_EQ(*d.depth_scale, 5000.0);
  EXPECT_NEAR(d.baseline_m(), 0.07732, 1e-12);
}

TEST_F(CalibrationTest, OrbSlam2RgbdAndStereoWithRectificationBlocks) {
  // ORB-SLAM2's Examples/RGB-D/TUM1.yaml layout.
  const RigCalibration t = read_calibration({text("TUM1.yaml", R"(%YAML:1.0

#--------------------------------------------------------------------------------------------
# Camera Parameters. Adjust them!
#--------------------------------------------------------------------------------------------

# Camera calibration and distortion parameters (OpenCV)
Camera.fx: 517.25
Camera.fy: 516.5
Camera.cx: 318.6
Camera.cy: 255.3

Camera.k1: 0.2624
Camera.k2: -0.9531
Camera.p1: -0.0054
Camera.p2: 0.0026
Camera.k3: 1.1633

Camera.width: 640
Camera.height: 480

# Camera frames per second
Camera.fps: 30.0

# IR projector baseline times fx (aprox.)
Camera.bf: 40.0

# Color order of the images (0: BGR, 1: RGB. It is ignored if images are grayscale)
Camera.RGB: 1

# Close/Far threshold. Baseline times.
ThDepth: 40.0

# Deptmap values factor
DepthMapFactor: 5000.0
)")});
  EXPECT_EQ(t.format, "orb-slam2");
  EXPECT_EQ(t.left.coefficients.size(), 5u);
  EXPECT_NEAR(t.baseline_m(), 40.0 / 517.25, 1e-12);
  EXPECT_EQ(t.depth_scale.value_or(0), 5000.0);

  // ORB-SLAM2's Examples/Stereo/EuRoC.yaml: the rectified Camera.* and the raw LEFT.* / RIGHT.*
  // with their rectification (OpenCV's 'data:[' without a space included).
  const RigCalibration s = read_calibration({text("EuRoC2.yaml", R"(%YAML:1.0

# Camera calibration and distortion parameters (OpenCV)
Camera.fx: 435.25
Camera.fy: 435.25
Camera.cx: 367.5
Camera.cy: 252.25

Camera.k1: 0.0
Camera.k2: 0.0
Camera.p1: 0.0
Camera.p2: 0.0

Camera.width: 752
Camera.height: 480

# Camera frames per second
Camera.fps: 20.0

# stereo baseline times fx
Camera.bf: 47.875

# Color order of the images (0: BGR, 1: RGB. It is ignored if images are grayscale)
Camera.RGB: 1

# Close/Far threshold. Baseline times.
ThDepth: 35

#--------------------------------------------------------------------------------------------
# Stereo Rectification. Only if you need to pre-rectify the images.
# Camera.fx, .fy, etc must be the same as in LEFT.P
#--------------------------------------------------------------------------------------------
LEFT.height: 480
LEFT.width: 752
LEFT.D: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data:[-0.2834, 0.0739, 0.00019, 1.76e-05, 0.0]
LEFT.K: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [458.5, 0.0, 367.25, 0.0, 457.25, 248.5, 0.0, 0.0, 1.0]
LEFT.R:  !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
LEFT.P:  !!opencv-matrix
   rows: 3
   cols: 4
   dt: d
   data: [435.25, 0, 367.5, 0,  0, 435.25, 252.25, 0,  0, 0, 1, 0]

RIGHT.height: 480
RIGHT.width: 752
RIGHT.D: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data:[-0.2837, 0.0745, -0.0001, -3.5e-05, 0.0]
RIGHT.K: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [457.5, 0.0, 379.0, 0.0, 456.25, 255.25, 0, 0, 1]
RIGHT.R:  !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
RIGHT.P:  !!opencv-matrix
   rows: 3
   cols: 4
   dt: d
   data: [435.25, 0, 367.5, -47.875, 0, 435.25, 252.25, 0, 0, 0, 1, 0]
)")});
  EXPECT_EQ(s.left.coefficients.size(), 5u);
  EXPECT_DOUBLE_EQ(s.left.fx, 458.5);
  EXPECT_DOUBLE_EQ(s.right->cx, 379.0);
  ASSERT_TRUE(s.left_rect && s.right_rect);
  EXPECT_DOUBLE_EQ(s.right_rect->P(0, 3), -47.875);
  EXPECT_NEAR(s.baseline_m(), 47.875 / 435.25, 1e-12);
}

// ROS camera_calibration's left.yaml / right.yaml (camera_calibration_parsers' layout).
std::string ros_yaml(const std::string& name, const std::string& K, const std::string& model, const std::string& D,
                     const std::string& R, const std::string& P) {
  return "image_width: 640\nimage_height: 480\ncamera_name: " + name + "\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [" + K +
         "]\ndistortion_model: " + model + "\ndistortion_coefficients:\n  rows: 1\n  cols: " +
         std::to_string(std::count(D.begin(), D.end(), ',') + 1) + "\n  data: [" + D +
         "]\nrectification_matrix:\n  rows: 3\n  cols: 3\n  data: [" + R + "]\nprojection_matrix:\n  rows: 3\n  cols: 4\n  data: [" + P + "]\n";
}

TEST_F(CalibrationTest, RosCameraInfoOnePerCamera) {
  const fs::path left = text("left.yaml", ros_yaml("narrow_stereo/left", "430.5, 0, 320.25, 0, 431.25, 240.5, 0, 0, 1", "plumb_bob",
                                                    "-0.21, 0.05, 0.0004, -0.0002, 0", "0.9999, 0.0099998, 0, -0.0099998, 0.9999, 0, 0, 0, 1",
                                                    "420, 0, 322, 0, 0, 420, 241, 0, 0, 0, 1, 0"));
  const fs::path right = text("right.yaml", ros_yaml("narrow_stereo/right", "432, 0, 318, 0, 432.5, 239, 0, 0, 1", "plumb_bob",
                                                      "-0.2, 0.045, 0.0001, 0.0003, 0", "1, 0, 0, 0, 1, 0, 0, 0, 1",
                                                      "420, 0, 322, -25.2, 0, 420, 241, 0, 0, 0, 1, 0"));
  const RigCalibration rig = read_calibration({left, right});
  EXPECT_EQ(rig.format, "ros");
  EXPECT_DOUBLE_EQ(rig.left.fy, 431.25);
  EXPECT_EQ(rig.left.coefficients.size(), 5u);
  ASSERT_TRUE(rig.left_rect && rig.right_rect && rig.X_LR);
  EXPECT_NEAR(rig.baseline_m(), 0.06, 1e-12);  // 25.2 / 420
  EXPECT_NEAR(rig.left_rect->R(0, 1), 0.0099998, 1e-6);

  // One file: a camera; equidistant and rational_polynomial spelled as ROS does.
  const RigCalibration f = read_calibration({text("fish.yaml", ros_yaml("fisheye", "300, 0, 320, 0, 300, 240, 0, 0, 1", "equidistant",
                                                                      "0.01, -0.002, 0.0003, -0.00004", "1, 0, 0, 0, 1, 0, 0, 0, 1",
                                                                      "300, 0, 320, 0, 0, 300, 240, 0, 0, 0, 1, 0"))});
  EXPECT_EQ(f.left.distortion, DistortionModel::equidistant);
  EXPECT_FALSE(f.right.has_value());
  const RigCalibration r = read_calibration({text("rational.yaml", ros_yaml("rp", "300, 0, 320, 0, 300, 240, 0, 0, 1", "rational_polynomial",
                                                                          "0.1, 0.01, 0, 0, 0.001, 0.2, 0.02, 0.002", "1, 0, 0, 0, 1, 0, 0, 0, 1",
                                                                          "300, 0, 320, 0, 0, 300, 240, 0, 0, 0, 1, 0"))});
  EXPECT_EQ(r.left.coefficients.size(), 8u);
  // The left file given twice: no baseline in the second's projection.
  const std::string twice = vbic::testing::runtime_error_of([&] { (void)read_calibration({left, left}); });
  EXPECT_NE(twice.find("left.yaml"), std::string::npos) << twice;
  EXPECT_NE(twice.find("projection_matrix"), std::string::npos) << twice;
}

// Kalibr's camchain.yaml (kalibr_calibrate_cameras' output layout).
const char* kKalibr = R"(cam0:
  cam_overlaps: [1]
  camera_model: pinhole
  distortion_coeffs: [-0.2795, 0.0711, 0.00021, 2.1e-05]
  distortion_model: radtan
  intrinsics: [459.75, 458.5, 367.0, 248.25]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
cam1:
  T_cn_cnm1:
  - [0.9999972564, 0.0023121, 0.0003760, -0.1100741]
  - [-0.0023171, 0.9998980, 0.0140898, 0.0003991]
  - [-0.0003434, -0.0140907, 0.9999007, -0.0008531]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [0]
  camera_model: pinhole
  distortion_coeffs: [-0.2812, 0.0743, -0.00012, -3.1e-05]
  distortion_model: radtan
  intrinsics: [457.25, 456.0, 379.5, 255.0]
  resolution: [752, 480]
  rostopic: /cam1/image_raw
)";

TEST_F(CalibrationTest, KalibrCamchainRadtanAndEquidistant) {
  const RigCalibration rig = read_calibration({text("camchain.yaml", kKalibr)});
  EXPECT_EQ(rig.format, "kalibr");
  EXPECT_EQ(rig.left.distortion, DistortionModel::radial_tangential);
  EXPECT_DOUBLE_EQ(rig.right->fx, 457.25);
  ASSERT_TRUE(rig.X_LR);
  // T_cn_cnm1 takes cam0's points into cam1: cam1 sits at +11 cm along cam0's x.
  EXPECT_NEAR(rig.X_LR->translation().x(), 0.110074, 1e-5);
  std::string fish = kKalibr;
  for (std::size_t at; (at = fish.find("radtan")) != std::string::npos;) fish.replace(at, 6, "equidistant");
  const RigCalibration f = read_calibration({text("fish.yaml", fish)});
  EXPECT_EQ(f.right->distortion, DistortionModel::equidistant);
  std::string omni = kKalibr;
  omni.replace(omni.find("camera_model: pinhole"), 21, "camera_model: omni");
  const std::string bad = vbic::testing::runtime_error_of([&] { (void)read_calibration({text("omni.yaml", omni)}); });
  EXPECT_NE(bad.find("cam0.camera_model"), std::string::npos) << bad;
  EXPECT_NE(bad.find("line 3"), std::string::npos) << bad;
}

// EuRoC's mav0/cam0/sensor.yaml as downloaded (V1_01_easy's layout).
std::string euroc_yaml(const std::string& comment, const std::string& T_BS, const std::string& K, const std::string& D,
                       const std::string& extra = "") {
  return "# General sensor definitions.\nsensor_type: camera\ncomment: " + comment +
         "\n\n# Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: [" + T_BS +
         "]\n\n# Camera specific definitions.\nrate_hz: 20\nresolution: [752, 480]\ncamera_model: pinhole\nintrinsics: [" + K +
         "] #fu, fv, cu, cv\ndistortion_model: radial-tangential\ndistortion_coefficients: [" + D + "]\n" + extra;
}

TEST_F(CalibrationTest, EurocAsDownloadedDistortedAndUnrectified) {
  text("mav0/cam0/sensor.yaml", euroc_yaml("VI-Sensor cam0 (MT9M034)",
                                           "0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,\n"
                                           "         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,\n"
                                           "        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,\n"
                                           "         0.0, 0.0, 0.0, 1.0",
                                           "458.5, 457.25, 367.25, 248.5", "-0.2834, 0.0739, 0.00019, 1.76e-05"));
  text("mav0/cam1/sensor.yaml", euroc_yaml("VI-Sensor cam1 (MT9M034)",
                                           "0.0125552670891, -0.999755099723, 0.0182237714554, -0.0198435579556,\n"
                                           "         0.999598781151, 0.0130119051815, 0.0251588363115, 0.0453689425024,\n"
                                           "        -0.0253898008918, 0.0179005838253, 0.999517347078, 0.00786212447038,\n"
                                           "         0.0, 0.0, 0.0, 1.0",
                                           "457.5, 456.25, 379.0, 255.25", "-0.2837, 0.0745, -0.0001, -3.5e-05"));
  const RigCalibration rig = read_calibration({dir_});
  EXPECT_EQ(rig.format, "euroc");
  EXPECT_EQ(rig.files.size(), 2u);
  EXPECT_EQ(rig.left.coefficients.size(), 4u);
  ASSERT_TRUE(rig.X_LR && rig.X_BL);
  EXPECT_NEAR(rig.X_LR->translation().norm(), 0.110, 2e-3);  // EuRoC's 11 cm baseline
  EXPECT_GT(rig.X_LR->translation().x(), 0.10);
  EXPECT_FALSE(rig.rectified_pinhole());
  // The same two files named one by one.
  const RigCalibration files = read_calibration({dir_ / "mav0/cam0/sensor.yaml", dir_ / "mav0/cam1/sensor.yaml"});
  EXPECT_TRUE(files.X_LR->isApprox(*rig.X_LR));
}

TEST_F(CalibrationTest, VbicFlatYamlIsARectifiedPinholePair) {
  const RigCalibration rig = read_calibration({text("camera.yaml", "mode: stereo\nwidth: 640\nheight: 480\nfx: 460\nfy: 460\ncx: 319.5\ncy: 239.5\nbaseline: 0.05\ndepth_scale: 1000\n")});
  EXPECT_EQ(rig.format, "vbic");
  EXPECT_TRUE(rig.rectified_pinhole());
  EXPECT_DOUBLE_EQ(rig.baseline_m(), 0.05);
}

TEST_F(CalibrationTest, RejectsBadValuesNamingFileAndKey) {
  std::string neg = kOrbSlam3Stereo;
  neg.replace(neg.find("Camera1.fx: 461.25"), 18, "Camera1.fx: -461.25");
  std::string skew = kOrbSlam3Stereo;
  skew.replace(skew.find("0.999997256477797,"), 18, "0.5,");
  std::string type = kOrbSlam3Stereo;
  type.replace(type.find("\"PinHole\""), 9, "\"Omni\"");
  std::string kalibr_d = kKalibr;
  kalibr_d.replace(kalibr_d.find("[-0.2795, 0.0711, 0.00021, 2.1e-05]"), 35, "[-0.2795, 0.0711, 0.00021]");
  std::string kalibr_cx = kKalibr;
  kalibr_cx.replace(kalibr_cx.find("367.0"), 5, "967.0");
  const std::string ros_bad = ros_yaml("l", "430, 0, 320, 0, 431, 240, 0, 0, 1", "kannala", "0, 0, 0, 0", "1, 0, 0, 0, 1, 0, 0, 0, 1",
                                       "420, 0, 322, 0, 0, 420, 241, 0, 0, 0, 1, 0");
  const std::string ros_r = ros_yaml("l", "430, 0, 320, 0, 431, 240, 0, 0, 1", "plumb_bob", "0, 0, 0, 0, 0", "1, 0, 0, 0, 2, 0, 0, 0, 1",
                                     "420, 0, 322, 0, 0, 420, 241, 0, 0, 0, 1, 0");
  const struct {
    const char* name;
    std::string content;
    std::string needle1, needle2;
  } cases[] = {
      {"neg.yaml", neg, "'Camera1.fx'", "(0, 1e6]"},
      {"skew.yaml", skew, "'Stereo.T_c1_c2'", "rotation"},
      {"type.yaml", type, "'Camera.type'", "KannalaBrandt8"},
      {"kd.yaml", kalibr_d, "'distortion_coeffs'", "4, 5 or 8"},
      {"kcx.yaml", kalibr_cx, "'intrinsics'", "principal point"},
      {"rosmodel.yaml", ros_bad, "'distortion_model'", "plumb_bob"},
      {"rosr.yaml", ros_r, "'rectification_matrix'", "rotation"},
      {"noformat.yaml", "size: 3\nfocal: 2\n", "not a calibration file", "Kalibr"},
      {"vbic_typo.yaml", "width: 640\nfocal: 2\n", "unknown key 'focal'", "fx, fy"},
      {"orb_nofx.yaml", "%YAML:1.0\nCamera.fy: 400\nCamera.width: 640\nCamera.height: 480\n", "'Camera.fx'", "missing"},
      {"euroc_T.yaml", euroc_yaml("c", "1, 0, 0", "458, 457, 367, 248", "0, 0, 0, 0"), "'T_BS.data'", "16 numbers"},
  };
  for (const auto& c : cases) {
    const fs::path p = text(c.name, c.content);
    const std::string e = vbic::testing::runtime_error_of([&] { (void)read_calibration({p}); });
    EXPECT_NE(e.find(c.name), std::string::npos) << c.name << ": " << e;
    EXPECT_NE(e.find(c.needle1), std::string::npos) << c.name << ": " << e;
    EXPECT_NE(e.find(c.needle2), std::string::npos) << c.name << ": " << e;
  }
  const fs::path k = text("k.yaml", kKalibr), v = text("v.yaml", "width: 640\nheight: 480\nfx: 460\nfy: 460\ncx: 319.5\ncy: 239.5\n");
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_calibration({k, v}); }).find("expected the same format"), std::string::npos);
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_calibration({k, k}); }).find("holds both cameras in one file"), std::string::npos);
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_calibration({dir_ / "nope.yaml"}); }).find("no such file"), std::string::npos);
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_calibration({}); }).find("one or two files"), std::string::npos);
}

TEST_F(CalibrationTest, RejectsEmptyNonFiniteAndHugeInputs) {
  std::string nan_fx = kOrbSlam3Stereo;
  nan_fx.replace(nan_fx.find("Camera1.fx: 461.25"), 18, "Camera1.fx: .Nan");
  std::string huge_t = kKalibr;
  huge_t.replace(huge_t.find("-0.1100741"), 10, "1e300");
  const std::string inf_k = ros_yaml("l", "430, 0, 320, 0, 431, 240, 0, 0, 1", "plumb_bob", "-0.2, .inf, 0, 0, 0",
                                     "1, 0, 0, 0, 1, 0, 0, 0, 1", "420, 0, 322, 0, 0, 420, 241, 0, 0, 0, 1, 0");
  const std::string huge_f = euroc_yaml("c", "1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1", "1e300, 457, 367, 248", "0, 0, 0, 0");
  const fs::path empty = text("empty.yaml", ""), orb_empty = text("orb_empty.yaml", "%YAML:1.0\n");
  const fs::path p1 = text("nan_fx.yaml", nan_fx), p2 = text("huge_t.yaml", huge_t), p3 = text("inf_k.yaml", inf_k),
                 p4 = text("huge_f.yaml", huge_f);
  vbic::testing::expect_all_rejected<std::runtime_error>({
      {"empty file", [&] { (void)read_calibration({empty}); }, "empty.yaml"},
      {"empty OpenCV file", [&] { (void)read_calibration({orb_empty}); }, "orb_empty.yaml"},
      {"NaN focal length (ORB-SLAM3)", [&] { (void)read_calibration({p1}); }, "'Camera1.fx'"},
      {"huge translation (Kalibr)", [&] { (void)read_calibration({p2}); }, "T_cn_cnm1"},
      {"infinite coefficient (ROS)", [&] { (void)read_calibration({p3}); }, "distortion_coefficients"},
      {"huge focal length (EuRoC)", [&] { (void)read_calibration({p4}); }, "'intrinsics'"},
  });
}

}  // namespace
}  // namespace vbic::io
