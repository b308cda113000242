// Wavefront OBJ as City4CFD writes it (issue 2): `v x y z`, `f i j k` (also
// `i/t/n`, `i//n`, `i/t`, negative = relative indices), one patch per `g`
// group, falling back to `o`, then `usemtl`, when the file has no groups.
#include <algorithm>
#include <string>
#include <unordered_map>

#include "core/io/polygon.h"
#include "core/io/read.h"
#include "core/io/text_scan.h"
#include "core/util/errors.h"

namespace urbanvoro {

using namespace io_detail;

namespace {

// Statements that carry nothing for a triangulated surface.
bool ignored_statement(std::string_view kw) {
  static const char* const kIgnored[] = {
      "vt",     "vn",         "vp",        "l",      "p",        "s",        "mtllib",
      "usemap", "maplib",     "lod",       "bevel",  "c_interp", "d_interp", "ctech",
      "stech",  "shadow_obj", "trace_obj", "cstype", "deg",      "bmat",     "step",
      "curv",   "curv2",      "surf",      "parm",   "trim",     "hole",     "scrv",
      "sp",     "end",        "con",       "mg",     "call",     "csh"};
  for (const char* k : kIgnored)
    if (kw == k) return true;
  return false;
}

/// Names seen by one grouping statement (g, o or usemtl); 0 = none yet.
struct NameTable {
  std::vector<std::string> names{""};
  std::unordered_map<std::string, std::uint32_t> index;
  std::uint32_t current = 0;
  bool used = false;  // a statement of this kind appeared
  void set(std::string_view name) {
    used = true;
    std::string s(name.empty() ? std::string_view("default") : name);
    auto [it, fresh] = index.emplace(s, static_cast<std::uint32_t>(names.size()));
    if (fresh) names.push_back(s);
    current = it->second;
  }
};

struct PendingFace {
  std::uint64_t first;  // into corners
  std::uint32_t count;
  std::uint64_t line;
  std::uint32_t group[3];  // g, o, usemtl name ids at that line
};

}  // namespace

TriangleSoup parse_obj(std::string_view text, const std::string& filename) {
  if (only_blank(text)) throw InputError(filename, 1, "empty file (no vertices, no faces)");
  text = skip_bom(text);
  TriangleSoup soup;
  soup.source_files = {filename};
  soup.points.reserve(text.size() / 64);

  NameTable tables[3];  // g, o, usemtl
  std::vector<PendingFace> faces;
  faces.reserve(text.size() / 64);
  std::vector<std::uint32_t> corners;
  corners.reserve(text.size() / 20);
  bool seen_statement = false;

  LineReader lines(text);
  std::string_view line;
  while (lines.next(line)) {
    const std::uint64_t ln = lines.line_number();
    std::string_view rest = line;
    std::string_view kw = next_token(rest);
    if (kw.empty() || kw.front() == '#') continue;

    if (kw == "v") {
      double c[3];
      for (int k = 0; k < 3; ++k) {
        std::string_view tok = next_token(rest);
        if (tok.empty())
          throw InputError(filename, ln,
                           "vertex has " + std::to_string(k) + " coordinates, expected 3 (x y z)");
        NumberStatus st = parse_double(tok, c[k]);
        if (st == NumberStatus::out_of_range)
          throw InputError(filename, ln, "coordinate " + quote(tok) + " is out of range");
        if (st != NumberStatus::ok)
          throw InputError(filename, ln, "coordinate " + quote(tok) + " is not a number");
        if (!std::isfinite(c[k]))
          throw InputError(filename, ln, "coordinate " + quote(tok) + " is NaN or infinite");
      }
      // Optional w or r g b: must still be numbers, otherwise the line is garbage.
      for (std::string_view tok = next_token(rest); !tok.empty(); tok = next_token(rest)) {
        double extra;
        if (tok.front() == '#') break;
        if (parse_double(tok, extra) == NumberStatus::not_a_number)
          throw InputError(filename, ln,
                           "unexpected " + quote(tok) + " after the vertex coordinates");
      }
      if (soup.points.size() >= 0xFFFFFFF0u)
        throw InputError(filename, ln, "more than 4 billion vertices");
      soup.points.push_back({c[0], c[1], c[2]});
      seen_statement = true;
    } else if (kw == "f" || kw == "fo") {
      PendingFace f{
          corners.size(), 0, ln, {tables[0].current, tables[1].current, tables[2].current}};
      const std::int64_t defined = static_cast<std::int64_t>(soup.points.size());
      for (std::string_view tok = next_token(rest); !tok.empty(); tok = next_token(rest)) {
        if (tok.front() == '#') break;
        const std::string_view vpart = tok.substr(0, tok.find('/'));
        std::int64_t idx = 0;
        NumberStatus st = parse_int(vpart, idx);
        if (st != NumberStatus::ok)
          throw InputError(filename, ln,
                           "face corner " + quote(tok) + " is not a vertex index (expected i, " +
                               "i/t, i//n or i/t/n)");
        if (idx == 0) throw InputError(filename, ln, "face index 0: OBJ vertex indices start at 1");
        if (idx < 0) {
          // Relative: -1 is the last vertex defined above this line.
          if (-idx > defined)
            throw InputError(filename, ln,
                             "relative face index " + std::to_string(idx) + " is out of range: " +
                                 std::to_string(defined) + " vertices are defined above this line");
          idx = defined + idx;
        } else {
          idx -= 1;
          // Forward references are checked once all vertices are known.
          if (idx >= 0xFFFFFFF0ll)
            throw InputError(filename, ln,
                             "face index " + std::to_string(idx + 1) + " is out of range");
        }
        corners.push_back(static_cast<std::uint32_t>(idx));
        ++f.count;
      }
      if (f.count < 3)
        throw InputError(filename, ln,
                         "face has " + std::to_string(f.count) + " vertices, needs at least 3");
      faces.push_back(f);
      seen_statement = true;
    } else if (kw == "g") {
      tables[0].set(name_before_comment(rest));
      seen_statement = true;
    } else if (kw == "o") {
      tables[1].set(name_before_comment(rest));
      seen_statement = true;
    } else if (kw == "usemtl") {
      tables[2].set(name_before_comment(rest));
      seen_statement = true;
    } else if (ignored_statement(kw)) {
      seen_statement = true;
    } else if (!seen_statement) {
      throw InputError(filename, ln,
                       "not an OBJ mesh file: line starts with " + quote(kw) +
                           " (expected 'v', 'f', 'g', ... statements)");
    } else {
      throw InputError(filename, ln, "unknown OBJ statement " + quote(kw));
    }
  }

  if (faces.empty()) {
    if (soup.points.empty()) throw InputError(filename, 1, "not a mesh file: no 'v' or 'f' lines");
    throw InputError(
        filename, lines.line_number(),
        "no faces: " + std::to_string(soup.points.size()) + " vertices but not a single 'f' line");
  }

  // Patches: groups if the file has any, else objects, else materials.
  int key = tables[0].used ? 0 : tables[1].used ? 1 : tables[2].used ? 2 : -1;
  std::vector<std::uint32_t> patch_of_name(key >= 0 ? tables[key].names.size() : 1, 0xFFFFFFFFu);

  const std::uint32_t nv = static_cast<std::uint32_t>(soup.points.size());
  soup.triangles.reserve(faces.size());
  for (const PendingFace& f : faces) {
    const std::uint32_t* c = corners.data() + f.first;
    for (std::uint32_t k = 0; k < f.count; ++k)
      if (c[k] >= nv)
        throw InputError(filename, f.line,
                         "face index " + std::to_string(static_cast<std::uint64_t>(c[k]) + 1) +
                             " is out of range: the file has " + std::to_string(nv) + " vertices");
    const std::uint32_t name = key >= 0 ? f.group[key] : 0;
    if (patch_of_name[name] == 0xFFFFFFFFu)
      patch_of_name[name] = soup.patch_index(name == 0 ? "default" : tables[key].names[name]);
    const std::size_t before = soup.triangles.size();
    if (f.count == 3) {
      soup.triangles.push_back({c[0], c[1], c[2]});
    } else {
      std::string why = triangulate_convex_polygon(soup.points, c, f.count, soup.triangles);
      if (!why.empty()) throw InputError(filename, f.line, why);
    }
    const SourceLocation loc{
        0, static_cast<std::uint32_t>(std::min<std::uint64_t>(f.line, 0xFFFFFFFFu)), 0};
    for (std::size_t t = before; t < soup.triangles.size(); ++t) {
      soup.triangle_patch.push_back(patch_of_name[name]);
      soup.triangle_source.push_back(loc);
    }
  }
  merge_vertices(soup, 0.0);
  return soup;
}

}  // namespace urbanvoro
