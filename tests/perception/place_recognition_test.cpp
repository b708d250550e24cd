// The run-time binary vocabulary (src/perception/place_recognition.hpp): clustering against
// brute force, determinism, and the histogram score's bounds.
#include "../../src/perception/place_recognition.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

namespace vbic::perception::detail {
namespace {

Descriptor random_descriptor(std::mt19937_64& rng) {
  Descriptor d;
  for (auto& x : d) x = static_cast<std::uint8_t>(std::uniform_int_distribution<int>(0, 255)(rng));
  return d;
}

// `n` noisy copies (each bit flipped with probability p) of each of `centres`.
std::vector<Descriptor> clusters(const std::vector<Descriptor>& centres, int n, double p, std::mt19937_64& rng) {
  std::vector<Descriptor> out;
  std::bernoulli_distribution flip(p);
  for (int i = 0; i < n; ++i) {
    for (const Descriptor& c : centres) {
      Descriptor d = c;
      for (int b = 0; b < 256; ++b) {
        if (flip(rng)) d[static_cast<std::size_t>(b / 8)] ^= static_cast<std::uint8_t>(1u << (b % 8));
      }
      out.push_back(d);
    }
  }
  return out;
}

TEST(Vocabulary, NoisyCopiesShareAWordAndTrainingIsDeterministic) {
  std::mt19937_64 rng(3);
  std::vector<Descriptor> centres;
  for (int i = 0; i < 16; ++i) centres.push_back(random_descriptor(rng));
  std::vector<Descriptor> sample = clusters(centres, 40, 0.05, rng);
  std::vector<std::size_t> centre_of(sample.size());
  for (std::size_t i = 0; i < sample.size(); ++i) centre_of[i] = i % centres.size();
  for (std::size_t i = sample.size(); i-- > 1;) {  // a seeded shuffle, as keyframes mix places
    const std::size_t j = std::uniform_int_distribution<std::size_t>(0, i)(rng);
    std::swap(sample[i], sample[j]);
    std::swap(centre_of[i], centre_of[j]);
  }
  const Vocabulary v = Vocabulary::train(sample, 16, 4);
  const Vocabulary again = Vocabulary::train(sample, 16, 4);
  ASSERT_EQ(v.size(), 16);
  std::vector<Feature> features;
  for (const Descriptor& d : sample) features.push_back(Feature{.descriptor = d});
  std::vector<int> words, words_again;
  (void)v.transform(features, &words);
  (void)again.transform(features, &words_again);
  EXPECT_EQ(words, words_again);
  // Noisy copies of one centre (~13 bits off, centres ~128 apart) share one word (k-majority may
  // leave an initial sample alone in a word of its own), and most centres get a word of their
  // own (evenly spaced initial samples may merge a few).
  std::vector<std::map<int, int>> words_of_centre(centres.size());
  for (std::size_t i = 0; i < sample.size(); ++i) ++words_of_centre[centre_of[i]][words[i]];
  std::vector<int> word_of_centre;
  for (const auto& counts : words_of_centre) {
    const auto top = std::max_element(counts.begin(), counts.end(),
                                      [](const auto& a, const auto& b) { return a.second < b.second; });
    EXPECT_GE(top->second, 36);  // of 40
    word_of_centre.push_back(top->first);
  }
  std::sort(word_of_centre.begin(), word_of_centre.end());
  const auto distinct = std::unique(word_of_centre.begin(), word_of_centre.end()) - word_of_centre.begin();
  EXPECT_GE(distinct, 12);
}

TEST(Vocabulary, ScoreIsOneForTheSameImageAndLowForAnother) {
  std::mt19937_64 rng(5);
  std::vector<Descriptor> sample;
  for (int i = 0; i < 2000; ++i) sample.push_back(random_descriptor(rng));
  const Vocabulary v = Vocabulary::train(sample, 256, 2);
  std::vector<Feature> a, b;
  for (int i = 0; i < 500; ++i) a.push_back(Feature{.descriptor = sample[static_cast<std::size_t>(i)]});
  for (int i = 1000; i < 1500; ++i) b.push_back(Feature{.descriptor = sample[static_cast<std::size_t>(i)]});
  const BowVector ha = v.transform(a), hb = v.transform(b);
  double sum = 0.0;
  for (const auto& [w, x] : ha) sum += x;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(bow_score(ha, ha), 1.0, 1e-12);
  EXPECT_LT(bow_score(ha, hb), 0.8);
  EXPECT_GE(bow_score(ha, hb), 0.0);
  EXPECT_TRUE(Vocabulary::train({}, 10, 3).empty());
  EXPECT_TRUE(Vocabulary{}.transform(a).empty());
}

}  // namespace
}  // namespace vbic::perception::detail
