// PCD v0.7 (ascii, binary, binary_compressed): the x, y, z fields.
#include "cloud_readers.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbic::io::detail {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::runtime_error("PCD: " + what); }

struct Field {
  std::string name;
  std::size_t size = 4;
  char type = 'F';
  std::size_t count = 1;
  ScalarType scalar = ScalarType::f32;
};

ScalarType to_scalar(char type, std::size_t size) {
  if (type == 'F' && size == 4) return ScalarType::f32;
  if (type == 'F' && size == 8) return ScalarType::f64;
  if (type == 'I' && size == 1) return ScalarType::i8;
  if (type == 'I' && size == 2) return ScalarType::i16;
  if (type == 'I' && size == 4) return ScalarType::i32;
  if (type == 'I' && size == 8) return ScalarType::i64;
  if (type == 'U' && size == 1) return ScalarType::u8;
  if (type == 'U' && size == 2) return ScalarType::u16;
  if (type == 'U' && size == 4) return ScalarType::u32;
  if (type == 'U' && size == 8) return ScalarType::u64;
  fail(std::string("unsupported field type ") + type + " of size " + std::to_string(size));
}

// LZF decompression, as used by PCD's binary_compressed (the format is public and tiny).
std::vector<char> lzf_decompress(const unsigned char* in, std::size_t in_size, std::size_t out_size) {
  std::vector<char> out(out_size);
  std::size_t ip = 0, op = 0;
  while (ip < in_size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {  // literal run of ctrl + 1 bytes
      const std::size_t len = ctrl + 1;
      if (ip + len > in_size || op + len > out_size) fail("corrupt compressed data");
      std::memcpy(out.data() + op, in + ip, len);
      ip += len;
      op += len;
    } else {  // back reference
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in_size) fail("corrupt compressed data");
        len += in[ip++];
      }
      len += 2;
      if (ip >= in_size) fail("corrupt compressed data");
      const std::size_t back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
      if (back > op || op + len > out_size) fail("corrupt compressed data");
      for (std::size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];
    }
  }
  if (op != out_size) fail("compressed data decompresses to the wrong size");
  return out;
}

}  // namespace

geometry::PointCloud parse_pcd(std::string_view bytes) {
  std::vector<Field> fields;
  std::size_t points = 0, width = 0, height = 1;
  bool have_points = false;
  std::string data;
  std::size_t pos = 0;
  int line_no = 0;
  std::vector<std::size_t> sizes, counts;
  std::vector<char> types;
  while (pos < bytes.size() && data.empty()) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) eol = bytes.size();
    std::string line(bytes.substr(pos, eol - pos));
    pos = std::min(eol + 1, bytes.size());
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    const auto where = " (header line " + std::to_string(line_no) + ")";
    std::string w;
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      while (words >> w) fields.push_back(Field{w});
    } else if (key == "SIZE") {
      while (words >> w) sizes.push_back(std::stoul(w));
    } else if (key == "TYPE") {
      while (words >> w) types.push_back(w.empty() ? '?' : w[0]);
    } else if (key == "COUNT") {
      while (words >> w) counts.push_back(std::stoul(w));
    } else if (key == "WIDTH") {
      words >> width;
    } else if (key == "HEIGHT") {
      words >> height;
    } else if (key == "POINTS") {
      words >> points;
      have_points = static_cast<bool>(words);
    } else if (key == "DATA") {
      words >> data;
      if (data.empty()) fail("DATA without a kind" + where);
    } else {
      fail("not a PCD header: unexpected '" + key + "'" + where);
    }
  }
  if (data.empty()) fail("not a PCD file (no DATA line)");
  if (fields.empty()) fail("no FIELDS");
  if (!have_points) points = width * height;
  if (sizes.size() != fields.size() || types.size() != fields.size()) fail("FIELDS, SIZE and TYPE differ in length");
  if (!counts.empty() && counts.size() != fields.size()) fail("FIELDS and COUNT differ in length");
  std::size_t stride = 0;
  int ix = -1, iy = -1, iz = -1;
  std::vector<std::size_t> offset(fields.size());
  for (std::size_t k = 0; k < fields.size(); ++k) {
    fields[k].size = sizes[k];
    fields[k].type = types[k];
    fields[k].count = counts.empty() ? 1 : counts[k];
    if (fields[k].count < 1 || fields[k].count > 65536) {
      fail("COUNT of field '" + fields[k].name + "' must be in [1, 65536], got " + std::to_string(fields[k].count));
    }
    fields[k].scalar = to_scalar(fields[k].type, fields[k].size);
    offset[k] = stride;
    stride += fields[k].size * fields[k].count;
    if (fields[k].name == "x") ix = static_cast<int>(k);
    if (fields[k].name == "y") iy = static_cast<int>(k);
    if (fields[k].name == "z") iz = static_cast<int>(k);
  }
  if (ix < 0 || iy < 0 || iz < 0) fail("no x, y and z fields");
  const std::size_t remaining = bytes.size() - std::min(pos, bytes.size());
  const std::size_t min_item = data == "ascii" ? 6 : std::max<std::size_t>(stride, 1);
  if (data != "binary_compressed" && points > remaining / min_item + 1) {
    fail("the header announces " + std::to_string(points) + " points, more than the file can hold");
  }

  geometry::PointCloud cloud;
  const int xyz[3] = {ix, iy, iz};
  if (data == "ascii") {
    const char* p = bytes.data() + pos;
    const char* end = bytes.data() + bytes.size();
    cloud.points.reserve(points);
    std::size_t total_values = 0;
    for (const auto& f : fields) total_values += f.count;
    std::vector<std::size_t> first_value(fields.size());
    for (std::size_t k = 1; k < fields.size(); ++k) first_value[k] = first_value[k - 1] + fields[k - 1].count;
    std::vector<double> values(total_values);
    for (std::size_t i = 0; i < points; ++i) {
      for (double& v : values) {
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) ++p;
        const auto r = std::from_chars(p, end, v);
        if (p >= end || r.ec != std::errc()) fail("malformed or missing value at point " + std::to_string(i));
        p = r.ptr;
      }
      cloud.points.emplace_back(values[first_value[static_cast<std::size_t>(ix)]],
                                values[first_value[static_cast<std::size_t>(iy)]],
                                values[first_value[static_cast<std::size_t>(iz)]]);
    }
  } else if (data == "binary") {
    if (remaining < points * stride) fail("the binary data is truncated");
    const char* base = bytes.data() + pos;
    cloud.points.reserve(points);
    for (std::size_t i = 0; i < points; ++i) {
      double v[3];
      for (int a = 0; a < 3; ++a) {
        const auto k = static_cast<std::size_t>(xyz[a]);
        v[a] = read_scalar(base + i * stride + offset[k], fields[k].scalar, false);
      }
      cloud.points.emplace_back(v[0], v[1], v[2]);
    }
  } else if (data == "binary_compressed") {
    if (remaining < 8) fail("the compressed data is truncated");
    std::uint32_t compressed = 0, raw = 0;
    std::memcpy(&compressed, bytes.data() + pos, 4);
    std::memcpy(&raw, bytes.data() + pos + 4, 4);
    // LZF expands at most ~132×; a larger claim is a corrupt or hostile header.
    if (compressed > remaining - 8 || raw != points * stride || static_cast<std::uint64_t>(raw) > 140ull * compressed + 64) {
      fail("the compressed block sizes do not match the header");
    }
    const std::vector<char> unpacked =
        lzf_decompress(reinterpret_cast<const unsigned char*>(bytes.data() + pos + 8), compressed, raw);
    // Compressed PCD stores each field as a column: all x, then all y, ...
    cloud.points.resize(points);
    std::size_t column = 0;
    for (std::size_t k = 0; k < fields.size(); ++k) {
      for (int a = 0; a < 3; ++a) {
        if (static_cast<std::size_t>(xyz[a]) != k) continue;
        for (std::size_t i = 0; i < points; ++i) {
          cloud.points[i][a] = read_scalar(unpacked.data() + column + i * fields[k].size * fields[k].count,
                                           fields[k].scalar, false);
        }
      }
      column += points * fields[k].size * fields[k].count;
    }
  } else {
    fail("unknown DATA kind '" + data + "'; expected ascii, binary or binary_compressed");
  }
  return cloud;
}

}  // namespace vbic::io::detail
