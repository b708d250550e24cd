// PLY (ASCII, binary little- and big-endian): the x, y, z of the `vertex` element.
#include "cloud_readers.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbic::io::detail {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::runtime_error("PLY: " + what); }

std::optional<ScalarType> scalar_type(const std::string& t) {
  if (t == "char" || t == "int8") return ScalarType::i8;
  if (t == "uchar" || t == "uint8") return ScalarType::u8;
  if (t == "short" || t == "int16") return ScalarType::i16;
  if (t == "ushort" || t == "uint16") return ScalarType::u16;
  if (t == "int" || t == "int32") return ScalarType::i32;
  if (t == "uint" || t == "uint32") return ScalarType::u32;
  if (t == "float" || t == "float32") return ScalarType::f32;
  if (t == "double" || t == "float64") return ScalarType::f64;
  return std::nullopt;
}

struct Property {
  std::string name;
  ScalarType type = ScalarType::f32;
  bool is_list = false;
  ScalarType count_type = ScalarType::u8;
};
struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> properties;
};

enum class Format { ascii, binary_le, binary_be };

struct Header {
  Format format = Format::ascii;
  std::vector<Element> elements;
  std::vector<int> element_lines;  // the header line of each element, for messages
  std::size_t body = 0;            // offset of the first byte after the 'end_header' line
};

// A header line as it may be quoted in a message: short, printable.
std::string quoted(std::string_view line) {
  std::string q(1, '\'');  // (not "'" + std::string: GCC 12 warns falsely of an overlap there)
  q += printable(line, 60);
  q += '\'';
  return q;
}

// The header, line by line up to its own 'end_header' line (not the first occurrence of the
// word, which a comment may hold). Every count is a whole token of digits.
Header parse_header(std::string_view bytes) {
  Header h;
  bool have_format = false, ended = false;
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < bytes.size() && !ended) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) eol = bytes.size();
    const std::string_view line = bytes.substr(pos, eol - pos);
    pos = std::min(eol + 1, bytes.size());
    ++line_no;
    const std::vector<std::string_view> words = split_words(line);
    const std::string where = " (header line " + std::to_string(line_no) + " " + quoted(line) + ")";
    if (line_no == 1) {
      if (words.size() != 1 || words[0] != "ply") fail("not a PLY file (the first line must be 'ply')");
      continue;
    }
    if (words.empty()) continue;
    const std::string_view key = words[0];
    if (key == "end_header") {
      ended = true;
    } else if (key == "comment" || key == "obj_info") {
      continue;
    } else if (key == "format") {
      const std::string_view f = words.size() >= 2 ? words[1] : std::string_view();
      if (f == "ascii") h.format = Format::ascii;
      else if (f == "binary_little_endian") h.format = Format::binary_le;
      else if (f == "binary_big_endian") h.format = Format::binary_be;
      else fail("unknown format '" + std::string(f) + "'" + where + "; expected ascii, binary_little_endian or binary_big_endian");
      have_format = true;
    } else if (key == "element") {
      if (words.size() != 3) fail("malformed element line" + where + "; expected 'element <name> <count>'");
      const std::optional<std::uint64_t> count = parse_count(words[2]);
      if (!count) {
        fail("the count '" + std::string(words[2]) + "' is not a whole number" + where +
             "; expected 'element <name> <count>' with the count in decimal digits, e.g. 'element vertex 1000'");
      }
      Element e;
      e.name = std::string(words[1]);
      e.count = static_cast<std::size_t>(*count);
      h.elements.push_back(e);
      h.element_lines.push_back(line_no);
    } else if (key == "property") {
      if (h.elements.empty()) fail("property before any element" + where);
      Property p;
      if (words.size() >= 2 && words[1] == "list") {
        const auto ct = words.size() == 5 ? scalar_type(std::string(words[2])) : std::nullopt;
        const auto it = words.size() == 5 ? scalar_type(std::string(words[3])) : std::nullopt;
        if (!ct || !it) fail("malformed list property" + where + "; expected 'property list <count type> <item type> <name>'");
        p.is_list = true;
        p.count_type = *ct;
        p.type = *it;
        p.name = std::string(words[4]);
      } else {
        const auto t = words.size() == 3 ? scalar_type(std::string(words[1])) : std::nullopt;
        if (!t) fail("malformed property" + where + "; expected 'property <type> <name>' with a type such as float or uchar");
        p.type = *t;
        p.name = std::string(words[2]);
      }
      h.elements.back().properties.push_back(p);
    } else {
      fail("unknown header keyword '" + std::string(key.substr(0, 40)) + "'" + where +
           "; expected comment, format, element, property or end_header");
    }
  }
  if (!ended) fail("not a PLY file (the header stops before its 'end_header' line)");
  if (!have_format) fail("no 'format' line in the header");
  h.body = pos;
  return h;
}

// Checks, before anything is allocated, that the body can hold the items of elements
// [0, last]: at least the fixed-size properties (and each list's length) in binary, at least
// a digit and a separator per value in ASCII (one item of slack: the last value needs no
// separator, and a short last item is reported while reading, with its place).
void check_counts(const Header& h, std::size_t body_size, std::size_t last) {
  std::uint64_t budget = body_size;
  for (std::size_t k = 0; k <= last && k < h.elements.size(); ++k) {
    const Element& e = h.elements[k];
    std::uint64_t per_item = 0;
    for (const Property& p : e.properties) {
      per_item += h.format == Format::ascii ? 2 : scalar_size(p.is_list ? p.count_type : p.type);
    }
    if (per_item == 0 || e.count == 0) continue;  // nothing to read, however many items it claims
    const std::uint64_t slack = h.format == Format::ascii ? per_item : 0;
    if (e.count > (budget + slack) / per_item) {
      const std::string what = e.name == "vertex" ? "vertices" : "'" + e.name + "' items";
      fail("the header announces " + std::to_string(e.count) + " " + what + " (header line " +
           std::to_string(h.element_lines[k]) + "), more than the file can hold: " + std::to_string(body_size) +
           " bytes of data, at least " + std::to_string(per_item) + " needed per item");
    }
    budget -= std::min<std::uint64_t>(budget, e.count * per_item);
  }
}

// Reads whitespace-separated numbers from the ASCII body; errors name the item being read.
struct AsciiCursor {
  const char* p;
  const char* end;
  const Element* element = nullptr;
  std::size_t item = 0;
  // Meshes go to assimp, whose ASCII reader takes one item per line (a lone '\r' ends a line
  // for it, and a face misread that way aborts its triangulation): then each item must be
  // on a line of its own. Clouds are read here and may wrap.
  bool one_item_per_line = false;
  double next() {
    if (one_item_per_line) {
      while (p < end && (*p == ' ' || *p == '\t')) ++p;
      if (p < end && (*p == '\n' || *p == '\r')) {
        fail("the line of " + element->name + " " + std::to_string(item) +
             " ends before its values do; expected each item on one line, ending in \\n or \\r\\n");
      }
    } else {
      while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) ++p;
    }
    // Built only on failure: this runs once per value.
    const auto where = [&] { return element ? " (" + element->name + " " + std::to_string(item) + ")" : std::string(); };
    if (p >= end) fail("the data ends before the header's element counts are met" + where());
    double v = 0;
    const auto r = std::from_chars(p, end, v);
    if (r.ec != std::errc()) {
      const char* word_end = std::find_if(p, end, [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; });
      fail("malformed number in the data" + where() + ": '" +
           printable(std::string_view(p, static_cast<std::size_t>(word_end - p)), 20) + "'; expected a decimal number");
    }
    p = r.ptr;
    return v;
  }
  // Before an item: assimp aborts on a blank line inside the data as well.
  void begin_line() {
    while (p < end && (*p == ' ' || *p == '\t')) ++p;
    if (p < end && (*p == '\n' || *p == '\r')) {
      fail("a blank line where " + element->name + " " + std::to_string(item) +
           " should be; expected each item on one line, with no blank lines in the data");
    }
  }
  // After an item: nothing but spaces until the line ends.
  void end_line() {
    while (p < end && (*p == ' ' || *p == '\t')) ++p;
    if (p == end) return;
    if (*p == '\n' || (*p == '\r' && p + 1 < end && p[1] == '\n')) {
      p += *p == '\n' ? 1 : 2;
      return;
    }
    const char* line_end = std::find_if(p, end, [](char c) { return c == '\n' || c == '\r'; });
    fail(element->name + " " + std::to_string(item) + ": '" +
         printable(std::string_view(p, static_cast<std::size_t>(line_end - p)), 20) +
         "' after its values; expected each item on one line, ending in \\n or \\r\\n");
  }
};

}  // namespace

void validate_ply_mesh(std::string_view bytes) {
  const Header h = parse_header(bytes);
  check_counts(h, bytes.size() - h.body, h.elements.size());
  const char* p = bytes.data() + h.body;
  const char* end = bytes.data() + bytes.size();
  AsciiCursor ascii{p, end};
  const bool big = h.format == Format::binary_be;
  const auto next_value = [&](ScalarType type) {
    if (h.format == Format::ascii) return ascii.next();
    if (static_cast<std::size_t>(end - p) < scalar_size(type)) fail("the data is truncated");
    const double v = read_scalar(p, type, big);
    p += scalar_size(type);
    return v;
  };
  // Every value is read: assimp aborts (ai_assert) on faces that are not polygons, and reads
  // indices and lengths from misaligned data as they come.
  std::uint64_t vertices = 0;
  bool have_vertices = false;
  for (const Element& e : h.elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    if (is_vertex) {
      vertices = e.count;
      have_vertices = true;
    }
    if (is_face && !have_vertices) fail("the 'face' element comes before the 'vertex' element");
    ascii.element = &e;
    ascii.one_item_per_line = h.format == Format::ascii;
    for (std::size_t item = 0; item < e.count; ++item) {
      ascii.item = item;
      if (ascii.one_item_per_line) ascii.begin_line();
      for (const Property& prop : e.properties) {
        const bool indices = is_face && prop.is_list && (prop.name == "vertex_indices" || prop.name == "vertex_index");
        std::size_t n = 1;
        if (prop.is_list) {
          const double c = next_value(prop.count_type);
          if (!(c >= 0 && c <= 1e6) || c != std::floor(c)) {
            fail(e.name + " " + std::to_string(item) + ": list length " + std::to_string(c) + " of '" + prop.name +
                 "' is not a whole number in [0, 1e6]");
          }
          if (indices && c < 3) {
            fail("face " + std::to_string(item) + " has " + std::to_string(static_cast<int>(c)) +
                 " vertex indices; expected at least 3 (a polygon)");
          }
          n = static_cast<std::size_t>(c);
        }
        for (std::size_t j = 0; j < n; ++j) {
          const double v = next_value(prop.type);
          if (!std::isfinite(v)) fail(e.name + " " + std::to_string(item) + ": '" + prop.name + "' is not finite");
          if (indices && (v < 0 || v >= static_cast<double>(vertices) || v != std::floor(v))) {
            fail("face " + std::to_string(item) + ": vertex index " + std::to_string(v) + " is not one of the " +
                 std::to_string(vertices) + " vertices");
          }
        }
      }
      if (ascii.one_item_per_line) ascii.end_line();
    }
  }
  if (!have_vertices) fail("no 'vertex' element");
}

geometry::PointCloud parse_ply(std::string_view bytes) {
  const Header header = parse_header(bytes);
  const Format format = header.format;
  const std::vector<Element>& elements = header.elements;
  const std::size_t body = header.body;
  const auto vertex = std::find_if(elements.begin(), elements.end(), [](const Element& e) { return e.name == "vertex"; });
  if (vertex == elements.end()) fail("no 'vertex' element");
  check_counts(header, bytes.size() - body, static_cast<std::size_t>(vertex - elements.begin()));

  geometry::PointCloud cloud;
  const char* p = bytes.data() + body;
  const char* end = bytes.data() + bytes.size();
  AsciiCursor ascii{p, end};
  const bool big = format == Format::binary_be;
  bool have_vertices = false;
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex";
    int ix = -1, iy = -1, iz = -1;
    for (std::size_t k = 0; k < e.properties.size(); ++k) {
      const Property& prop = e.properties[k];
      if (is_vertex && !prop.is_list) {
        if (prop.name == "x") ix = static_cast<int>(k);
        if (prop.name == "y") iy = static_cast<int>(k);
        if (prop.name == "z") iz = static_cast<int>(k);
      }
    }
    if (is_vertex) {
      if (ix < 0 || iy < 0 || iz < 0) fail("the vertex element lacks an x, y or z property");
      cloud.points.reserve(e.count);  // check_counts bounded it by the file's length
      have_vertices = true;
    }
    if (e.properties.empty()) continue;  // nothing to read, however many items it claims
    // One value of the given type, from whichever body the file has.
    const auto next_value = [&](ScalarType type) {
      if (format == Format::ascii) return ascii.next();
      if (static_cast<std::size_t>(end - p) < scalar_size(type)) fail("the data is truncated");
      const double v = read_scalar(p, type, big);
      p += scalar_size(type);
      return v;
    };
    double xyz[3] = {0, 0, 0};
    ascii.element = &e;
    for (std::size_t item = 0; item < e.count; ++item) {
      ascii.item = item;
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const Property& prop = e.properties[k];
        std::size_t n = 1;
        if (prop.is_list) {
          const double c = next_value(prop.count_type);
          if (!(c >= 0 && c <= 1e9) || c != std::floor(c)) fail("a list length is out of range (not a whole number in [0, 1e9])");
          n = static_cast<std::size_t>(c);
        }
        for (std::size_t j = 0; j < n; ++j) {
          const double v = next_value(prop.type);
          const int ki = static_cast<int>(k);
          if (ki == ix) xyz[0] = v;
          if (ki == iy) xyz[1] = v;
          if (ki == iz) xyz[2] = v;
        }
      }
      if (is_vertex) cloud.points.emplace_back(xyz[0], xyz[1], xyz[2]);
    }
    if (is_vertex) break;  // nothing after the vertices is needed
  }
  if (!have_vertices) fail("no 'vertex' element");
  return cloud;
}

}  // namespace vbic::io::detail
