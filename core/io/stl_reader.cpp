// STL, ASCII (one patch per `solid NAME`, several solids per file) and binary
// (one patch named after the file). Binary files may begin with "solid" too,
// so the decision rests on the size formula 84 + 50·n and on the text.
#include <algorithm>
#include <cstring>
#include <string>

#include "core/io/read.h"
#include "core/io/text_scan.h"
#include "core/util/errors.h"

namespace urbanvoro {

using namespace io_detail;

namespace {

/// y-up tools: a rotation by +90° about x, (x, y, z) -> (x, -z, y), keeps
/// the handedness (determinant +1) and so the orientation of every facet.
inline Vec3 to_z_up(const Vec3& p, StlAxes axes) {
  return axes == StlAxes::y_up ? Vec3{p.x, -p.z, p.y} : p;
}

bool starts_with_solid(std::string_view bytes) {
  std::size_t i = 0;
  while (i < bytes.size() && (is_blank(bytes[i]) || bytes[i] == '\n')) ++i;
  return keyword(bytes.substr(i, 5), "solid") &&
         (i + 5 == bytes.size() || is_blank(bytes[i + 5]) || bytes[i + 5] == '\n');
}

/// An ASCII STL starts with "solid" and is text. A binary header may start
/// with "solid" too, but its triangle count and float bytes follow within 84
/// bytes and almost always contain NUL or control bytes.
bool looks_ascii(std::string_view bytes) {
  if (!starts_with_solid(bytes)) return false;
  const std::size_t probe = std::min<std::size_t>(bytes.size(), 1024);
  for (std::size_t i = 0; i < probe; ++i) {
    const unsigned char c = static_cast<unsigned char>(bytes[i]);
    if (c == 0 || (c < 32 && c != '\n' && c != '\r' && c != '\t' && c != '\f' && c != '\v'))
      return false;
  }
  return true;
}

TriangleSoup parse_binary(std::string_view bytes, const std::string& filename, StlAxes axes) {
  if (bytes.size() < 84)
    throw InputError(filename, 0,
                     "not an STL file: " + std::to_string(bytes.size()) +
                         " bytes is shorter than a binary STL header (84 bytes), and it is not "
                         "ASCII STL ('solid NAME' ... 'endsolid')",
                     bytes.size());
  std::uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 80, 4);  // little-endian on every platform we build for
  const std::uint64_t expected = 84ull + 50ull * n;
  if (expected != bytes.size())
    throw InputError(filename, 0,
                     "the binary STL header says " + std::to_string(n) +
                         " triangles, which needs " + std::to_string(expected) +
                         " bytes, but the file has " + std::to_string(bytes.size()) +
                         " bytes (truncated or not an STL file)",
                     80);
  if (n == 0) throw InputError(filename, 0, "binary STL with 0 triangles", 80);
  if (n > 0xFFFFFFF0u / 3)
    throw InputError(filename, 0, "binary STL with more than 1.4 billion triangles", 80);
  TriangleSoup soup;
  soup.source_files = {filename};
  const std::uint32_t patch = soup.patch_index(file_stem(filename));
  soup.points.reserve(3ull * n);
  soup.triangles.reserve(n);
  soup.triangle_patch.assign(n, patch);
  soup.triangle_source.reserve(n);
  for (std::uint32_t t = 0; t < n; ++t) {
    const std::uint64_t off = 84ull + 50ull * t;
    float f[9];
    std::memcpy(f, bytes.data() + off + 12, sizeof f);  // skip the normal
    const std::uint32_t first = static_cast<std::uint32_t>(soup.points.size());
    for (int k = 0; k < 3; ++k) {
      const Vec3 p{f[3 * k], f[3 * k + 1], f[3 * k + 2]};
      if (!is_finite(p))
        throw InputError(filename, 0,
                         "facet " + std::to_string(t) + " (record at byte " + std::to_string(off) +
                             ") has a NaN or infinite coordinate",
                         off);
      soup.points.push_back(to_z_up(p, axes));
    }
    soup.triangles.push_back({first, first + 1, first + 2});
    soup.triangle_source.push_back({0, 0, off});
  }
  return soup;
}

TriangleSoup parse_ascii(std::string_view text, const std::string& filename, StlAxes axes) {
  TriangleSoup soup;
  soup.source_files = {filename};
  soup.points.reserve(text.size() / 80);
  LineReader lines(text);
  std::string_view line;
  enum class State { outside, solid, facet, loop, end_facet } state = State::outside;
  std::uint32_t patch = 0;
  int corners = 0;
  std::uint64_t facet_line = 0;
  Vec3 v[3];
  auto fail = [&](const std::string& what) -> void {
    throw InputError(filename, lines.line_number(), what);
  };
  while (lines.next(line)) {
    std::string_view rest = line;
    std::string_view kw = next_token(rest);
    if (kw.empty()) continue;
    switch (state) {
      case State::outside: {
        if (!keyword(kw, "solid")) fail("expected 'solid NAME', found " + quote(kw));
        std::string_view name = trim(rest);
        patch = soup.patch_index(name.empty() ? file_stem(filename) : std::string(name));
        state = State::solid;
        break;
      }
      case State::solid:
        if (keyword(kw, "endsolid")) {
          state = State::outside;
        } else if (keyword(kw, "facet")) {
          facet_line = lines.line_number();
          state = State::facet;  // the normal is ignored: recomputed from the corners
        } else {
          fail("expected 'facet normal ...' or 'endsolid', found " + quote(kw));
        }
        break;
      case State::facet:
        if (!keyword(kw, "outer") || !keyword(next_token(rest), "loop"))
          fail("expected 'outer loop', found " + quote(kw));
        state = State::loop;
        corners = 0;
        break;
      case State::loop:
        if (keyword(kw, "vertex")) {
          if (corners == 3) fail("facet has more than 3 vertices; STL facets are triangles");
          double c[3];
          for (int k = 0; k < 3; ++k) {
            std::string_view tok = next_token(rest);
            if (tok.empty()) fail("vertex has " + std::to_string(k) + " coordinates, expected 3");
            NumberStatus st = parse_double(tok, c[k]);
            if (st == NumberStatus::out_of_range)
              fail("coordinate " + quote(tok) + " is out of range");
            if (st != NumberStatus::ok) fail("coordinate " + quote(tok) + " is not a number");
            if (!std::isfinite(c[k])) fail("coordinate " + quote(tok) + " is NaN or infinite");
          }
          v[corners++] = to_z_up({c[0], c[1], c[2]}, axes);
        } else if (keyword(kw, "endloop")) {
          if (corners != 3) fail("facet has " + std::to_string(corners) + " vertices, expected 3");
          const std::uint32_t first = static_cast<std::uint32_t>(soup.points.size());
          if (first >= 0xFFFFFFF0u) fail("more than 4 billion vertices");
          for (int k = 0; k < 3; ++k) soup.points.push_back(v[k]);
          soup.triangles.push_back({first, first + 1, first + 2});
          soup.triangle_patch.push_back(patch);
          soup.triangle_source.push_back(
              {0, static_cast<std::uint32_t>(std::min<std::uint64_t>(facet_line, 0xFFFFFFFFu)), 0});
          state = State::end_facet;
        } else {
          fail("expected 'vertex x y z' or 'endloop', found " + quote(kw));
        }
        break;
      case State::end_facet:
        if (!keyword(kw, "endfacet")) fail("expected 'endfacet', found " + quote(kw));
        state = State::solid;
        break;
    }
  }
  if (state != State::outside)
    throw InputError(filename, lines.line_number(),
                     "file ends inside a solid (missing 'endsolid'; truncated?)");
  if (soup.triangles.empty()) throw InputError(filename, 1, "ASCII STL without a single facet");
  return soup;
}

}  // namespace

TriangleSoup parse_stl(std::string_view bytes, const std::string& filename, StlAxes axes) {
  if (looks_ascii(skip_bom(bytes))) bytes = skip_bom(bytes);
  if (only_blank(bytes)) throw InputError(filename, 1, "empty file");
  bool binary = !looks_ascii(bytes);
  // An ASCII-looking file whose size fits the binary formula exactly and that
  // does not parse as text is binary ("solid" headers exist in the wild).
  TriangleSoup soup;
  if (!binary) {
    try {
      soup = parse_ascii(bytes, filename, axes);
    } catch (const InputError&) {
      std::uint32_t n = 0;
      if (bytes.size() >= 84) std::memcpy(&n, bytes.data() + 80, 4);
      if (bytes.size() < 84 || 84ull + 50ull * n != bytes.size()) throw;
      binary = true;
    }
  }
  if (binary) soup = parse_binary(bytes, filename, axes);
  merge_vertices(soup, 0.0);
  return soup;
}

}  // namespace urbanvoro
