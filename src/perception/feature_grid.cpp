#include "feature_grid.hpp"

#include <algorithm>
#include <cmath>

namespace vbic::perception::detail {

FeatureGrid::FeatureGrid(const Frame& frame, int width, int height)
    : cols_((width + kCell - 1) / kCell), rows_((height + kCell - 1) / kCell), frame_(&frame) {
  cells_.resize(static_cast<std::size_t>(cols_ * rows_));
  for (int i = 0; i < static_cast<int>(frame.features.size()); ++i) {
    const Eigen::Vector2d& uv = frame.features[static_cast<std::size_t>(i)].uv;
    const int cx = std::clamp(static_cast<int>(std::floor(uv.x() / kCell)), 0, cols_ - 1);
    const int cy = std::clamp(static_cast<int>(std::floor(uv.y() / kCell)), 0, rows_ - 1);
    cells_[static_cast<std::size_t>(cy * cols_ + cx)].push_back(i);
  }
}

void FeatureGrid::query(double u, double v, double radius, std::vector<int>& out) const {
  out.clear();
  const int x0 = std::max(0, static_cast<int>(std::floor((u - radius) / kCell)));
  const int x1 = std::min(cols_ - 1, static_cast<int>(std::floor((u + radius) / kCell)));
  const int y0 = std::max(0, static_cast<int>(std::floor((v - radius) / kCell)));
  const int y1 = std::min(rows_ - 1, static_cast<int>(std::floor((v + radius) / kCell)));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      for (const int i : cells_[static_cast<std::size_t>(y * cols_ + x)]) {
        const Eigen::Vector2d& uv = frame_->features[static_cast<std::size_t>(i)].uv;
        if (std::abs(uv.x() - u) <= radius && std::abs(uv.y() - v) <= radius) out.push_back(i);
      }
    }
  }
}

}  // namespace vbic::perception::detail
