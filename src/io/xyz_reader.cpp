// XYZ text: x y z per line (blanks or commas between), '#' comments, extra columns ignored.
#include "cloud_readers.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <stdexcept>
#include <string>

namespace vbic::io::detail {
namespace {

// Parses one number at `p`, skipping leading blanks and one separator comma.
bool parse_number(const char*& p, const char* end, double& v) {
  while (p < end && (*p == ' ' || *p == '\t' || *p == ',' || *p == '\r')) ++p;
  if (p >= end) return false;
  if (*p == '+') ++p;  // from_chars does not take a leading '+'
  const auto r = std::from_chars(p, end, v);
  if (r.ec != std::errc()) return false;
  p = r.ptr;
  return true;
}

}  // namespace

geometry::PointCloud parse_xyz(std::string_view text) {
  geometry::PointCloud cloud;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    ++line_no;
    const char* p = text.data() + pos;
    const char* end = text.data() + eol;
    pos = eol + 1;
    const char* q = p;
    while (q < end && std::isspace(static_cast<unsigned char>(*q))) ++q;
    if (q == end || *q == '#') continue;
    double x, y, z;
    if (!parse_number(p, end, x) || !parse_number(p, end, y) || !parse_number(p, end, z)) {
      throw std::runtime_error("line " + std::to_string(line_no) + ": expected three numbers 'x y z', got '" +
                     std::string(q, static_cast<std::size_t>(std::min<std::ptrdiff_t>(end - q, 60))) + "'");
    }
    cloud.points.emplace_back(x, y, z);
  }
  return cloud;
}

}  // namespace vbic::io::detail
