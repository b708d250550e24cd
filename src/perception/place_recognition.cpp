// Flat binary vocabulary and histogram scores (place_recognition.hpp).
#include "place_recognition.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <map>

namespace vbic::perception::detail {

Vocabulary Vocabulary::train(const std::vector<Descriptor>& sample, int words, int iterations) {
  Vocabulary v;
  const int n = static_cast<int>(sample.size());
  const int k = std::min(words, n);
  if (k <= 0) return v;
  for (int i = 0; i < k; ++i) v.words_.push_back(sample[static_cast<std::size_t>(static_cast<long long>(i) * n / k)]);
  std::vector<int> assignment(sample.size(), 0);
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t s = 0; s < sample.size(); ++s) assignment[s] = v.word_of(sample[s]);
    // Each word becomes the bitwise majority of its members; a word left without members keeps
    // its descriptor.
    std::vector<std::array<int, 256>> ones(v.words_.size());
    std::vector<int> members(v.words_.size(), 0);
    for (auto& o : ones) o.fill(0);
    for (std::size_t s = 0; s < sample.size(); ++s) {
      const auto w = static_cast<std::size_t>(assignment[s]);
      ++members[w];
      for (int b = 0; b < 256; ++b) ones[w][static_cast<std::size_t>(b)] += (sample[s][static_cast<std::size_t>(b / 8)] >> (b % 8)) & 1;
    }
    for (std::size_t w = 0; w < v.words_.size(); ++w) {
      if (members[w] == 0) continue;
      Descriptor d{};
      for (int b = 0; b < 256; ++b) {
        if (2 * ones[w][static_cast<std::size_t>(b)] > members[w]) d[static_cast<std::size_t>(b / 8)] |= static_cast<std::uint8_t>(1u << (b % 8));
      }
      v.words_[w] = d;
    }
  }
  return v;
}

int Vocabulary::word_of(const Descriptor& d) const {
  int best = std::numeric_limits<int>::max(), best_w = 0;
  for (int w = 0; w < static_cast<int>(words_.size()); ++w) {
    const int dist = hamming_distance(d, words_[static_cast<std::size_t>(w)]);
    if (dist < best) best = dist, best_w = w;
  }
  return best_w;
}

BowVector Vocabulary::transform(const std::vector<Feature>& features, std::vector<int>* words) const {
  BowVector out;
  if (words) words->clear();
  if (words_.empty() || features.empty()) return out;
  std::map<int, int> counts;
  for (const Feature& f : features) {
    const int w = word_of(f.descriptor);
    ++counts[w];
    if (words) words->push_back(w);
  }
  const double inv = 1.0 / static_cast<double>(features.size());
  out.reserve(counts.size());
  for (const auto& [w, c] : counts) out.emplace_back(w, c * inv);
  return out;
}

double bow_score(const BowVector& a, const BowVector& b) {
  double s = 0.0;
  auto i = a.begin(), j = b.begin();
  while (i != a.end() && j != b.end()) {
    if (i->first < j->first) {
      ++i;
    } else if (j->first < i->first) {
      ++j;
    } else {
      s += std::min(i->second, j->second);
      ++i, ++j;
    }
  }
  return s;
}

}  // namespace vbic::perception::detail
