// Shared helpers of the mesh readers: a text cursor that knows its line (errors read "FILE:LINE: problem"),
// exact number parsing with std::from_chars, and a bounds-checked little/big-endian byte reader (errors
// read "FILE: byte OFFSET: problem"). Invariant: no helper ever reads outside [begin, end).
#pragma once
#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "engine/core/error.hpp"

namespace mm::io {

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
inline bool is_space(char c) { return is_blank(c) || c == '\n'; }

// Parses a double at [p, end): accepts a leading '+', "nan", "inf"; values beyond double range become
// +-inf or +-0 (parsed through long double). Returns the end of the number or nullptr.
inline const char* parse_double(const char* p, const char* end, double& out) {
  if (p < end && *p == '+' && p + 1 < end && p[1] != '-' && p[1] != '+') ++p;
  auto r = std::from_chars(p, end, out);
  if (r.ec == std::errc()) return r.ptr;
  if (r.ec != std::errc::result_out_of_range) return nullptr;
  long double wide = 0;
  auto w = std::from_chars(p, end, wide);
  if (w.ec != std::errc()) return nullptr;
  out = static_cast<double>(wide);
  return w.ptr;
}

// Parses a decimal integer (optional sign) at [p, end). Returns the end of the number or nullptr.
inline const char* parse_int(const char* p, const char* end, int64_t& out) {
  if (p < end && *p == '+' && p + 1 < end && p[1] != '-' && p[1] != '+') ++p;
  auto r = std::from_chars(p, end, out);
  return r.ec == std::errc() ? r.ptr : nullptr;
}

// A cursor over text that counts lines. Blanks are spaces, tabs and '\r' (so CRLF files read like LF).
struct Text {
  const char* p;
  const char* end;
  const std::string& name;
  int64_t line = 1;

  Text(std::string_view data, const std::string& file)
      : p(data.data()), end(data.data() + data.size()), name(file) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw ReadError(name + ":" + std::to_string(line) + ": " + what);
  }
  void skip_blanks() {
    while (p < end && is_blank(*p)) ++p;
  }
  // Skips blanks, newlines and '#' comments.
  void skip_space_and_comments() {
    while (p < end) {
      if (*p == '\n') {
        ++line;
        ++p;
      } else if (is_blank(*p)) {
        ++p;
      } else if (*p == '#') {
        next_line();
      } else {
        break;
      }
    }
  }
  bool at_eol() const { return p == end || *p == '\n'; }
  // Moves past the next '\n' (or to the end).
  void next_line() {
    if (p == end) return;
    const void* nl = std::memchr(p, '\n', static_cast<size_t>(end - p));
    if (!nl) {
      p = end;
      return;
    }
    p = static_cast<const char*>(nl) + 1;
    ++line;
  }
  // The token at p (up to whitespace), without moving; at most 40 characters, for messages.
  std::string token() const {
    const char* q = p;
    while (q < end && !is_space(*q) && q - p < 40) ++q;
    return std::string(p, q);
  }
  // Reads a whitespace-delimited word on the current line (empty at end of line).
  std::string_view word() {
    skip_blanks();
    const char* q = p;
    while (p < end && !is_space(*p)) ++p;
    return std::string_view(q, static_cast<size_t>(p - q));
  }
  bool ends_token(const char* q) const { return q == end || is_space(*q); }
  // Reads a number on the current line; `what` names it in the error message.
  double number(const char* what) {
    skip_blanks();
    if (at_eol()) fail(std::string("missing ") + what);
    double v;
    const char* q = parse_double(p, end, v);
    if (!q || !ends_token(q)) fail(std::string("non-numeric ") + what + " '" + token() + "'");
    p = q;
    return v;
  }
  int64_t integer(const char* what) {
    skip_blanks();
    if (at_eol()) fail(std::string("missing ") + what);
    int64_t v;
    const char* q = parse_int(p, end, v);
    if (!q || !ends_token(q)) fail(std::string("non-integer ") + what + " '" + token() + "'");
    p = q;
    return v;
  }
};

// Case-insensitive comparison with a lower-case keyword.
inline bool equals_lower(std::string_view s, std::string_view lower) {
  if (s.size() != lower.size()) return false;
  for (size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != lower[i]) return false;
  }
  return true;
}

// Loads a value of type T stored with the given byte order at p (no bounds check: callers check).
template <class T>
inline T load(const unsigned char* p, bool big_endian) {
  T v;
  if (big_endian == (std::endian::native == std::endian::big)) {
    std::memcpy(&v, p, sizeof(T));
  } else {
    unsigned char b[sizeof(T)];
    for (size_t i = 0; i < sizeof(T); ++i) b[i] = p[sizeof(T) - 1 - i];
    std::memcpy(&v, b, sizeof(T));
  }
  return v;
}

[[noreturn]] inline void fail_at_byte(const std::string& name, size_t offset, const std::string& what) {
  throw ReadError(name + ": byte " + std::to_string(offset) + ": " + what);
}

}  // namespace mm::io
