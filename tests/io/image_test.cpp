#include "vbic/io/image.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

namespace vbic::io {
namespace {

namespace fs = std::filesystem;

class ImageIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbic_image_test_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::size_t files_in_dir() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }
  fs::path dir_;
};

RgbImage random_rgb(int w, int h) {
  std::mt19937 rng(3);
  RgbImage im{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
  for (auto& b : im.rgb) b = static_cast<std::uint8_t>(rng() & 0xff);
  return im;
}

TEST_F(ImageIo, RgbRoundTripKeepsEveryByteAndChannelOrder) {
  RgbImage im = random_rgb(37, 23);  // odd sizes catch row-stride mistakes
  im.pixel(0, 0)[0] = 255, im.pixel(0, 0)[1] = 0, im.pixel(0, 0)[2] = 0;  // pure red at the top-left
  write_rgb_png(dir_ / "a.png", im);
  const RgbImage back = read_rgb_image(dir_ / "a.png");
  ASSERT_EQ(back.width, 37);
  ASSERT_EQ(back.height, 23);
  EXPECT_EQ(back.rgb, im.rgb);
  EXPECT_EQ(back.pixel(0, 0)[0], 255);
  EXPECT_EQ(back.pixel(0, 0)[2], 0);
  EXPECT_EQ(files_in_dir(), 1u) << "a temporary file was left behind";
}

TEST_F(ImageIo, DepthRoundTripsAtTheResolutionOfItsUnits) {
  DepthImage d{4, 2, {0.5f, 1.23456f, 3.0f, 65.535f, 0.0f, -1.0f, std::numeric_limits<float>::quiet_NaN(), 70.0f}};
  write_depth_png(dir_ / "mm.png", d);  // millimetres
  const DepthImage mm = read_depth_png(dir_ / "mm.png");
  ASSERT_EQ(mm.width, 4);
  ASSERT_EQ(mm.height, 2);
  for (int u = 0; u < 4; ++u) EXPECT_NEAR(mm.at(u, 0), d.at(u, 0), 0.5e-3 + 1e-6) << u;
  // No depth (0), negative, NaN and beyond 65.535 m are all stored as 0 = "not measured".
  for (int u = 0; u < 4; ++u) EXPECT_EQ(mm.at(u, 1), 0.0f) << u;
  // The file holds integers: read with units 1 to see them raw.
  const DepthImage raw = read_depth_png(dir_ / "mm.png", 1.0);
  EXPECT_EQ(raw.at(1, 0), 1235.0f);
  EXPECT_EQ(raw.at(3, 0), 65535.0f);

  write_depth_png(dir_ / "tum.png", d, 5000.0);  // TUM: 0.2 mm steps, 13.1 m range
  const DepthImage tum = read_depth_png(dir_ / "tum.png", 5000.0);
  EXPECT_NEAR(tum.at(1, 0), 1.23456f, 0.1e-3 + 1e-6);
  EXPECT_EQ(tum.at(3, 0), 0.0f) << "65.5 m is beyond 16 bits at 5000 units/m";
  EXPECT_THROW(write_depth_png(dir_ / "x.png", d, 0.0), std::invalid_argument);
}

TEST_F(ImageIo, ReadErrorsNameTheFile) {
  const fs::path missing = dir_ / "missing.png";
  try {
    (void)read_rgb_image(missing);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  const fs::path garbage = dir_ / "garbage.png";
  std::ofstream(garbage, std::ios::binary) << "\x89PNG\r\n but then nothing of the sort";
  try {
    (void)read_rgb_image(garbage);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.png"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)read_depth_png(garbage), std::runtime_error);
  // A colour image is not a depth image.
  write_rgb_png(dir_ / "colour.png", random_rgb(5, 5));
  try {
    (void)read_depth_png(dir_ / "colour.png");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("16-bit"), std::string::npos) << e.what();
  }
}

TEST_F(ImageIo, FailedWritesLeaveNoFile) {
  RgbImage bad = random_rgb(8, 8);
  bad.rgb.pop_back();  // one byte short
  EXPECT_THROW(write_rgb_png(dir_ / "bad.png", bad), std::invalid_argument);
  EXPECT_THROW(write_rgb_png(dir_ / "empty.png", RgbImage{}), std::invalid_argument);
  EXPECT_THROW(write_depth_png(dir_ / "bad_depth.png", DepthImage{3, 3, std::vector<float>(8, 1.0f)}), std::invalid_argument);
  EXPECT_THROW(write_rgb_png(dir_ / "no_such_dir" / "a.png", random_rgb(2, 2)), std::runtime_error);
  EXPECT_EQ(files_in_dir(), 0u);

  // An existing file survives a failed overwrite.
  write_rgb_png(dir_ / "keep.png", random_rgb(4, 4));
  EXPECT_THROW(write_rgb_png(dir_ / "keep.png", bad), std::invalid_argument);
  EXPECT_EQ(read_rgb_image(dir_ / "keep.png").rgb, random_rgb(4, 4).rgb);
  EXPECT_EQ(files_in_dir(), 1u);
}

// Found by the fuzzer's corpus (issue 14): OpenCV reports these only as its assertion text.
TEST_F(ImageIo, EmptyFilesAndHugeHeadersSayWhatIsWrong) {
  const auto message = [](const auto& read) -> std::string {
    try {
      read();
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "no error";
  };
  std::ofstream(dir_ / "empty.png", std::ios::binary).flush();
  EXPECT_NE(message([&] { (void)read_depth_png(dir_ / "empty.png"); }).find("empty.png': empty file; expected a PNG"),
            std::string::npos);
  EXPECT_NE(message([&] { (void)read_rgb_image(dir_ / "empty.png"); }).find("empty file"), std::string::npos);
  // A 65535 x 65535 IHDR (its CRC does not matter: the size is checked before decoding).
  const unsigned char header[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R',
                                  0, 0, 0xFF, 0xFF, 0, 0, 0xFF, 0xFF, 16, 0, 0, 0, 0, 0, 0, 0, 0};
  std::ofstream(dir_ / "huge.png", std::ios::binary).write(reinterpret_cast<const char*>(header), sizeof header);
  for (const std::string& got : {message([&] { (void)read_depth_png(dir_ / "huge.png"); }),
                                 message([&] { (void)read_rgb_image(dir_ / "huge.png"); })}) {
    EXPECT_NE(got.find("huge.png': the PNG header gives 65535 x 65535 pixels; expected a size > 0 of at most"),
              std::string::npos)
        << got;
  }
}

TEST_F(ImageIo, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const fs::path png = dir_ / "a.png";
  const DepthImage depth{2, 2, std::vector<float>(4, 1.0f)};
  vbic::testing::expect_all_rejected({
      {"empty rgb", [&] { write_rgb_png(png, RgbImage{}); }, "width, height > 0"},
      {"negative width", [&] { write_rgb_png(png, RgbImage{-2, 2, std::vector<std::uint8_t>(12)}); }, "width, height > 0"},
      {"too few bytes", [&] { write_rgb_png(png, RgbImage{2, 2, std::vector<std::uint8_t>(11)}); }, "expected 12"},
      {"2^31-1 squared pixels claimed", [&] { write_rgb_png(png, RgbImage{2147483647, 2147483647, {}}); }, "expected"},
      {"empty depth", [&] { write_depth_png(png, DepthImage{}); }, "width, height > 0"},
      {"depth size mismatch", [&] { write_depth_png(png, DepthImage{3, 2, std::vector<float>(4)}); }, "expected 6"},
      {"units NaN", [&] { write_depth_png(png, depth, kNaN); }, "units_per_metre"},
      {"units inf", [&] { write_depth_png(png, depth, kInf); }, "units_per_metre"},
      {"units 0", [&] { write_depth_png(png, depth, 0.0); }, "units_per_metre"},
      {"units -1000", [&] { write_depth_png(png, depth, -1000.0); }, "units_per_metre"},
      {"read units NaN", [&] { (void)read_depth_png(png, kNaN); }, "units_per_metre"},
  });
  EXPECT_EQ(files_in_dir(), 0u);
  // Depths that are NaN, infinite, negative or beyond 16 bits are written as "no depth".
  const DepthImage odd{4, 1, {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), -1.0f, 1e30f}};
  write_depth_png(png, odd);
  for (const float z : read_depth_png(png).depth_m) EXPECT_EQ(z, 0.0f);
}

}  // namespace
}  // namespace vbic::io
