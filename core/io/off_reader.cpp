// Object File Format (single patch named after the file), so that CGAL's
// test meshes can be used (issue 2). Counts may follow the header on its
// line; vertices and faces are one per line; colours after them are ignored.
#include <algorithm>
#include <string>

#include "core/io/polygon.h"
#include "core/io/read.h"
#include "core/io/text_scan.h"
#include "core/util/errors.h"

namespace urbanvoro {

using namespace io_detail;

namespace {

/// Next line with content, comments ('#' to the end) removed.
bool next_content_line(LineReader& lines, std::string_view& content) {
  std::string_view line;
  while (lines.next(line)) {
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    line = trim(line);
    if (!line.empty()) {
      content = line;
      return true;
    }
  }
  return false;
}

std::int64_t read_count(std::string_view tok, const std::string& file, std::uint64_t ln,
                        const char* what) {
  std::int64_t v = 0;
  if (tok.empty())
    throw InputError(file, ln, std::string("missing ") + what + " count after the OFF header");
  if (parse_int(tok, v) != NumberStatus::ok || v < 0)
    throw InputError(file, ln,
                     std::string(what) + " count " + quote(tok) + " is not a non-negative integer");
  if (v > 0xFFFFFFF0ll) throw InputError(file, ln, std::string(what) + " count is too large");
  return v;
}

}  // namespace

TriangleSoup parse_off(std::string_view text, const std::string& filename) {
  if (only_blank(text)) throw InputError(filename, 1, "empty file");
  text = skip_bom(text);
  TriangleSoup soup;
  soup.source_files = {filename};
  LineReader lines(text);
  std::string_view line;
  if (!next_content_line(lines, line)) throw InputError(filename, 1, "empty file (only comments)");

  std::string_view rest = line;
  const std::string_view header = next_token(rest);
  // OFF, or with per-vertex extras: COFF, NOFF, CNOFF, STOFF, STCNOFF ...
  const bool is_off = header.size() >= 3 && header.substr(header.size() - 3) == "OFF" &&
                      header.find_first_not_of("STCN") == header.size() - 3;
  if (!is_off)
    throw InputError(filename, lines.line_number(),
                     "not an OFF file: expected the header 'OFF', found " + quote(header));
  if (header.find("4") != std::string_view::npos || trim(rest).substr(0, 6) == "BINARY")
    throw InputError(filename, lines.line_number(), "binary OFF is not supported; write ASCII OFF");
  if (trim(rest).empty()) {
    if (!next_content_line(lines, line))
      throw InputError(filename, lines.line_number(), "file ends before the vertex/face counts");
    rest = line;
  }
  const std::uint64_t count_line = lines.line_number();
  const std::int64_t nv = read_count(next_token(rest), filename, count_line, "vertex");
  const std::int64_t nf = read_count(next_token(rest), filename, count_line, "face");
  if (nf == 0) throw InputError(filename, count_line, "no faces (the face count is 0)");

  // Counts come from the file: never reserve more than the text could hold.
  soup.points.reserve(static_cast<std::size_t>(std::min<std::int64_t>(nv, text.size() / 6)));
  for (std::int64_t i = 0; i < nv; ++i) {
    if (!next_content_line(lines, line))
      throw InputError(filename, lines.line_number(),
                       "file ends after " + std::to_string(i) + " of " + std::to_string(nv) +
                           " vertices (truncated?)");
    const std::uint64_t ln = lines.line_number();
    rest = line;
    double c[3];
    for (int k = 0; k < 3; ++k) {
      std::string_view tok = next_token(rest);
      if (tok.empty())
        throw InputError(filename, ln,
                         "vertex " + std::to_string(i) + " has " + std::to_string(k) +
                             " coordinates, expected 3");
      NumberStatus st = parse_double(tok, c[k]);
      if (st == NumberStatus::out_of_range)
        throw InputError(filename, ln, "coordinate " + quote(tok) + " is out of range");
      if (st != NumberStatus::ok)
        throw InputError(filename, ln, "coordinate " + quote(tok) + " is not a number");
      if (!std::isfinite(c[k]))
        throw InputError(filename, ln, "coordinate " + quote(tok) + " is NaN or infinite");
    }
    soup.points.push_back({c[0], c[1], c[2]});
  }

  const std::uint32_t patch = soup.patch_index(file_stem(filename));
  std::vector<std::uint32_t> idx;
  for (std::int64_t i = 0; i < nf; ++i) {
    if (!next_content_line(lines, line))
      throw InputError(filename, lines.line_number(),
                       "file ends after " + std::to_string(i) + " of " + std::to_string(nf) +
                           " faces (truncated?)");
    const std::uint64_t ln = lines.line_number();
    rest = line;
    std::string_view tok = next_token(rest);
    std::int64_t n = 0;
    if (parse_int(tok, n) != NumberStatus::ok || n < 0)
      throw InputError(filename, ln, "face corner count " + quote(tok) + " is not an integer");
    if (n < 3)
      throw InputError(filename, ln,
                       "face has " + std::to_string(n) + " vertices, needs at least 3");
    if (static_cast<std::uint64_t>(n) > line.size())
      throw InputError(
          filename, ln,
          "face announces " + std::to_string(n) + " vertices but the line is too short");
    idx.clear();
    for (std::int64_t k = 0; k < n; ++k) {
      tok = next_token(rest);
      std::int64_t v = 0;
      if (tok.empty())
        throw InputError(
            filename, ln,
            "face has " + std::to_string(k) + " of its " + std::to_string(n) + " vertex indices");
      if (parse_int(tok, v) != NumberStatus::ok)
        throw InputError(filename, ln, "vertex index " + quote(tok) + " is not an integer");
      if (v < 0 || v >= nv)
        throw InputError(filename, ln,
                         "vertex index " + std::to_string(v) + " is out of range: " +
                             std::to_string(nv) + " vertices, numbered from 0");
      idx.push_back(static_cast<std::uint32_t>(v));
    }
    const std::size_t before = soup.triangles.size();
    std::string why =
        triangulate_convex_polygon(soup.points, idx.data(), idx.size(), soup.triangles);
    if (!why.empty()) throw InputError(filename, ln, why);
    const SourceLocation loc{
        0, static_cast<std::uint32_t>(std::min<std::uint64_t>(ln, 0xFFFFFFFFu)), 0};
    for (std::size_t t = before; t < soup.triangles.size(); ++t) {
      soup.triangle_patch.push_back(patch);
      soup.triangle_source.push_back(loc);
    }
  }
  merge_vertices(soup, 0.0);
  return soup;
}

}  // namespace urbanvoro
