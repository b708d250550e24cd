#include "vbic/perception/orb_features.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <random>
#include <stdexcept>

namespace vbic::perception {
namespace {

// Random grey rectangles on a mid-grey image (seeded): corners everywhere, denser on the left
// half so that an unbucketed detector would crowd there.
io::RgbImage random_rectangles(int width, int height, std::uint64_t seed) {
  io::RgbImage image{width, height, std::vector<std::uint8_t>(3 * static_cast<std::size_t>(width) * height, 128)};
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> grey(0, 255), size(4, 30);
  for (int k = 0; k < 1500; ++k) {
    const bool left = k % 4 != 0;
    std::uniform_int_distribution<int> ux(left ? 0 : width / 2, left ? width / 2 : width - 1), uy(0, height - 1);
    const int x0 = ux(rng), y0 = uy(rng), w = size(rng), h = size(rng);
    const auto g = static_cast<std::uint8_t>(grey(rng));
    for (int y = y0; y < std::min(height, y0 + h); ++y)
      for (int x = x0; x < std::min(width, x0 + w); ++x)
        for (int c = 0; c < 3; ++c) image.pixel(x, y)[c] = g;
  }
  return image;
}

TEST(OrbFeatures, SpreadOverTheImageWithinTheBudget) {
  const io::RgbImage image = random_rectangles(640, 480, 11);
  OrbParams params;
  const std::vector<Feature> features = extract_orb(image, params);
  ASSERT_GT(features.size(), 600u);
  EXPECT_LE(static_cast<int>(features.size()), params.num_features);
  int right = 0, levels_seen = 0;
  std::vector<int> per_level(static_cast<std::size_t>(params.num_levels), 0);
  for (const Feature& f : features) {
    right += f.uv.x() >= 320 ? 1 : 0;
    ASSERT_GE(f.octave, 0);
    ASSERT_LT(f.octave, params.num_levels);
    ++per_level[static_cast<std::size_t>(f.octave)];
    EXPECT_TRUE(f.uv.x() >= 0 && f.uv.x() < 640 && f.uv.y() >= 0 && f.uv.y() < 480);
  }
  for (const int n : per_level) levels_seen += n > 0 ? 1 : 0;
  // The right half has a quarter of the texture; bucketing still gives it a fair share.
  std::printf("[ info     ] %zu features, %d on the right half, %d levels used\n", features.size(), right, levels_seen);
  EXPECT_GT(right, static_cast<int>(features.size()) * 3 / 10);
  EXPECT_GE(levels_seen, 4);
}

TEST(OrbFeatures, DeterministicAndFallsBackOnLowContrast) {
  const io::RgbImage image = random_rectangles(320, 240, 5);
  const auto a = extract_orb(image), b = extract_orb(image);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].uv, b[i].uv);
    EXPECT_EQ(a[i].descriptor, b[i].descriptor);
  }
  // Contrast reduced to an eighth: FAST 20 finds few corners, the fallback of 7 finds more.
  io::RgbImage faint = image;
  for (auto& v : faint.rgb) v = static_cast<std::uint8_t>(120 + (v - 128) / 8);
  OrbParams no_fallback;
  no_fallback.fast_threshold_min = no_fallback.fast_threshold;
  EXPECT_GT(extract_orb(faint).size(), extract_orb(faint, no_fallback).size());
}

TEST(OrbFeatures, RejectsBadInput) {
  EXPECT_THROW((void)extract_orb(io::RgbImage{}), std::invalid_argument);
  io::RgbImage truncated{10, 10, std::vector<std::uint8_t>(10)};
  EXPECT_THROW((void)extract_orb(truncated), std::invalid_argument);
  OrbParams p;
  p.scale_factor = 1.0;
  EXPECT_THROW((void)extract_orb(random_rectangles(64, 64, 1), p), std::invalid_argument);
  EXPECT_EQ(hamming_distance(Descriptor{}, Descriptor{}), 0);
  Descriptor ones{};
  ones.fill(0xFF);
  EXPECT_EQ(hamming_distance(Descriptor{}, ones), 256);
}

TEST(OrbFeatures, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kNaN;
  const io::RgbImage image = random_rectangles(64, 64, 3);
  const auto with = [](auto change) {
    OrbParams p;
    change(p);
    return p;
  };
  const auto extract = [&](const OrbParams& p) { return [&, p] { (void)extract_orb(image, p); }; };
  vbic::testing::expect_all_rejected({
      {"empty", [] { (void)extract_orb(io::RgbImage{}); }, "empty"},
      {"negative size", [] { (void)extract_orb(io::RgbImage{-2, -2, std::vector<std::uint8_t>(12)}); }, "-2 x -2"},
      {"features 0", extract(with([](auto& p) { p.num_features = 0; })), "num_features"},
      {"features 2^31-1 (times oversampling overflows)", extract(with([](auto& p) { p.num_features = 2147483647; })), "num_features"},
      {"oversampling 2^31-1", extract(with([](auto& p) { p.oversampling = 2147483647; })), "oversampling"},
      {"levels 0", extract(with([](auto& p) { p.num_levels = 0; })), "num_levels"},
      {"scale NaN", extract(with([&](auto& p) { p.scale_factor = kNaN; })), "scale_factor"},
      {"fast 0", extract(with([](auto& p) { p.fast_threshold = 0; })), "fast_threshold"},
      {"cell 1", extract(with([](auto& p) { p.cell_size_px = 1; })), "cell_size_px"},
      {"edge 0", extract(with([](auto& p) { p.edge_threshold_px = 0; })), "edge_threshold_px"},
      {"level scales of -1 levels", [&] { (void)level_scales(with([](auto& p) { p.num_levels = -1; })); }, "num_levels"},
  });
  EXPECT_EQ(level_scales(OrbParams{}).size(), 8u);
}

}  // namespace
}  // namespace vbic::perception
