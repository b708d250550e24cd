// A bounded scan of a YAML file's documents (see yaml_documents.hpp).
#include "yaml_documents.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <sstream>

namespace vbic::io::detail {
namespace {

// Where each document starts and where its first node is (what a message points at: the
// content after '---'); the content itself is built later by YAML::Load.
class DocumentStarts : public YAML::EventHandler {
 public:
  YAML::Mark start, first_node;
  void OnDocumentStart(const YAML::Mark& mark) override {
    start = first_node = mark;
    seen_node_ = false;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { node(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { node(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string&) override { node(mark); }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(mark);
  }
  void OnMapEnd() override {}

 private:
  void node(const YAML::Mark& mark) {
    if (!seen_node_) first_node = mark;
    seen_node_ = true;
  }
  bool seen_node_ = false;
};

}  // namespace

YamlDocuments scan_yaml_documents(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts handler;
  YamlDocuments docs;
  int previous_pos = -1;
  // A third call tells a real second document from a token the parser stops at ("{...},"):
  // a stuck parser starts the next document where the last one started.
  for (int call = 0; call < 3 && parser.HandleNextDocument(handler); ++call) {
    if (handler.start.pos == previous_pos) {
      docs.stuck = true;
      docs.stuck_at = handler.start;
      return docs;
    }
    previous_pos = handler.start.pos;
    if (call == 1) docs.second = handler.first_node;
    docs.count = std::min(call + 1, 2);
  }
  return docs;
}

}  // namespace vbic::io::detail
