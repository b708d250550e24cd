#pragma once
// Mutations of a seed file's bytes, as a careless user or a hostile file would make them: bit
// flips, inserted and deleted bytes, numbers replaced by extremes, truncation, repeated lines.
#include <cstdint>
#include <random>
#include <string>

namespace vbic::fuzz {

class Mutator {
 public:
  /// Case `index` of a run seeded with `seed` always makes the same mutations (reproducible).
  Mutator(std::uint64_t seed, std::uint64_t index);

  /// One to four mutations of `bytes`; returns the names of those applied, e.g. "number,truncate".
  std::string mutate(std::string& bytes);

 private:
  std::size_t pick(std::size_t n);  // uniform in [0, n), n > 0
  std::string mutate_once(std::string& bytes);
  std::mt19937_64 rng_;
};

}  // namespace vbic::fuzz
