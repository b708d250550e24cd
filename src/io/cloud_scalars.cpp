#include "cloud_readers.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>

namespace vbic::io::detail {
namespace {

template <class T>
double load(const char* p, bool big_endian) {
  char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));  // the host is little-endian (x86-64, arm64)
  T v;
  std::memcpy(&v, b, sizeof(T));
  return static_cast<double>(v);
}

}  // namespace

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; };
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && blank(line[i])) ++i;
    const std::size_t from = i;
    while (i < line.size() && !blank(line[i])) ++i;
    if (i > from) words.push_back(line.substr(from, i - from));
  }
  return words;
}

std::string printable(std::string_view text, std::size_t max) {
  std::string out(text.substr(0, max));
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  }
  return text.size() > max ? out + "..." : out;
}

std::optional<std::uint64_t> parse_count(std::string_view token) {
  if (token.empty() || !std::all_of(token.begin(), token.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  std::uint64_t value = 0;
  const auto r = std::from_chars(token.data(), token.data() + token.size(), value);
  if (r.ec != std::errc() || r.ptr != token.data() + token.size()) return std::nullopt;  // out of range
  return value;
}

std::size_t scalar_size(ScalarType type) {
  switch (type) {
    case ScalarType::i8: case ScalarType::u8: return 1;
    case ScalarType::i16: case ScalarType::u16: return 2;
    case ScalarType::i32: case ScalarType::u32: case ScalarType::f32: return 4;
    case ScalarType::i64: case ScalarType::u64: case ScalarType::f64: return 8;
  }
  return 0;
}

double read_scalar(const char* p, ScalarType type, bool big_endian) {
  switch (type) {
    case ScalarType::i8: return load<std::int8_t>(p, big_endian);
    case ScalarType::u8: return load<std::uint8_t>(p, big_endian);
    case ScalarType::i16: return load<std::int16_t>(p, big_endian);
    case ScalarType::u16: return load<std::uint16_t>(p, big_endian);
    case ScalarType::i32: return load<std::int32_t>(p, big_endian);
    case ScalarType::u32: return load<std::uint32_t>(p, big_endian);
    case ScalarType::i64: return load<std::int64_t>(p, big_endian);
    case ScalarType::u64: return load<std::uint64_t>(p, big_endian);
    case ScalarType::f32: return load<float>(p, big_endian);
    case ScalarType::f64: return load<double>(p, big_endian);
  }
  return 0;
}

}  // namespace vbic::io::detail
