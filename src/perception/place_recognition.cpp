// Flat binary vocabulary and histogram scores (place_recognition.hpp).
#include "place_recognition.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

namespace vbic::perception::detail {

namespace {

int nearest(const std::vector<Descriptor>& words, std::size_t first, std::size_t count, const Descriptor& d) {
  int best = std::numeric_limits<int>::max(), best_w = 0;
  for (std::size_t w = 0; w < count; ++w) {
    const int dist = hamming_distance(d, words[first + w]);
    if (dist < best) best = dist, best_w = static_cast<int>(w);
  }
  return best_w;
}

// k-majority clustering of `sample` into at most k centres (evenly spaced initial samples).
std::vector<Descriptor> k_majority(const std::vector<Descriptor>& sample, int k, int iterations) {
  const int n = static_cast<int>(sample.size());
  k = std::min(k, n);
  std::vector<Descriptor> centres;
  for (int i = 0; i < k; ++i) centres.push_back(sample[static_cast<std::size_t>(static_cast<long long>(i) * n / k)]);
  std::vector<int> assignment(sample.size(), 0);
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t s = 0; s < sample.size(); ++s) assignment[s] = nearest(centres, 0, centres.size(), sample[s]);
    // Each centre becomes the bitwise majority of its members; one without members stays.
    std::vector<std::array<int, 256>> ones(centres.size());
    std::vector<int> members(centres.size(), 0);
    for (auto& o : ones) o.fill(0);
    for (std::size_t s = 0; s < sample.size(); ++s) {
      const auto w = static_cast<std::size_t>(assignment[s]);
      ++members[w];
      for (int b = 0; b < 256; ++b) ones[w][static_cast<std::size_t>(b)] += (sample[s][static_cast<std::size_t>(b / 8)] >> (b % 8)) & 1;
    }
    for (std::size_t w = 0; w < centres.size(); ++w) {
      if (members[w] == 0) continue;
      Descriptor d{};
      for (int b = 0; b < 256; ++b) {
        if (2 * ones[w][static_cast<std::size_t>(b)] > members[w]) d[static_cast<std::size_t>(b / 8)] |= static_cast<std::uint8_t>(1u << (b % 8));
      }
      centres[w] = d;
    }
  }
  return centres;
}

}  // namespace

Vocabulary Vocabulary::train(const std::vector<Descriptor>& sample, int words, int iterations) {
  Vocabulary v;
  if (sample.empty() || words <= 0) return v;
  // Two levels of ⌈√words⌉ branches: a descriptor is compared with 2√words words, not all of
  // them (32 instead of 256 Hamming distances), at the price of the nearest word being found
  // within the nearest branch only.
  const int branching = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(words)))));
  v.branches_ = k_majority(sample, branching, iterations);
  std::vector<std::vector<Descriptor>> members(v.branches_.size());
  for (const Descriptor& d : sample) members[static_cast<std::size_t>(nearest(v.branches_, 0, v.branches_.size(), d))].push_back(d);
  for (std::size_t b = 0; b < v.branches_.size(); ++b) {
    v.first_word_.push_back(static_cast<int>(v.words_.size()));
    // A branch without members (its centre never won) gets its centre as its only word.
    const std::vector<Descriptor> leaves = members[b].empty() ? std::vector<Descriptor>{v.branches_[b]}
                                                              : k_majority(members[b], branching, iterations);
    v.words_.insert(v.words_.end(), leaves.begin(), leaves.end());
    v.word_count_.push_back(static_cast<int>(leaves.size()));
  }
  return v;
}

int Vocabulary::word_of(const Descriptor& d) const {
  const auto b = static_cast<std::size_t>(nearest(branches_, 0, branches_.size(), d));
  return first_word_[b] + nearest(words_, static_cast<std::size_t>(first_word_[b]), static_cast<std::size_t>(word_count_[b]), d);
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
