#include "vbic/io/image_sequence.hpp"

#include "vbic/io/image.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace vbic::io {
namespace {

namespace fs = std::filesystem;

class ImageSequenceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("vbic_image_sequence_test_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  void text(const fs::path& rel, const std::string& content) const {
    fs::create_directories((dir_ / rel).parent_path());
    std::ofstream(dir_ / rel) << content;
  }
  // Tiny real PNGs: the readers only check that files exist, but the layouts are then loadable.
  void rgb(const fs::path& rel) const {
    fs::create_directories((dir_ / rel).parent_path());
    write_rgb_png(dir_ / rel, RgbImage{2, 2, std::vector<std::uint8_t>(12, 128)});
  }
  void depth(const fs::path& rel) const {
    fs::create_directories((dir_ / rel).parent_path());
    write_depth_png(dir_ / rel, DepthImage{2, 2, std::vector<float>(4, 1.0f)}, 5000.0);
  }

  fs::path dir_;
};

TEST_F(ImageSequenceTest, TumAssociatesNearestDepthWithin20ms) {
  // Colour at 30 Hz-ish, depth offset by a few ms; the last colour has no depth within 20 ms.
  text("rgb.txt",
       "# color images\n# file: 'x.bag'\n# timestamp filename\n"
       "1.100 rgb/1.100.png\n1.000 rgb/1.000.png\n1.033 rgb/1.033.png\n2.000 rgb/2.000.png\n");
  text("depth.txt", "# depth maps\n1.005 depth/1.005.png\n1.030 depth/1.030.png\n1.098 depth/1.098.png\n1.060 depth/1.060.png\n");
  for (const char* t : {"1.000", "1.033", "1.100", "2.000"}) rgb(std::string("rgb/") + t + ".png");
  for (const char* t : {"1.005", "1.030", "1.060", "1.098"}) depth(std::string("depth/") + t + ".png");

  const ImageSequence seq = read_image_sequence(dir_, SequenceFormat::tum_rgbd);
  EXPECT_FALSE(seq.stereo);
  ASSERT_EQ(seq.frames.size(), 3u);
  EXPECT_EQ(seq.unmatched, 1);
  // Sorted by colour time, whatever order rgb.txt lists them in.
  EXPECT_DOUBLE_EQ(seq.frames[0].timestamp_s, 1.000);
  EXPECT_EQ(seq.frames[0].depth.filename(), "1.005.png");
  EXPECT_DOUBLE_EQ(seq.frames[1].timestamp_s, 1.033);
  EXPECT_EQ(seq.frames[1].depth.filename(), "1.030.png");
  EXPECT_EQ(seq.frames[2].depth.filename(), "1.098.png");
  EXPECT_EQ(seq.frames[2].colour, dir_ / "rgb/1.100.png");
  EXPECT_TRUE(seq.frames[0].right.empty());
}

TEST_F(ImageSequenceTest, TumUsesEachDepthOnceClosestPairFirst) {
  // Both colours are within 20 ms of the single depth; the closer one (1.010, 2 ms) gets it.
  text("rgb.txt", "1.000 a.png\n1.010 b.png\n");
  text("depth.txt", "1.012 d.png\n");
  rgb("a.png");
  rgb("b.png");
  depth("d.png");
  const ImageSequence seq = read_tum_rgbd_sequence(dir_);
  ASSERT_EQ(seq.frames.size(), 1u);
  EXPECT_DOUBLE_EQ(seq.frames[0].timestamp_s, 1.010);
}

TEST_F(ImageSequenceTest, TumErrorsNameFileAndLine) {
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_tum_rgbd_sequence(dir_ / "nope"); }).find("not found"), std::string::npos);
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_tum_rgbd_sequence(dir_); }).find("rgb.txt"), std::string::npos);

  text("rgb.txt", "# header\n1.0 a.png\nabc a.png\n");
  text("depth.txt", "1.0 d.png\n");
  rgb("a.png");
  depth("d.png");
  const std::string bad_time = vbic::testing::runtime_error_of([&] { (void)read_tum_rgbd_sequence(dir_); });
  EXPECT_NE(bad_time.find("rgb.txt' line 3"), std::string::npos) << bad_time;
  EXPECT_NE(bad_time.find("'abc'"), std::string::npos) << bad_time;

  text("rgb.txt", "1.0 a.png extra\n");
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_tum_rgbd_sequence(dir_); }).find("line 1"), std::string::npos);

  text("rgb.txt", "1.0 missing.png\n");
  const std::string missing = vbic::testing::runtime_error_of([&] { (void)read_tum_rgbd_sequence(dir_); });
  EXPECT_NE(missing.find("missing.png' not found"), std::string::npos) << missing;

  text("rgb.txt", "# only comments\n\n");
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_tum_rgbd_sequence(dir_); }).find("lists no images"), std::string::npos);

  text("rgb.txt", "5.0 a.png\n");  // 4 s from the only depth
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_tum_rgbd_sequence(dir_); }).find("empty sequence"), std::string::npos);
}

TEST_F(ImageSequenceTest, EurocPairsEqualTimestamps) {
  text("mav0/cam0/data.csv",
       "#timestamp [ns],filename\r\n1403636579763555584,1403636579763555584.png\r\n"
       "1403636579813555456,1403636579813555456.png\r\n1403636579863555584,1403636579863555584.png\r\n");
  // cam1 misses the middle frame and lists them out of order.
  text("mav0/cam1/data.csv",
       "#timestamp [ns],filename\n1403636579863555584,1403636579863555584.png\n"
       "1403636579763555584,1403636579763555584.png\n");
  for (const char* t : {"1403636579763555584", "1403636579813555456", "1403636579863555584"}) {
    rgb(std::string("mav0/cam0/data/") + t + ".png");
    rgb(std::string("mav0/cam1/data/") + t + ".png");
  }
  const ImageSequence seq = read_image_sequence(dir_, parse_sequence_format("euroc"));
  EXPECT_TRUE(seq.stereo);
  ASSERT_EQ(seq.frames.size(), 2u);
  EXPECT_EQ(seq.unmatched, 1);
  EXPECT_NEAR(seq.frames[0].timestamp_s, 1403636579.763555584, 1e-6);
  EXPECT_EQ(seq.frames[1].right, dir_ / "mav0/cam1/data/1403636579863555584.png");
  EXPECT_TRUE(seq.frames[0].depth.empty());

  text("mav0/cam1/data.csv", "1403636579763555584;x.png\n");
  const std::string bad = vbic::testing::runtime_error_of([&] { (void)read_euroc_sequence(dir_); });
  EXPECT_NE(bad.find("cam1/data.csv' line 1"), std::string::npos) << bad;
  text("mav0/cam1/data.csv", "1403636579763555585,1403636579763555584.png\n");
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_euroc_sequence(dir_); }).find("empty sequence"), std::string::npos);
  fs::remove_all(dir_ / "mav0");
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_euroc_sequence(dir_); }).find("mav0"), std::string::npos);
}

// EuRoC's own sensor.yaml (the spelling of the dataset's files, rectified here).
std::string euroc_camera_yaml(const std::string& T_BS, const std::string& distortion = "[0.0, 0.0, 0.0, 0.0]",
                              const std::string& extra = "") {
  return "# General sensor definitions.\nsensor_type: camera\ncomment: VI-Sensor cam0 (MT9M034)\n\n"
         "# Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: [" + T_BS +
         "]\n\n# Camera specific definitions.\nrate_hz: 20\nresolution: [752, 480]\ncamera_model: pinhole\n"
         "intrinsics: [458.654, 457.296, 367.215, 248.375] #fu, fv, cu, cv\ndistortion_model: radial-tangential\n"
         "distortion_coefficients: " + distortion + "\n" + extra;
}

TEST_F(ImageSequenceTest, EurocCalibrationFromItsSensorYaml) {
  // cam0 turned and offset in B; cam1 the same turn, 11 cm along cam0's x.
  const std::string cam0 = "0.0, -1.0, 0.0, -0.02,\n         1.0, 0.0, 0.0, -0.06,\n         0.0, 0.0, 1.0, 0.01,\n         0.0, 0.0, 0.0, 1.0";
  const std::string cam1 = "0.0, -1.0, 0.0, -0.02,\n         1.0, 0.0, 0.0, 0.05,\n         0.0, 0.0, 1.0, 0.01,\n         0.0, 0.0, 0.0, 1.0";
  text("mav0/cam0/sensor.yaml", euroc_camera_yaml(cam0));
  text("mav0/cam1/sensor.yaml", euroc_camera_yaml(cam1));
  const CameraCalibration c = read_euroc_calibration(dir_);
  EXPECT_EQ(c.width, 752);
  EXPECT_EQ(c.height, 480);
  EXPECT_DOUBLE_EQ(c.fx, 458.654);
  EXPECT_DOUBLE_EQ(c.cy, 248.375);
  ASSERT_TRUE(c.baseline_m.has_value());
  EXPECT_NEAR(*c.baseline_m, 0.11, 1e-12);
  EXPECT_FALSE(c.depth_scale.has_value());
  // EuRoC as downloaded: distorted, and cam1 not a pure x offset of cam0: refused, saying why.
  text("mav0/cam1/sensor.yaml", euroc_camera_yaml(cam1, "[-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]"));
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_euroc_calibration(dir_); }).find("undistorted and rectified first"), std::string::npos);
  text("mav0/cam1/sensor.yaml", euroc_camera_yaml("1.0, 0.0, 0.0, 0.05,\n 0.0, 1.0, 0.0, 0.0,\n 0.0, 0.0, 1.0, 0.0,\n 0.0, 0.0, 0.0, 1.0"));
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_euroc_calibration(dir_); }).find("not rectified"), std::string::npos);
  text("mav0/cam1/sensor.yaml", "sensor_type: camera\nresolution: [752, 480]\n");
  const std::string missing = vbic::testing::runtime_error_of([&] { (void)read_euroc_calibration(dir_); });
  EXPECT_NE(missing.find("cam1/sensor.yaml"), std::string::npos) << missing;
  EXPECT_NE(missing.find("missing 'intrinsics'"), std::string::npos) << missing;
  // RGB-D (as vbic run --record writes it): cam0 + depth0, the depth scale from depth0's file.
  fs::remove_all(dir_ / "mav0" / "cam1");
  text("mav0/depth0/sensor.yaml", euroc_camera_yaml(cam0, "[0, 0, 0, 0]", "depth_scale_per_metre: 5000\n"));
  const CameraCalibration d = read_euroc_calibration(dir_);
  EXPECT_FALSE(d.baseline_m.has_value());
  ASSERT_TRUE(d.depth_scale.has_value());
  EXPECT_EQ(*d.depth_scale, 5000);
}

TEST_F(ImageSequenceTest, EurocRgbdPairsColourWithDepth0) {
  text("mav0/cam0/data.csv", "#timestamp [ns],filename\n100,100.png\n200,200.png\n");
  text("mav0/depth0/data.csv", "#timestamp [ns],filename\n200,200.png\n");
  rgb("mav0/cam0/data/100.png");
  rgb("mav0/cam0/data/200.png");
  depth("mav0/depth0/data/200.png");
  const ImageSequence seq = read_euroc_sequence(dir_);
  EXPECT_FALSE(seq.stereo);
  ASSERT_EQ(seq.frames.size(), 1u);
  EXPECT_EQ(seq.frames[0].depth, dir_ / "mav0/depth0/data/200.png");
  EXPECT_TRUE(seq.frames[0].right.empty());
  EXPECT_EQ(seq.unmatched, 1);
}

TEST_F(ImageSequenceTest, VbicFrameFolderStereoAndRgbd) {
  text("poses.txt", "# timestamp tx ty tz qx qy qz qw\n0 0 0 0 0 0 0 1\n0.1 0.01 0 0 0 0 0 1\n");
  for (const char* f : {"000000.png", "000001.png"}) {
    rgb(fs::path("colour") / f);
    rgb(fs::path("right") / f);
    depth(fs::path("depth") / f);
  }
  const ImageSequence stereo = read_image_sequence(dir_, SequenceFormat::vbic);
  EXPECT_TRUE(stereo.stereo);
  ASSERT_EQ(stereo.frames.size(), 2u);
  EXPECT_DOUBLE_EQ(stereo.frames[1].timestamp_s, 0.1);
  EXPECT_EQ(stereo.frames[1].right, dir_ / "right/000001.png");

  fs::remove_all(dir_ / "right");
  const ImageSequence rgbd = read_vbic_sequence(dir_);
  EXPECT_FALSE(rgbd.stereo);
  EXPECT_EQ(rgbd.frames[0].depth, dir_ / "depth/000000.png");

  text("poses.txt", "0 0 0 0 0 0 0 1\n0.1 0 0 0 0 0 1\n");
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_vbic_sequence(dir_); }).find("poses.txt' line 2"), std::string::npos);
  text("poses.txt", "0 0 0 0 0 0 0 1\n0 0 0 0 0 0 0 1\n");
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_vbic_sequence(dir_); }).find("increase"), std::string::npos);
  text("poses.txt", "0 0 0 0 0 0 0 1\n0.1 0 0 0 0 0 0 1\n0.2 0 0 0 0 0 0 1\n");
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_vbic_sequence(dir_); }).find("000002.png' not found"), std::string::npos);
  text("poses.txt", "# nothing\n");
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_vbic_sequence(dir_); }).find("empty sequence"), std::string::npos);
}

TEST(SequenceFormat, ParsesNamesAndRejectsOthers) {
  EXPECT_EQ(parse_sequence_format("tum-rgbd"), SequenceFormat::tum_rgbd);
  EXPECT_EQ(parse_sequence_format("vbic"), SequenceFormat::vbic);
  EXPECT_THROW((void)parse_sequence_format("kitti"), std::invalid_argument);
  EXPECT_EQ(default_depth_scale(SequenceFormat::tum_rgbd), 5000.0);
  EXPECT_EQ(default_depth_scale(SequenceFormat::vbic), 1000.0);
}

TEST_F(ImageSequenceTest, CalibrationYaml) {
  text("cam.yaml", "mode: stereo\nwidth: 640\nheight: 480\nfx: 462.1\nfy: 462.1\ncx: 319.5\ncy: 239.5\nbaseline: 0.061\n");
  const CameraCalibration c = read_camera_calibration(dir_ / "cam.yaml");
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_DOUBLE_EQ(c.fx, 462.1);
  EXPECT_DOUBLE_EQ(c.cy, 239.5);
  ASSERT_TRUE(c.baseline_m.has_value());
  EXPECT_DOUBLE_EQ(*c.baseline_m, 0.061);
  EXPECT_FALSE(c.depth_scale.has_value());

  text("tum.yaml", "width: 640\nheight: 480\nfx: 525\nfy: 525\ncx: 319.5\ncy: 239.5\ndepth_scale: 5000\n");
  const CameraCalibration t = read_camera_calibration(dir_ / "tum.yaml");
  EXPECT_FALSE(t.baseline_m.has_value());
  EXPECT_DOUBLE_EQ(t.depth_scale.value_or(0), 5000.0);

  text("nofx.yaml", "width: 640\nheight: 480\nfy: 525\ncx: 319.5\ncy: 239.5\n");
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_camera_calibration(dir_ / "nofx.yaml"); }).find("missing 'fx'"), std::string::npos);
  text("typo.yaml", "width: 640\nheight: 480\nfx: 525\nfy: 525\ncx: 319.5\ncy: 239.5\nbasline: 0.1\n");
  const std::string typo = vbic::testing::runtime_error_of([&] { (void)read_camera_calibration(dir_ / "typo.yaml"); });
  EXPECT_NE(typo.find("line 7"), std::string::npos) << typo;
  EXPECT_NE(typo.find("unknown key 'basline'"), std::string::npos) << typo;
  text("frac.yaml", "width: 640.5\nheight: 480\nfx: 525\nfy: 525\ncx: 319.5\ncy: 239.5\n");
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_camera_calibration(dir_ / "frac.yaml"); }).find("'width'"), std::string::npos);
  text("neg.yaml", "width: 640\nheight: 480\nfx: -525\nfy: 525\ncx: 319.5\ncy: 239.5\n");
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_camera_calibration(dir_ / "neg.yaml"); }).find("'fx'"), std::string::npos);
  text("word.yaml", "width: 640\nheight: 480\nfx: 525\nfy: 525\ncx: 319.5\ncy: 239.5\ndepth_scale: lots\n");
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_camera_calibration(dir_ / "word.yaml"); }).find("line 7"), std::string::npos);
  EXPECT_NE(vbic::testing::runtime_error_of([&] { (void)read_camera_calibration(dir_ / "none.yaml"); }).find("no such file"), std::string::npos);
}

// A principal point far outside the image, or a focal length of 1e308, mapped with exit 0; a
// repeated key was taken silently (the first winning).
TEST_F(ImageSequenceTest, CalibrationValuesOutOfRangeOrRepeatedAreRefused) {
  const auto message = [&](const std::string& body) {
    text("c.yaml", body);
    return vbic::testing::runtime_error_of([&] { (void)read_camera_calibration(dir_ / "c.yaml"); });
  };
  const std::string size = "width: 640\nheight: 480\n";
  std::string m = message(size + "fx: 525\nfy: 525\ncx: 1e308\ncy: 239.5\n");
  EXPECT_NE(m.find("line 5: 'cx': expected a principal point inside the image, in [0, 640] px (the width), got 1e308"),
            std::string::npos) << m;
  m = message(size + "fx: 525\nfy: 525\ncx: 319.5\ncy: -10\n");
  EXPECT_NE(m.find("line 6: 'cy': expected a principal point inside the image, in [0, 480] px (the height), got -10"),
            std::string::npos) << m;
  m = message(size + "fx: 1e308\nfy: 525\ncx: 319.5\ncy: 239.5\n");
  EXPECT_NE(m.find("line 3: 'fx': expected a focal length in (0, 1e6] px, got 1e308"), std::string::npos) << m;
  m = message(size + "fx: 525\nfy: 525\ncx: 319.5\ncy: 239.5\nfx: 600\n");
  EXPECT_NE(m.find("line 7: duplicate key 'fx' (first given on line 3)"), std::string::npos) << m;
  m = message(size + "fx: 525\nfy: 525\ncx: 319.5\ncy: 239.5\n---\nfx: 600\n");
  EXPECT_NE(m.find("a second YAML document"), std::string::npos) << m;
  EXPECT_EQ(message(size + "fx: 525\nfy: 525\ncx: 0\ncy: 480\n"), "");
}

TEST_F(ImageSequenceTest, RejectsEmptyNonFiniteAndHugeInputs) {
  text("rgb.txt", "1.00 rgb/1.png\n");
  text("depth.txt", "1.00 depth/1.png\n");
  rgb("rgb/1.png");
  depth("depth/1.png");
  vbic::testing::expect_all_rejected({
      {"empty format name", [] { (void)parse_sequence_format(""); }, "tum-rgbd"},
      {"tolerance NaN", [&] { (void)read_tum_rgbd_sequence(dir_, vbic::testing::kNaN); }, "max_difference_s"},
      {"tolerance inf", [&] { (void)read_tum_rgbd_sequence(dir_, vbic::testing::kInf); }, "max_difference_s"},
      {"tolerance -1", [&] { (void)read_tum_rgbd_sequence(dir_, -1.0); }, "max_difference_s"},
      {"unknown format", [&] { (void)read_image_sequence(dir_, static_cast<SequenceFormat>(7)); }, "format"},
  });
  // Missing or empty folders are file errors: std::runtime_error naming them.
  vbic::testing::expect_all_rejected<std::runtime_error>({
      {"empty path", [] { (void)read_vbic_sequence(""); }, ""},
      {"missing folder", [&] { (void)read_euroc_sequence(dir_ / "nope"); }, "nope"},
      {"missing calibration", [&] { (void)read_camera_calibration(dir_ / "nope.yaml"); }, "nope.yaml"},
  });
  EXPECT_STREQ(to_string(static_cast<SequenceFormat>(7)), "?");
  EXPECT_EQ(default_depth_scale(static_cast<SequenceFormat>(7)), 0.0);
  EXPECT_EQ(read_tum_rgbd_sequence(dir_, 1e300).frames.size(), 1u);  // a huge tolerance pairs everything
}

}  // namespace
}  // namespace vbic::io
