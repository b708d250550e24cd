#pragma once
// The inputs vbic reads, each with the library entry points a command calls on it: what the
// fuzzer mutates and the corpus replays (docs/benchmarks.md, "Parser fuzzing").
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace vbic::fuzz {

struct ParserFamily {
  std::string name;       ///< also the folder of its seeds (tests/fuzz/seeds/) and corpus cases
  std::string case_file;  ///< where a case is written inside the family's work folder
  /// Writes the files around the case once (e.g. the images a sequence list names).
  std::function<void(const std::filesystem::path& work)> prepare;
  /// Calls the entry points on the case; returns normally or throws.
  std::function<void(const std::filesystem::path& case_path)> parse;
  /// Repairs a mutated case's checksums (PNG chunk CRCs), so mutations reach the decoder
  /// rather than stopping at the first CRC check; empty for formats without any.
  std::function<void(std::string& bytes)> fixup;
};

/// Every family: clouds (ply, pcd, xyz, each then projected as `vbic project` does), polyline
/// CSV, scenario, scene, calibration, image sequences (tum, euroc, vbic-seq), PNG, PLY meshes.
[[nodiscard]] std::vector<ParserFamily> parser_families();

/// A seed or corpus file's bytes with "@DATA@" replaced by the repository's data/ folder, so
/// that mesh paths in YAML files resolve wherever the case is written.
[[nodiscard]] std::string read_case_file(const std::filesystem::path& path, const std::filesystem::path& data_dir);

}  // namespace vbic::fuzz
