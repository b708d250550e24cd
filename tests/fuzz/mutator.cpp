// Mutations of seed files for the parser fuzzer (see mutator.hpp).
#include "mutator.hpp"

#include <array>
#include <cstring>
#include <utility>
#include <vector>

namespace vbic::fuzz {
namespace {

// Values that broke or could break a parser: overflow, underflow, sign, NaN, counts past 32 bits,
// forms `>>` stops inside of ("1e3", "1,2"), and text where a number belongs.
constexpr std::array<const char*, 24> kNumbers = {
    "1e308", "-1e308", "1.7976931348623157e308", "1e-320", "-1", "0", "-0", "nan", "inf", "-inf",
    "1e3", "1,2", "4294967295", "4294967296", "18446744073709551616", "99999999999999999999",
    "2147483647", "-2147483648", "0x10", "1e9", "1e-9", "abc", "", "1e400"};

// Bytes that mean something to one of the formats (line structure, YAML, CSV, PLY/PCD words).
constexpr std::array<char, 16> kBytes = {'\n', '\r', ' ', '\t', '-', '.', 'e', '0', '9', '#', ':', '[', '{', ',', '\0', '\'' };

// Little-endian binary values that are no sane coordinate or count.
constexpr std::array<std::uint32_t, 8> kWords = {0xFFFFFFFFu, 0x7F800000u /* +inf */, 0x7FC00000u /* NaN */,
                                                0x7F7FFFFFu /* FLT_MAX */, 0x80000000u, 0x00000001u, 0x0000FFFFu, 0u};

bool number_char(char c) { return (c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '-' || c == '+'; }

// [begin, end) of every number-like token ("12", "-0.5", "1e-3").
std::vector<std::pair<std::size_t, std::size_t>> number_tokens(const std::string& s) {
  std::vector<std::pair<std::size_t, std::size_t>> tokens;
  for (std::size_t i = 0; i < s.size();) {
    if (s[i] >= '0' && s[i] <= '9') {
      std::size_t b = i;
      if (b > 0 && s[b - 1] == '-') --b;
      std::size_t e = i;
      while (e < s.size() && number_char(s[e])) ++e;
      tokens.emplace_back(b, e);
      i = e;
    } else {
      ++i;
    }
  }
  return tokens;
}

// [begin, end) of every line, its '\n' included.
std::vector<std::pair<std::size_t, std::size_t>> lines(const std::string& s) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::size_t b = 0;
  while (b < s.size()) {
    std::size_t e = s.find('\n', b);
    e = e == std::string::npos ? s.size() : e + 1;
    out.emplace_back(b, e);
    b = e;
  }
  return out;
}

}  // namespace

Mutator::Mutator(std::uint64_t seed, std::uint64_t index) : rng_(seed * 0x9E3779B97F4A7C15ull ^ (index + 1)) {
  rng_.discard(4);
}

std::size_t Mutator::pick(std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_); }

std::string Mutator::mutate(std::string& bytes) {
  std::string names;
  const std::size_t count = 1 + (pick(4) == 0 ? pick(4) : pick(2));
  for (std::size_t k = 0; k < count; ++k) {
    if (!names.empty()) names += ',';
    names += mutate_once(bytes);
  }
  return names;
}

std::string Mutator::mutate_once(std::string& s) {
  const std::size_t n = s.size();
  switch (pick(12)) {
    case 0:
      if (n == 0) break;
      s[pick(n)] ^= static_cast<char>(1u << pick(8));
      return "bitflip";
    case 1:
      s.insert(s.begin() + static_cast<std::ptrdiff_t>(pick(n + 1)), pick(2) ? kBytes[pick(kBytes.size())] : static_cast<char>(pick(256)));
      return "insert";
    case 2: {
      if (n == 0) break;
      const std::size_t at = pick(n);
      s.erase(at, 1 + (pick(3) == 0 ? pick(32) : 0));
      return "delete";
    }
    case 3:
    case 4:
    case 5: {  // the most productive: counts and coordinates are where parsers trust the file
      const auto tokens = number_tokens(s);
      if (tokens.empty()) break;
      const auto [b, e] = tokens[pick(tokens.size())];
      s.replace(b, e - b, kNumbers[pick(kNumbers.size())]);
      return "number";
    }
    case 6:
      s.resize(pick(n + 1));
      return "truncate";
    case 7: {
      const auto ls = lines(s);
      if (ls.empty()) break;
      const auto [b, e] = ls[pick(ls.size())];
      const std::string line = s.substr(b, e - b);
      s.insert(pick(2) ? e : ls[pick(ls.size())].first, line);
      return "duplicate-line";
    }
    case 8: {
      const auto ls = lines(s);
      if (ls.empty()) break;
      const auto [b, e] = ls[pick(ls.size())];
      s.erase(b, e - b);
      return "delete-line";
    }
    case 9: {
      const auto ls = lines(s);
      if (ls.size() < 2) break;
      std::size_t i = pick(ls.size()), j = pick(ls.size());
      if (i > j) std::swap(i, j);
      if (i == j) break;
      const std::string a = s.substr(ls[i].first, ls[i].second - ls[i].first);
      const std::string b = s.substr(ls[j].first, ls[j].second - ls[j].first);
      s.replace(ls[j].first, b.size(), a);
      s.replace(ls[i].first, a.size(), b);
      return "swap-lines";
    }
    case 10: {  // a run of one character: deep nesting, long tokens, many separators
      const char c = kBytes[pick(kBytes.size())];
      const std::size_t len = pick(4) == 0 ? 1 + pick(2000) : 1 + pick(16);
      s.insert(pick(n + 1), std::string(len, c));
      return "run";
    }
    case 11: {
      if (n < 4) break;
      const std::uint32_t w = kWords[pick(kWords.size())];
      std::memcpy(s.data() + pick(n - 3), &w, 4);
      return "word";
    }
    default:
      break;
  }
  // Nothing applied (an empty file, no numbers or lines): flip a byte or add one instead.
  if (n > 0) {
    s[pick(n)] ^= static_cast<char>(1u << pick(8));
    return "bitflip";
  }
  s.push_back(kBytes[pick(kBytes.size())]);
  return "insert";
}

}  // namespace vbic::fuzz
