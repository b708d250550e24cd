#pragma once
/// \file
/// The mean of many estimates of one pose, e.g. a map frame registered to the world from every
/// camera pose a mapper and a motion-capture system both give.

#include "vbic/geometry/se3.hpp"

#include <vector>

namespace vbic::geometry {

/// The chordal L2 mean: the rotation nearest (in the Frobenius norm) to the mean of the
/// samples' rotation matrices, and the mean of their positions. For samples of one pose with
/// small independent errors this is the least-squares estimate, with errors shrinking as
/// 1/√n. Throws std::invalid_argument for no samples, a non-finite one, one whose position is
/// beyond ±kMaxCoordinate_m (point_cloud.hpp), or rotations spread so far that their mean
/// matrix is (nearly) singular, which has no meaningful mean.
Posed chordal_mean(const std::vector<Posed>& samples);

}  // namespace vbic::geometry
