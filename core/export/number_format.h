#pragma once
// Numbers for text outputs: the shortest decimal that reads back to the same
// double (std::to_chars), so writing and reading a mesh loses nothing (at
// most 17 significant digits) and files stay small.
#include <charconv>
#include <cstdint>
#include <string>

namespace urbanvoro {

inline void append_number(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

inline void append_number(std::string& out, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

inline void append_number(std::string& out, std::uint64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

inline void append_number(std::string& out, int v) {
  append_number(out, std::int64_t{v});
}
inline void append_number(std::string& out, unsigned v) {
  append_number(out, std::uint64_t{v});
}
inline void append_number(std::string& out, long long v) {
  append_number(out, static_cast<std::int64_t>(v));
}
inline void append_number(std::string& out, unsigned long long v) {
  append_number(out, static_cast<std::uint64_t>(v));
}

inline std::string number_string(double v) {
  std::string s;
  append_number(s, v);
  return s;
}

}  // namespace urbanvoro
