#pragma once
// Internal to core/io: a line/token scanner over text in memory. The readers
// walk the buffer once with string_views and std::from_chars; no iostreams,
// no per-token allocation (a 400k-triangle City4CFD OBJ is ~20 MB of text).
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <system_error>

namespace urbanvoro::io_detail {

inline bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

/// Splits text into lines ('\n'; a trailing '\r' is blank), counting from 1.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const char* begin = text_.data() + pos_;
    const void* nl = std::memchr(begin, '\n', text_.size() - pos_);
    const std::size_t len =
        nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - begin) : text_.size() - pos_;
    line = std::string_view(begin, len);
    pos_ += len + 1;
    ++line_;
    return true;
  }
  /// 1-based number of the line last returned by next().
  std::uint64_t line_number() const { return line_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::uint64_t line_ = 0;
};

/// Next blank-separated token of `rest` (consumed); empty at the end.
inline std::string_view next_token(std::string_view& rest) {
  std::size_t i = 0;
  while (i < rest.size() && is_blank(rest[i])) ++i;
  std::size_t j = i;
  while (j < rest.size() && !is_blank(rest[j])) ++j;
  std::string_view tok = rest.substr(i, j - i);
  rest.remove_prefix(j);
  return tok;
}

/// Case-insensitive keyword match (some STL writers use "SOLID", "FACET").
inline bool keyword(std::string_view tok, std::string_view kw) {
  if (tok.size() != kw.size()) return false;
  for (std::size_t i = 0; i < tok.size(); ++i) {
    char c = tok[i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != kw[i]) return false;
  }
  return true;
}

/// Text without a leading UTF-8 byte-order mark (Windows editors add one).
inline std::string_view skip_bom(std::string_view s) {
  if (s.size() >= 3 && s.substr(0, 3) == "\xEF\xBB\xBF") s.remove_prefix(3);
  return s;
}

/// A name up to a '#' comment, without surrounding blanks.
inline std::string_view name_before_comment(std::string_view s) {
  const std::size_t hash = s.find('#');
  if (hash != std::string_view::npos) s = s.substr(0, hash);
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

inline bool only_blank(std::string_view s) {
  for (char c : s)
    if (!is_blank(c) && c != '\n') return false;
  return true;
}

enum class NumberStatus { ok, not_a_number, out_of_range };

/// The whole token as a double (a leading '+' is allowed). NaN and infinity
/// parse (from_chars accepts "nan", "inf"); callers reject them with a
/// message of their own.
inline NumberStatus parse_double(std::string_view tok, double& out) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  if (tok.empty() || tok.front() == '+') return NumberStatus::not_a_number;
  const char* end = tok.data() + tok.size();
  auto [ptr, ec] = std::from_chars(tok.data(), end, out, std::chars_format::general);
  if (ptr != end) return NumberStatus::not_a_number;
  if (ec == std::errc::result_out_of_range) {
    // from_chars reports underflow as out of range too: such a coordinate is
    // zero for every purpose here; overflow is an error.
    std::size_t e = tok.find_first_of("eE");
    if (e != std::string_view::npos && e + 1 < tok.size() && tok[e + 1] == '-') {
      out = 0.0;
      return NumberStatus::ok;
    }
    return NumberStatus::out_of_range;
  }
  if (ec != std::errc()) return NumberStatus::not_a_number;
  return NumberStatus::ok;
}

/// The whole token as a signed 64-bit integer (a leading '+' is allowed).
inline NumberStatus parse_int(std::string_view tok, std::int64_t& out) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  if (tok.empty() || tok.front() == '+') return NumberStatus::not_a_number;
  const char* end = tok.data() + tok.size();
  auto [ptr, ec] = std::from_chars(tok.data(), end, out);
  if (ptr != end) return NumberStatus::not_a_number;
  if (ec == std::errc::result_out_of_range) return NumberStatus::out_of_range;
  if (ec != std::errc()) return NumberStatus::not_a_number;
  return NumberStatus::ok;
}

/// A token as it may appear in a message: at most 32 characters, control
/// and non-ASCII bytes escaped (the input may be binary garbage).
inline std::string quote(std::string_view tok) {
  std::string s = "'";
  std::size_t n = 0;
  for (unsigned char c : tok) {
    if (++n > 32) {
      s += "...";
      break;
    }
    if (c >= 32 && c < 127) {
      s += static_cast<char>(c);
    } else {
      static const char* hex = "0123456789abcdef";
      s += "\\x";
      s += hex[c >> 4];
      s += hex[c & 15];
    }
  }
  return s + "'";
}

/// File name without folders and without the format extension(s):
/// "a/b/ground.stl" and "ground.stl.gz" both give "ground".
std::string file_stem(const std::string& filename);

}  // namespace urbanvoro::io_detail
