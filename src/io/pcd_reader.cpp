// PCD v0.7 (ascii, binary, binary_compressed): the x, y, z fields.
#include "cloud_readers.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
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
  std::uint64_t points = 0, width = 0, height = 1;
  bool have_points = false;
  std::string data;
  std::size_t pos = 0;
  int line_no = 0;
  std::vector<std::size_t> sizes, counts;
  std::vector<char> types;
  while (pos < bytes.size() && data.empty()) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) eol = bytes.size();
    const std::string_view line = bytes.substr(pos, eol - pos);
    pos = std::min(eol + 1, bytes.size());
    ++line_no;
    const std::vector<std::string_view> words = split_words(line);
    if (words.empty() || words[0][0] == '#') continue;
    const std::string key = printable(words[0], 40);
    const auto where = " (header line " + std::to_string(line_no) + ")";
    // Every number of the header is a whole token of digits ('1e308' is not 1, nor 'abc' 0).
    const auto count = [&](std::string_view w) {
      const std::optional<std::uint64_t> v = parse_count(w);
      if (!v) {
        fail(key + " value '" + printable(w, 40) + "' is not a whole number" + where +
             "; expected decimal digits");
      }
      return *v;
    };
    const auto single = [&]() {
      if (words.size() != 2) fail(key + " takes one whole number" + where + ", got " + std::to_string(words.size() - 1) + " values");
      return count(words[1]);
    };
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      for (std::size_t k = 1; k < words.size(); ++k) fields.push_back(Field{std::string(words[k])});
    } else if (key == "SIZE") {
      for (std::size_t k = 1; k < words.size(); ++k) {
        const std::uint64_t size = count(words[k]);
        if (size != 1 && size != 2 && size != 4 && size != 8) {
          fail("SIZE " + std::to_string(size) + where + ": expected 1, 2, 4 or 8 bytes");
        }
        sizes.push_back(static_cast<std::size_t>(size));
      }
    } else if (key == "TYPE") {
      for (std::size_t k = 1; k < words.size(); ++k) {
        if (words[k].size() != 1 || std::string_view("FIU").find(words[k][0]) == std::string_view::npos) {
          fail("TYPE '" + printable(words[k], 40) + "'" + where + ": expected F, I or U");
        }
        types.push_back(words[k][0]);
      }
    } else if (key == "COUNT") {
      for (std::size_t k = 1; k < words.size(); ++k) {
        const std::uint64_t c = count(words[k]);
        if (c < 1 || c > 65536) fail("COUNT " + std::string(words[k]) + where + ": expected a whole number in [1, 65536]");
        counts.push_back(static_cast<std::size_t>(c));
      }
    } else if (key == "WIDTH") {
      width = single();
    } else if (key == "HEIGHT") {
      height = single();
    } else if (key == "POINTS") {
      points = single();
      have_points = true;
    } else if (key == "DATA") {
      if (words.size() != 2) {
        fail(std::string(words.size() < 2 ? "DATA without a kind" : "DATA with more than one kind") + where +
             "; expected one of ascii, binary or binary_compressed");
      }
      data = std::string(words[1]);
    } else {
      fail("not a PCD header: unexpected '" + key + "'" + where);
    }
  }
  if (data.empty()) fail("not a PCD file (no DATA line)");
  if (fields.empty()) fail("no FIELDS");
  if (!have_points) {
    if (height != 0 && width > std::numeric_limits<std::uint64_t>::max() / height) {
      fail("WIDTH " + std::to_string(width) + " times HEIGHT " + std::to_string(height) + " overflows");
    }
    points = width * height;
  }
  if (sizes.size() != fields.size() || types.size() != fields.size()) fail("FIELDS, SIZE and TYPE differ in length");
  if (!counts.empty() && counts.size() != fields.size()) fail("FIELDS and COUNT differ in length");
  std::size_t stride = 0;
  int ix = -1, iy = -1, iz = -1;
  std::vector<std::size_t> offset(fields.size());
  for (std::size_t k = 0; k < fields.size(); ++k) {
    fields[k].size = sizes[k];
    fields[k].type = types[k];
    fields[k].count = counts.empty() ? 1 : counts[k];
    fields[k].scalar = to_scalar(fields[k].type, fields[k].size);
    offset[k] = stride;
    stride += fields[k].size * fields[k].count;  // at most 8 × 65536 per field: no overflow
    if (fields[k].name == "x") ix = static_cast<int>(k);
    if (fields[k].name == "y") iy = static_cast<int>(k);
    if (fields[k].name == "z") iz = static_cast<int>(k);
  }
  if (ix < 0 || iy < 0 || iz < 0) fail("no x, y and z fields");
  // Points × bytes per point against what the file holds, before anything is allocated (by
  // division: the product of a hostile count may overflow). ASCII needs a digit and a blank per
  // value; compressed data is checked against its own block sizes below.
  const std::size_t remaining = bytes.size() - std::min(pos, bytes.size());
  std::size_t total_values = 0;
  for (const auto& f : fields) total_values += f.count;
  const std::size_t min_item = data == "ascii" ? 2 * total_values : std::max<std::size_t>(stride, 1);
  if (data != "binary_compressed" && points > remaining / min_item + 1) {
    fail("the header announces " + std::to_string(points) + " points, more than the file can hold (" +
         std::to_string(remaining) + " bytes of data, at least " + std::to_string(min_item) + " needed per point)");
  }
  if (data == "binary_compressed" && points > std::numeric_limits<std::uint32_t>::max() / std::max<std::size_t>(stride, 1)) {
    fail("the header announces " + std::to_string(points) + " points, more than a compressed block can hold");
  }

  geometry::PointCloud cloud;
  const int xyz[3] = {ix, iy, iz};
  if (data == "ascii") {
    const char* p = bytes.data() + pos;
    const char* end = bytes.data() + bytes.size();
    cloud.points.reserve(points);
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
