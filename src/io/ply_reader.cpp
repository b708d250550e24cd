// PLY (ASCII, binary little- and big-endian): the x, y, z of the `vertex` element.
#include "cloud_readers.hpp"

#include <algorithm>
#include <charconv>
#include <optional>
#include <sstream>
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

// Reads whitespace-separated numbers from the ASCII body.
struct AsciiCursor {
  const char* p;
  const char* end;
  double next() {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) ++p;
    if (p >= end) fail("the data ends before the header's element counts are met");
    double v = 0;
    const auto r = std::from_chars(p, end, v);
    if (r.ec != std::errc()) fail("malformed number in the data: '" + std::string(p, std::min<std::size_t>(20, static_cast<std::size_t>(end - p))) + "'");
    p = r.ptr;
    return v;
  }
};

}  // namespace

geometry::PointCloud parse_ply(std::string_view bytes) {
  const std::size_t header_end = bytes.find("end_header");
  if (bytes.substr(0, 3) != "ply" || header_end == std::string_view::npos) fail("not a PLY file (no 'ply' magic or no 'end_header')");
  std::size_t body = bytes.find('\n', header_end);
  if (body == std::string_view::npos) fail("nothing after 'end_header'");
  ++body;

  std::istringstream header(std::string(bytes.substr(0, header_end)));
  std::string line;
  std::optional<Format> format;
  std::vector<Element> elements;
  int line_no = 0;
  while (std::getline(header, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    const auto where = " (header line " + std::to_string(line_no) + ")";
    if (key.empty() || key == "ply" || key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      std::string f;
      words >> f;
      if (f == "ascii") format = Format::ascii;
      else if (f == "binary_little_endian") format = Format::binary_le;
      else if (f == "binary_big_endian") format = Format::binary_be;
      else fail("unknown format '" + f + "'" + where);
    } else if (key == "element") {
      Element e;
      long long count = -1;
      words >> e.name >> count;
      if (!words || count < 0) fail("malformed element line '" + line + "'" + where);
      e.count = static_cast<std::size_t>(count);
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) fail("property before any element" + where);
      Property p;
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type >> p.name;
        const auto ct = scalar_type(count_type), it = scalar_type(item_type);
        if (!ct || !it || p.name.empty()) fail("malformed list property '" + line + "'" + where);
        p.is_list = true;
        p.count_type = *ct;
        p.type = *it;
      } else {
        words >> p.name;
        const auto t = scalar_type(type);
        if (!t || p.name.empty()) fail("malformed property '" + line + "'" + where);
        p.type = *t;
      }
      elements.back().properties.push_back(p);
    } else {
      fail("unknown header keyword '" + key + "'" + where);
    }
  }
  if (!format) fail("no 'format' line in the header");

  geometry::PointCloud cloud;
  const char* p = bytes.data() + body;
  const char* end = bytes.data() + bytes.size();
  AsciiCursor ascii{p, end};
  const bool big = *format == Format::binary_be;
  bool have_vertices = false;
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex";
    int ix = -1, iy = -1, iz = -1;
    std::size_t fixed_size = 0;
    for (std::size_t k = 0; k < e.properties.size(); ++k) {
      const Property& prop = e.properties[k];
      fixed_size += prop.is_list ? 0 : scalar_size(prop.type);
      if (is_vertex && !prop.is_list) {
        if (prop.name == "x") ix = static_cast<int>(k);
        if (prop.name == "y") iy = static_cast<int>(k);
        if (prop.name == "z") iz = static_cast<int>(k);
      }
    }
    if (is_vertex) {
      if (ix < 0 || iy < 0 || iz < 0) fail("the vertex element lacks an x, y or z property");
      // Guard against a count the file cannot hold before reserving memory for it.
      const std::size_t min_item = *format == Format::ascii ? 6 : std::max<std::size_t>(fixed_size, 1);
      if (e.count > static_cast<std::size_t>(end - (*format == Format::ascii ? ascii.p : p)) / min_item + 1) {
        fail("the header announces " + std::to_string(e.count) + " vertices, more than the file can hold");
      }
      cloud.points.reserve(e.count);
      have_vertices = true;
    }
    if (e.properties.empty()) continue;  // nothing to read, however many items it claims
    if (!is_vertex) {
      const std::size_t min_other = *format == Format::ascii ? 2 : std::max<std::size_t>(fixed_size, 1);
      if (e.count > static_cast<std::size_t>(end - (*format == Format::ascii ? ascii.p : p)) / min_other + 1) {
        fail("the header announces " + std::to_string(e.count) + " '" + e.name + "' items, more than the file can hold");
      }
    }
    // One value of the given type, from whichever body the file has.
    const auto next_value = [&](ScalarType type) {
      if (*format == Format::ascii) return ascii.next();
      if (static_cast<std::size_t>(end - p) < scalar_size(type)) fail("the data is truncated");
      const double v = read_scalar(p, type, big);
      p += scalar_size(type);
      return v;
    };
    double xyz[3] = {0, 0, 0};
    for (std::size_t item = 0; item < e.count; ++item) {
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const Property& prop = e.properties[k];
        std::size_t n = 1;
        if (prop.is_list) {
          const double c = next_value(prop.count_type);
          if (c < 0 || c > 1e9) fail("a list length is out of range");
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
