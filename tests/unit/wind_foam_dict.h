#pragma once
// Reads an OpenFOAM dictionary file back into flat "a/b/c" -> "value" pairs,
// independently of the writer, so tests check what OpenFOAM would read.
// Enough of the syntax for the wind case: comments, nested dictionaries,
// quoted keys, parenthesised lists (kept as one normalised value), and
// directives (#include...) skipped.
#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace urbanvoro::windtest {

using FoamDict = std::map<std::string, std::string>;

inline std::vector<std::string> foam_tokens(const std::string& s) {
  std::vector<std::string> t;
  std::size_t i = 0;
  while (i < s.size()) {
    const char c = s[i];
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (s.compare(i, 2, "//") == 0) {
      i = s.find('\n', i);
      if (i == std::string::npos) break;
    } else if (s.compare(i, 2, "/*") == 0) {
      i = s.find("*/", i);
      if (i == std::string::npos) throw std::runtime_error("unterminated comment");
      i += 2;
    } else if (c == '#') {  // directive: skip to end of line
      i = s.find('\n', i);
      if (i == std::string::npos) break;
    } else if (c == '{' || c == '}' || c == ';') {
      t.emplace_back(1, c);
      ++i;
    } else if (c == '"') {
      const std::size_t e = s.find('"', i + 1);
      if (e == std::string::npos) throw std::runtime_error("unterminated string");
      t.push_back(s.substr(i + 1, e - i - 1));
      i = e + 1;
    } else if (c == '(' || c == '[') {
      const char open = c, close = c == '(' ? ')' : ']';
      int depth = 0;
      std::string v;
      bool space = false;
      for (; i < s.size(); ++i) {
        const char d = s[i];
        if (d == open) ++depth;
        if (d == close) --depth;
        if (std::isspace(static_cast<unsigned char>(d))) {
          space = true;
          continue;
        }
        if (space && !v.empty() && v.back() != open && d != close) v += ' ';
        space = false;
        v += d;
        if (depth == 0) break;
      }
      if (depth != 0) throw std::runtime_error("unbalanced parentheses");
      t.push_back(v);
      ++i;
    } else {
      std::size_t e = i;
      int depth = 0;
      while (e < s.size()) {
        const char d = s[e];
        if (d == '(') ++depth;
        if (d == ')') {
          if (depth == 0) break;
          --depth;
        }
        if (depth == 0 && (std::isspace(static_cast<unsigned char>(d)) || d == ';' || d == '{' ||
                           d == '}' || d == '"'))
          break;
        ++e;
      }
      t.push_back(s.substr(i, e - i));
      i = e;
    }
  }
  return t;
}

inline void foam_parse(const std::vector<std::string>& t, std::size_t& i, const std::string& prefix,
                       FoamDict& out) {
  while (i < t.size() && t[i] != "}") {
    const std::string key = t[i++];
    if (i < t.size() && t[i] == "{") {
      ++i;
      foam_parse(t, i, prefix + key + "/", out);
      if (i >= t.size() || t[i] != "}") throw std::runtime_error("missing } after " + key);
      ++i;
      continue;
    }
    std::string value;
    while (i < t.size() && t[i] != ";") {
      if (t[i] == "{" || t[i] == "}") throw std::runtime_error("missing ; after " + key);
      value += (value.empty() ? "" : " ") + t[i++];
    }
    if (i >= t.size()) throw std::runtime_error("missing ; after " + key);
    ++i;
    out[prefix + key] = value;
  }
}

inline FoamDict read_foam_dict(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  const auto tokens = foam_tokens(ss.str());
  FoamDict d;
  std::size_t i = 0;
  foam_parse(tokens, i, "", d);
  if (i != tokens.size()) throw std::runtime_error(path + ": unmatched }");
  return d;
}

/// Names of the sub-dictionaries directly under `prefix` ("boundaryField/").
inline std::vector<std::string> foam_children(const FoamDict& d, const std::string& prefix) {
  std::vector<std::string> names;
  for (const auto& [key, value] : d) {
    if (key.rfind(prefix, 0) != 0) continue;
    const std::string rest = key.substr(prefix.size());
    const auto slash = rest.find('/');
    if (slash == std::string::npos) continue;
    const std::string name = rest.substr(0, slash);
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  return names;
}

}  // namespace urbanvoro::windtest
