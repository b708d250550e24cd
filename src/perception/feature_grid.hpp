#pragma once
// Private: a frame's feature indices by 16-px grid cell, for the window searches (tracking's
// search by projection, loop closing's point fusion).

#include "vbic/perception/frame.hpp"

#include <vector>

namespace vbic::perception::detail {

class FeatureGrid {
 public:
  // Keeps a pointer to `frame`: the grid must not outlive it.
  FeatureGrid(const Frame& frame, int width, int height);
  // Features within `radius` pixels of (u, v) (a square window).
  void query(double u, double v, double radius, std::vector<int>& out) const;

 private:
  static constexpr int kCell = 16;
  int cols_ = 0, rows_ = 0;
  const Frame* frame_ = nullptr;
  std::vector<std::vector<int>> cells_;
};

}  // namespace vbic::perception::detail
