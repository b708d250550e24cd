#pragma once
// Private: the closest and second-closest descriptor distances among a point's candidate
// features, for the matching's distance and ratio tests (ORB-SLAM2's nearest-neighbour ratio).

#include <limits>

namespace vbic::perception::detail {

struct BestTwoMatches {
  int best = std::numeric_limits<int>::max();
  int second = std::numeric_limits<int>::max();
  int best_index = -1;
  void offer(int distance, int index) {
    if (distance < best) {
      second = best, best = distance, best_index = index;
    } else if (distance < second) {
      second = distance;
    }
  }
  // A match at most `max_distance` away and clearly closer than the runner-up (if any).
  [[nodiscard]] bool accepted(int max_distance, double ratio) const {
    return best_index >= 0 && best <= max_distance && (second == std::numeric_limits<int>::max() || best <= ratio * second);
  }
};

}  // namespace vbic::perception::detail
