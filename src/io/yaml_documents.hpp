#pragma once
// How many YAML documents a file holds, without yaml-cpp's LoadAll: in yaml-cpp 0.7 (Debian 12)
// LoadAll never returns on a document it cannot start (a stray ',' first: the parser reports
// the same empty document forever, growing a vector until memory runs out; jbeder/yaml-cpp
// PR 1319, fixed after 0.8). Found by tests/fuzz. Private to vbic_io.
#include <yaml-cpp/mark.h>

#include <string>

namespace vbic::io::detail {

struct YamlDocuments {
  int count = 0;                 ///< 0, 1, or 2 (meaning "more than one": the scan stops there)
  YAML::Mark second;             ///< the second document's first node (count == 2)
  bool stuck = false;            ///< the parser made no progress: a token it cannot read
  YAML::Mark stuck_at;           ///< where that token is
};

/// Scans `text` with yaml-cpp's event parser, at most three documents, stopping at one that
/// starts where the previous one did. Throws yaml-cpp's exceptions (ParserException,
/// DeepRecursion) as YAML::Load would.
[[nodiscard]] YamlDocuments scan_yaml_documents(const std::string& text);

}  // namespace vbic::io::detail
