#pragma once
// Private: place recognition for relocalisation and loop detection. A flat vocabulary of binary
// words, trained at run time from the map's own descriptors by k-majority clustering (k-means
// with Hamming distance and bitwise-majority centres); an image becomes the histogram of its
// descriptors' nearest words, and two images are compared by histogram intersection.
//
// Why this and not brute-force matching against every keyframe: a lost frame has ~1200
// descriptors and a keyframe ~500 map points, so brute force costs ~0.6 M Hamming distances per
// keyframe and grows with the map; quantising the frame once (1200 × 256 words) and scoring every
// keyframe's histogram is a fixed ~1 ms, after which only the few best keyframes are matched
// descriptor by descriptor. No idf weighting: the map covers one target and the vocabulary is
// trained on a few of its keyframes, where most words occur in every keyframe (idf ≈ 0).

#include "vbic/perception/frame.hpp"

#include <utility>
#include <vector>

namespace vbic::perception::detail {

// Sparse, L1-normalised word histogram: (word, weight) sorted by word.
using BowVector = std::vector<std::pair<int, double>>;

class Vocabulary {
 public:
  // Clusters `sample` into at most `words` words in `iterations` rounds; deterministic (the
  // initial words are evenly spaced samples). An empty sample gives an empty vocabulary.
  static Vocabulary train(const std::vector<Descriptor>& sample, int words, int iterations);

  [[nodiscard]] bool empty() const { return words_.empty(); }
  [[nodiscard]] int size() const { return static_cast<int>(words_.size()); }
  [[nodiscard]] int word_of(const Descriptor& d) const;
  // The histogram of `features`; with `words`, also each feature's word (for matching only
  // features of the same word: ~1/256 of the brute-force comparisons).
  [[nodiscard]] BowVector transform(const std::vector<Feature>& features, std::vector<int>* words = nullptr) const;

 private:
  std::vector<Descriptor> words_;
};

// Histogram intersection Σ min(a_w, b_w) of two L1-normalised histograms: 1 for the same
// histogram, 0 for no word in common.
[[nodiscard]] double bow_score(const BowVector& a, const BowVector& b);

}  // namespace vbic::perception::detail
