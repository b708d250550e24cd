#pragma once
// Private: place recognition for relocalisation and loop detection. A vocabulary of binary
// words in a two-level tree, trained at run time from the map's own descriptors by k-majority
// clustering (k-means with Hamming distance and bitwise-majority centres) of the sample into
// ⌈√words⌉ branches and of each branch's members into as many words; an image becomes the
// histogram of its descriptors' words, and two images are compared by histogram intersection.
//
// Why this and not brute-force matching against every keyframe: a lost frame has ~1200
// descriptors and a keyframe ~500 map points, so brute force costs ~0.6 M Hamming distances per
// keyframe and grows with the map; quantising the frame once (1200 × 32 words down the tree) and scoring every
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
  // Clusters `sample` into about `words` words (⌈√words⌉² at most) in `iterations` rounds per
  // level; deterministic (initial centres are evenly spaced samples). An empty sample gives an
  // empty vocabulary.
  static Vocabulary train(const std::vector<Descriptor>& sample, int words, int iterations);

  [[nodiscard]] bool empty() const { return words_.empty(); }
  [[nodiscard]] int size() const { return static_cast<int>(words_.size()); }
  [[nodiscard]] int word_of(const Descriptor& d) const;
  // The histogram of `features`; with `words`, also each feature's word (for matching only
  // features of the same word: ~1/256 of the brute-force comparisons).
  [[nodiscard]] BowVector transform(const std::vector<Feature>& features, std::vector<int>* words = nullptr) const;

 private:
  std::vector<Descriptor> branches_;        // level 1
  std::vector<Descriptor> words_;           // level 2, branch by branch
  std::vector<int> first_word_, word_count_;  // per branch, its words in words_
};

// Histogram intersection Σ min(a_w, b_w) of two L1-normalised histograms: 1 for the same
// histogram, 0 for no word in common.
[[nodiscard]] double bow_score(const BowVector& a, const BowVector& b);

}  // namespace vbic::perception::detail
