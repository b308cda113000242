#include "core/export/polymesh_writer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "core/export/number_format.h"
#include "core/util/atomic_file.h"

namespace urbanvoro {
namespace fs = std::filesystem;

namespace {

// Vector area of face f (fan from its first point): exact for any closed
// loop, so a closed cell's face areas sum to zero whatever the planarity.
Vec3 face_area_vector(const PolyMesh& m, std::size_t f) {
  const std::uint32_t b = m.face_offsets[f], e = m.face_offsets[f + 1];
  const Vec3& p0 = m.points[m.face_points[b]];
  Vec3 a{0, 0, 0};
  for (std::uint32_t i = b + 1; i + 1 < e; ++i)
    a += cross(m.points[m.face_points[i]] - p0, m.points[m.face_points[i + 1]] - p0);
  return a * 0.5;
}

// OpenFOAM words: no whitespace, quotes, braces, parentheses or semicolons.
bool valid_foam_word(const std::string& w) {
  if (w.empty()) return false;
  for (unsigned char c : w)
    if (std::isspace(c) || c == '"' || c == '\'' || c == '/' || c == ';' || c == '{' || c == '}' ||
        c == '(' || c == ')' || c == '[' || c == ']' || c == '\\' || c < 32 || c > 126)
      return false;
  return true;
}

const char* kBanner =
    "/*--------------------------------*- C++ -*----------------------------------*\\\n"
    "  =========                 |\n"
    "  \\\\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox\n"
    "   \\\\    /   O peration     | Written by UrbanVoro 0.1.0\n"
    "    \\\\  /    A nd           |\n"
    "     \\\\/     M anipulation  |\n"
    "\\*---------------------------------------------------------------------------*/\n";
const char* kSeparator =
    "// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n\n";

std::string foam_header(FoamFormat format, const std::string& cls, const std::string& location,
                        const std::string& object, const std::string& note = {}) {
  std::string h = kBanner;
  h += "FoamFile\n{\n    version     2.0;\n    format      ";
  h += format == FoamFormat::binary ? "binary;\n" : "ascii;\n";
  if (format == FoamFormat::binary) h += "    arch        \"LSB;label=32;scalar=64\";\n";
  h += "    class       " + cls + ";\n";
  if (!note.empty()) h += "    note        \"" + note + "\";\n";
  if (!location.empty()) h += "    location    \"" + location + "\";\n";
  h += "    object      " + object + ";\n}\n";
  h += kSeparator;
  return h;
}

void append_raw(std::string& out, const void* data, std::size_t bytes) {
  out.append(static_cast<const char*>(data), bytes);
}

/// Runs `make(first, last)` on consecutive chunks of [0, count) in parallel
/// and `use(result)` on their results in chunk order, with a few chunks in
/// flight at a time (memory stays bounded, whatever the mesh size).
template <class Make, class Use>
void chunked_in_order(std::size_t count, std::size_t chunk, const Make& make, const Use& use) {
  using Result = decltype(make(std::size_t{0}, std::size_t{0}));
  const std::size_t chunks = (count + chunk - 1) / chunk;
  if (chunks <= 1 || tbb::this_task_arena::max_concurrency() == 1) {
    for (std::size_t c = 0; c < chunks; ++c) use(make(c * chunk, std::min(count, (c + 1) * chunk)));
    return;
  }
  std::size_t next = 0;
  const auto tokens = static_cast<std::size_t>(2 * tbb::this_task_arena::max_concurrency());
  tbb::parallel_pipeline(
      tokens,
      tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                          [&](tbb::flow_control& fc) -> std::size_t {
                                            if (next == chunks) fc.stop();
                                            return next++;
                                          }) &
          tbb::make_filter<std::size_t, Result>(
              tbb::filter_mode::parallel,
              [&](std::size_t c) { return make(c * chunk, std::min(count, (c + 1) * chunk)); }) &
          tbb::make_filter<Result, void>(tbb::filter_mode::serial_in_order,
                                         [&](const Result& r) { use(r); }));
}

/// ASCII text of items [0, count), `append(s, i)` formatting item i; the
/// formatting (shortest round-trip numbers, the export's cost) runs in
/// parallel, the writes in order.
/// `bytes` is the usual size of an item's text (the chunk buffers' reserve).
template <class Append>
void write_ascii_items(AtomicFileWriter& out, std::size_t count, std::size_t bytes,
                       const Append& append) {
  chunked_in_order(
      count, 1u << 14,
      [&](std::size_t b, std::size_t e) {
        std::string s;
        s.reserve((e - b) * bytes);
        for (std::size_t i = b; i < e; ++i) append(s, i);
        return s;
      },
      [&](const std::string& s) { out << s; });
}

template <class T>
void write_label_list(AtomicFileWriter& out, const std::vector<T>& v, FoamFormat format) {
  std::string s;
  append_number(s, std::uint64_t{v.size()});
  if (format == FoamFormat::binary) {
    s += "\n(";
    out << s;
    std::vector<std::int32_t> labels(v.begin(), v.end());
    std::string raw;
    append_raw(raw, labels.data(), labels.size() * sizeof(std::int32_t));
    out << raw << ")\n";
  } else {
    s += "\n(\n";
    out << s;
    write_ascii_items(out, v.size(), 16, [&](std::string& t, std::size_t i) {
      append_number(t, static_cast<std::int64_t>(v[i]));
      t += '\n';
    });
    out << ")\n";
  }
}

}  // namespace

std::vector<std::string> polymesh_problems(const PolyMesh& m, std::size_t max_problems) {
  std::vector<std::string> problems;
  auto add = [&](std::string s) {
    if (problems.size() < max_problems) problems.push_back(std::move(s));
  };
  auto full = [&] { return problems.size() >= max_problems; };
  const std::size_t nf = m.owner.size(), ni = m.neighbour.size(), np = m.points.size();
  const std::size_t nc = m.cell_count;

  if (m.face_offsets.size() != nf + 1 || m.face_offsets.empty() || m.face_offsets[0] != 0)
    add("face_offsets has " + std::to_string(m.face_offsets.size()) + " entries for " +
        std::to_string(nf) + " faces (owner entries); expected faces+1 starting at 0");
  else if (m.face_offsets.back() != m.face_points.size())
    add("face_offsets ends at " + std::to_string(m.face_offsets.back()) + " but face_points has " +
        std::to_string(m.face_points.size()) + " entries");
  if (ni > nf) add("more neighbour entries (" + std::to_string(ni) + ") than faces");
  if (nc == 0) add("the mesh has no cells");
  if (!problems.empty()) return problems;  // the rest indexes through these arrays

  for (std::size_t p = 0; p < np && !full(); ++p)
    if (!is_finite(m.points[p])) add("point " + std::to_string(p) + " is not finite");
  if (!is_finite(m.origin)) add("origin is not finite");

  // Per face (parallel): 1 fewer than three points, 2 a point out of range,
  // 3 a repeated point; then the sentences in face order.
  std::vector<std::uint8_t> face_problem(nf, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 8192), [&](const auto& range) {
    std::vector<std::uint32_t> seen;
    for (std::size_t f = range.begin(); f != range.end(); ++f) {
      const std::uint32_t b = m.face_offsets[f], e = m.face_offsets[f + 1];
      if (e < b || e - b < 3) {
        face_problem[f] = 1;
        continue;
      }
      const std::uint32_t* p = m.face_points.data() + b;
      const std::uint32_t k = e - b;
      if (std::any_of(p, p + k, [&](std::uint32_t q) { return q >= np; })) {
        face_problem[f] = 2;
        continue;
      }
      // Voronoi faces have ~5 points: comparing pairs beats sorting a copy.
      bool repeats = false;
      if (k <= 16) {
        for (std::uint32_t i = 0; i + 1 < k && !repeats; ++i)
          for (std::uint32_t j = i + 1; j < k; ++j)
            if (p[i] == p[j]) {
              repeats = true;
              break;
            }
      } else {
        seen.assign(p, p + k);
        std::sort(seen.begin(), seen.end());
        repeats = std::adjacent_find(seen.begin(), seen.end()) != seen.end();
      }
      if (repeats) face_problem[f] = 3;
    }
  });
  for (std::size_t f = 0; f < nf && !full(); ++f) {
    if (face_problem[f] == 1)
      add("face " + std::to_string(f) + " has fewer than three points");
    else if (face_problem[f] == 2)
      add("face " + std::to_string(f) + " refers to a point beyond the " + std::to_string(np) +
          " points");
    else if (face_problem[f] == 3)
      add("face " + std::to_string(f) + " repeats a point");
  }
  std::vector<std::uint8_t>().swap(face_problem);

  for (std::size_t f = 0; f < nf && !full(); ++f) {
    if (m.owner[f] < 0 || static_cast<std::size_t>(m.owner[f]) >= nc)
      add("face " + std::to_string(f) + " has owner " + std::to_string(m.owner[f]) +
          " outside 0.." + std::to_string(nc - 1));
  }
  for (std::size_t f = 0; f < ni && !full(); ++f) {
    const auto o = m.owner[f], n = m.neighbour[f];
    if (n < 0 || static_cast<std::size_t>(n) >= nc)
      add("internal face " + std::to_string(f) + " has neighbour " + std::to_string(n) +
          " outside 0.." + std::to_string(nc - 1));
    else if (o >= n)
      add("internal face " + std::to_string(f) + " has owner " + std::to_string(o) +
          " not below neighbour " + std::to_string(n));
    else if (f > 0 && (m.owner[f - 1] > o || (m.owner[f - 1] == o && m.neighbour[f - 1] > n)))
      add("internal faces are not in upper-triangular order at face " + std::to_string(f) +
          " (owner, neighbour) = (" + std::to_string(o) + ", " + std::to_string(n) + ")");
  }

  std::size_t next = ni;
  std::set<std::string> names;
  for (const auto& patch : m.patches) {
    if (!valid_foam_word(patch.name))
      add("patch name '" + patch.name + "' is not a valid OpenFOAM word");
    if (!names.insert(patch.name).second) add("patch name '" + patch.name + "' appears twice");
    if (!valid_foam_word(patch.type))
      add("patch '" + patch.name + "' has an invalid type '" + patch.type + "'");
    if (patch.start != next)
      add("patch '" + patch.name + "' starts at face " + std::to_string(patch.start) +
          " but the previous faces end at " + std::to_string(next));
    next = patch.start + patch.size;
  }
  if (next != nf)
    add("patches cover faces up to " + std::to_string(next) + " but there are " +
        std::to_string(nf) + " faces");
  if (!problems.empty()) return problems;

  // Closedness and orientation per cell (what checkMesh calls "open cells").
  std::vector<Vec3> sum(nc, Vec3{0, 0, 0});
  std::vector<double> mag(nc, 0.0);
  std::vector<std::uint32_t> faces_of(nc, 0);
  // Face areas in parallel, summed per cell in face order (the same sums,
  // bit for bit, as one sequential loop).
  using Areas = std::vector<std::pair<Vec3, double>>;
  chunked_in_order(
      nf, 1u << 14,
      [&](std::size_t b, std::size_t e) {
        Areas areas(e - b);
        for (std::size_t f = b; f < e; ++f) {
          const Vec3 a = face_area_vector(m, f);
          areas[f - b] = {a, length(a)};
        }
        return std::make_pair(b, std::move(areas));
      },
      [&](const std::pair<std::size_t, Areas>& chunk) {
        for (std::size_t j = 0; j < chunk.second.size(); ++j) {
          const std::size_t f = chunk.first + j;
          const auto& [a, l] = chunk.second[j];
          if (!(l > 0)) add("face " + std::to_string(f) + " has zero area");
          sum[m.owner[f]] += a;
          mag[m.owner[f]] += l;
          ++faces_of[m.owner[f]];
          if (f < ni) {
            sum[m.neighbour[f]] -= a;
            mag[m.neighbour[f]] += l;
            ++faces_of[m.neighbour[f]];
          }
        }
      });
  for (std::size_t c = 0; c < nc && !full(); ++c) {
    if (faces_of[c] < 4)
      add("cell " + std::to_string(c) + " has " + std::to_string(faces_of[c]) +
          " faces (a closed cell needs at least 4)");
    else if (length(sum[c]) > 1e-8 * mag[c])
      add("cell " + std::to_string(c) +
          " is not closed or has a face oriented the wrong way (|sum of face areas| = " +
          number_string(length(sum[c]) / mag[c]) + " of their total)");
  }
  return problems;
}

void validate_polymesh(const PolyMesh& mesh) {
  const auto problems = polymesh_problems(mesh);
  if (problems.empty()) return;
  std::string msg = "refusing to write an invalid polyMesh:";
  for (const auto& p : problems) msg += "\n  - " + p;
  throw PolyMeshError(msg);
}

void write_polymesh(const PolyMesh& m, const fs::path& case_dir, FoamFormat format) {
  validate_polymesh(m);
  const fs::path dir = case_dir / "constant" / "polyMesh";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw OutputError("cannot create folder '" + dir.string() + "': " + ec.message());
  const std::string loc = "constant/polyMesh";
  const std::size_t nf = m.face_count();

  {
    AtomicFileWriter out(dir / "points");
    out << foam_header(format, "vectorField", loc, "points");
    std::string s;
    append_number(s, std::uint64_t{m.points.size()});
    if (format == FoamFormat::binary) {
      s += "\n(";
      std::vector<double> xyz;
      xyz.reserve(3 * m.points.size());
      for (const auto& p : m.points) {
        const Vec3 u = p + m.origin;
        xyz.insert(xyz.end(), {u.x, u.y, u.z});
      }
      append_raw(s, xyz.data(), xyz.size() * sizeof(double));
      s += ")\n";
      out << s;
    } else {
      s += "\n(\n";
      out << s;
      write_ascii_items(out, m.points.size(), 64, [&](std::string& t, std::size_t i) {
        const Vec3 u = m.points[i] + m.origin;
        t += '(';
        append_number(t, u.x);
        t += ' ';
        append_number(t, u.y);
        t += ' ';
        append_number(t, u.z);
        t += ")\n";
      });
      out << ")\n";
    }
    out << "\n\n// ************************************************************************* //\n";
    out.commit();
  }
  {
    AtomicFileWriter out(dir / "faces");
    if (format == FoamFormat::binary) {
      // faceCompactList: the offsets list, then the concatenated point labels.
      out << foam_header(format, "faceCompactList", loc, "faces");
      write_label_list(out, m.face_offsets, format);
      write_label_list(out, m.face_points, format);
    } else {
      out << foam_header(format, "faceList", loc, "faces");
      std::string s;
      append_number(s, std::uint64_t{nf});
      s += "\n(\n";
      out << s;
      write_ascii_items(out, nf, 48, [&](std::string& t, std::size_t f) {
        append_number(t, std::uint64_t{m.face_size(f)});
        t += '(';
        for (std::uint32_t i = m.face_offsets[f]; i < m.face_offsets[f + 1]; ++i) {
          if (i != m.face_offsets[f]) t += ' ';
          append_number(t, m.face_points[i]);
        }
        t += ")\n";
      });
      out << ")\n";
    }
    out << "\n\n// ************************************************************************* //\n";
    out.commit();
  }
  const std::string note = "nPoints:" + std::to_string(m.points.size()) +
                           "  nCells:" + std::to_string(m.cell_count) +
                           "  nFaces:" + std::to_string(nf) +
                           "  nInternalFaces:" + std::to_string(m.internal_face_count());
  for (const char* name : {"owner", "neighbour"}) {
    AtomicFileWriter out(dir / name);
    out << foam_header(format, "labelList", loc, name, note);
    write_label_list(out, std::string(name) == "owner" ? m.owner : m.neighbour, format);
    out << "\n\n// ************************************************************************* //\n";
    out.commit();
  }
  {
    std::string s = foam_header(FoamFormat::ascii, "polyBoundaryMesh", loc, "boundary");
    s += std::to_string(m.patches.size()) + "\n(\n";
    for (const auto& p : m.patches) {
      s += "    " + p.name + "\n    {\n";
      s += "        type            " + p.type + ";\n";
      if (p.type == "wall") s += "        inGroups        List<word> 1(wall);\n";
      s += "        nFaces          " + std::to_string(p.size) + ";\n";
      s += "        startFace       " + std::to_string(p.start) + ";\n    }\n";
    }
    s += ")\n\n// ************************************************************************* //\n";
    write_file_atomic(dir / "boundary", s);
  }
}

void write_foam_system_files(const fs::path& case_dir) {
  const fs::path dir = case_dir / "system";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw OutputError("cannot create folder '" + dir.string() + "': " + ec.message());
  const char* end =
      "\n// ************************************************************************* //\n";
  write_file_atomic(dir / "controlDict",
                    foam_header(FoamFormat::ascii, "dictionary", "system", "controlDict") +
                        "application     simpleFoam;\n"
                        "startFrom       startTime;\n"
                        "startTime       0;\n"
                        "stopAt          endTime;\n"
                        "endTime         1000;\n"
                        "deltaT          1;\n"
                        "writeControl    timeStep;\n"
                        "writeInterval   100;\n"
                        "purgeWrite      0;\n"
                        "writeFormat     ascii;\n"
                        "writePrecision  8;\n"
                        "writeCompression off;\n"
                        "timeFormat      general;\n"
                        "timePrecision   6;\n"
                        "runTimeModifiable true;\n" +
                        end);
  write_file_atomic(
      dir / "fvSchemes",
      foam_header(FoamFormat::ascii, "dictionary", "system", "fvSchemes") +
          "ddtSchemes\n{\n    default         steadyState;\n}\n\n"
          "gradSchemes\n{\n    default         Gauss linear;\n}\n\n"
          "divSchemes\n{\n    default         none;\n"
          "    div(phi,U)      bounded Gauss linearUpwind grad(U);\n"
          "    div((nuEff*dev2(T(grad(U))))) Gauss linear;\n}\n\n"
          "laplacianSchemes\n{\n    default         Gauss linear limited corrected 0.5;\n}\n\n"
          "interpolationSchemes\n{\n    default         linear;\n}\n\n"
          "snGradSchemes\n{\n    default         limited corrected 0.5;\n}\n\n"
          "wallDist\n{\n    method          meshWave;\n}\n" +
          end);
  write_file_atomic(
      dir / "fvSolution",
      foam_header(FoamFormat::ascii, "dictionary", "system", "fvSolution") +
          "solvers\n{\n"
          "    p\n    {\n        solver          GAMG;\n"
          "        smoother        GaussSeidel;\n        tolerance       1e-6;\n"
          "        relTol          0.1;\n    }\n\n"
          "    \"(U|k|epsilon|omega)\"\n    {\n        solver          smoothSolver;\n"
          "        smoother        symGaussSeidel;\n        tolerance       1e-6;\n"
          "        relTol          0.1;\n    }\n}\n\n"
          "SIMPLE\n{\n    nNonOrthogonalCorrectors 1;\n    consistent      yes;\n}\n\n"
          "relaxationFactors\n{\n    equations\n    {\n        U               0.9;\n"
          "        \".*\"            0.9;\n    }\n}\n" +
          end);
}

// ---------------------------------------------------------------------------
// Reading back (tests, and tools that inspect a written mesh).

namespace {

struct FoamText {
  std::string path;
  std::string text;
  std::size_t pos = 0;
  bool binary = false;

  [[noreturn]] void error(const std::string& what) const {
    std::size_t line =
        1 + std::count(text.begin(), text.begin() + std::min(pos, text.size()), '\n');
    throw std::runtime_error(path + ":" + std::to_string(line) + ": " + what);
  }
  void skip_space() {
    while (pos < text.size()) {
      if (std::isspace(static_cast<unsigned char>(text[pos]))) {
        ++pos;
      } else if (text.compare(pos, 2, "//") == 0) {
        pos = text.find('\n', pos);
        if (pos == std::string::npos) pos = text.size();
      } else if (text.compare(pos, 2, "/*") == 0) {
        const auto e = text.find("*/", pos + 2);
        if (e == std::string::npos) error("unterminated comment");
        pos = e + 2;
      } else {
        break;
      }
    }
  }
  // Skips the FoamFile dictionary and notes its format.
  void header() {
    skip_space();
    if (text.compare(pos, 8, "FoamFile") != 0) error("missing FoamFile header");
    const auto open = text.find('{', pos), close = text.find('}', pos);
    if (open == std::string::npos || close == std::string::npos) error("malformed FoamFile header");
    const std::string dict = text.substr(open, close - open);
    const auto f = dict.find("format");
    binary = f != std::string::npos && dict.find("binary", f) < dict.find(';', f);
    pos = close + 1;
  }
  std::int64_t integer() {
    skip_space();
    std::int64_t v = 0;
    const auto r = std::from_chars(text.data() + pos, text.data() + text.size(), v);
    if (r.ec != std::errc()) error("expected an integer");
    pos = static_cast<std::size_t>(r.ptr - text.data());
    return v;
  }
  double real() {
    skip_space();
    double v = 0;
    const auto r = std::from_chars(text.data() + pos, text.data() + text.size(), v);
    if (r.ec != std::errc()) error("expected a number");
    pos = static_cast<std::size_t>(r.ptr - text.data());
    return v;
  }
  void expect(char c) {
    skip_space();
    if (pos >= text.size() || text[pos] != c) error(std::string("expected '") + c + "'");
    ++pos;
  }
  void raw(void* dst, std::size_t bytes) {
    while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
    if (pos >= text.size() || text[pos] != '(') error("expected '(' before binary data");
    ++pos;
    if (pos + bytes + 1 > text.size()) error("binary data truncated");
    std::memcpy(dst, text.data() + pos, bytes);
    pos += bytes;
    if (text[pos] != ')') error("expected ')' after binary data");
    ++pos;
  }
  std::string word() {
    skip_space();
    const std::size_t b = pos;
    while (pos < text.size() && !std::isspace(static_cast<unsigned char>(text[pos])) &&
           text[pos] != ';' && text[pos] != '{' && text[pos] != '}' && text[pos] != '(' &&
           text[pos] != ')')
      ++pos;
    if (b == pos) error("expected a word");
    return text.substr(b, pos - b);
  }
};

FoamText open_foam(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open '" + p.string() + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  FoamText t{p.string(), ss.str()};
  t.header();
  return t;
}

template <class T>
std::vector<T> read_labels(FoamText& t) {
  const std::int64_t n = t.integer();
  if (n < 0) t.error("negative list size");
  std::vector<T> v(static_cast<std::size_t>(n));
  if (t.binary) {
    std::vector<std::int32_t> raw(v.size());
    t.raw(raw.data(), raw.size() * sizeof(std::int32_t));
    std::copy(raw.begin(), raw.end(), v.begin());
  } else {
    t.expect('(');
    for (auto& x : v) x = static_cast<T>(t.integer());
    t.expect(')');
  }
  return v;
}

}  // namespace

PolyMesh read_polymesh(const fs::path& case_dir) {
  const fs::path dir = case_dir / "constant" / "polyMesh";
  PolyMesh m;
  {
    FoamText t = open_foam(dir / "points");
    const std::int64_t n = t.integer();
    if (n < 0) t.error("negative point count");
    m.points.resize(static_cast<std::size_t>(n));
    if (t.binary) {
      t.raw(m.points.data(), m.points.size() * sizeof(Vec3));
    } else {
      t.expect('(');
      for (auto& p : m.points) {
        t.expect('(');
        p.x = t.real();
        p.y = t.real();
        p.z = t.real();
        t.expect(')');
      }
      t.expect(')');
    }
  }
  {
    FoamText t = open_foam(dir / "faces");
    if (t.binary) {
      m.face_offsets = read_labels<std::uint32_t>(t);
      m.face_points = read_labels<std::uint32_t>(t);
    } else {
      const std::int64_t n = t.integer();
      t.expect('(');
      m.face_offsets.assign(1, 0);
      for (std::int64_t f = 0; f < n; ++f) {
        const std::int64_t k = t.integer();
        t.expect('(');
        for (std::int64_t i = 0; i < k; ++i)
          m.face_points.push_back(static_cast<std::uint32_t>(t.integer()));
        t.expect(')');
        m.face_offsets.push_back(static_cast<std::uint32_t>(m.face_points.size()));
      }
      t.expect(')');
    }
  }
  {
    FoamText t = open_foam(dir / "owner");
    m.owner = read_labels<std::int32_t>(t);
  }
  {
    FoamText t = open_foam(dir / "neighbour");
    m.neighbour = read_labels<std::int32_t>(t);
  }
  {
    FoamText t = open_foam(dir / "boundary");
    const std::int64_t n = t.integer();
    t.expect('(');
    for (std::int64_t i = 0; i < n; ++i) {
      PolyMeshPatch p;
      p.name = t.word();
      t.expect('{');
      for (;;) {
        t.skip_space();
        if (t.pos < t.text.size() && t.text[t.pos] == '}') {
          ++t.pos;
          break;
        }
        const std::string key = t.word();
        if (key == "type") {
          p.type = t.word();
        } else if (key == "nFaces") {
          p.size = static_cast<std::size_t>(t.integer());
        } else if (key == "startFace") {
          p.start = static_cast<std::size_t>(t.integer());
        } else {
          const auto e = t.text.find(';', t.pos);
          if (e == std::string::npos) t.error("entry '" + key + "' without ';'");
          t.pos = e;
        }
        t.expect(';');
      }
      m.patches.push_back(p);
    }
    t.expect(')');
  }
  std::int32_t max_cell = -1;
  for (auto o : m.owner) max_cell = std::max(max_cell, o);
  for (auto n : m.neighbour) max_cell = std::max(max_cell, n);
  m.cell_count = static_cast<std::size_t>(max_cell + 1);
  return m;
}

std::vector<double> polymesh_cell_volumes(const PolyMesh& m) {
  // Cone volumes from a reference point per cell (its first face's first
  // point) keep the sums free of the cancellation large coordinates cause.
  const std::size_t nf = m.face_count(), ni = m.internal_face_count();
  std::vector<Vec3> ref(m.cell_count);
  std::vector<char> has_ref(m.cell_count, 0);
  auto reference = [&](std::int32_t c, std::size_t f) {
    if (!has_ref[c]) {
      ref[c] = m.points[m.face_points[m.face_offsets[f]]];
      has_ref[c] = 1;
    }
    return ref[c];
  };
  std::vector<double> vol(m.cell_count, 0.0);
  auto cone = [&](std::size_t f, const Vec3& apex) {
    const std::uint32_t b = m.face_offsets[f], e = m.face_offsets[f + 1];
    const Vec3 p0 = m.points[m.face_points[b]] - apex;
    double v = 0;
    for (std::uint32_t i = b + 1; i + 1 < e; ++i)
      v += dot(p0, cross(m.points[m.face_points[i]] - apex, m.points[m.face_points[i + 1]] - apex));
    return v / 6.0;
  };
  for (std::size_t f = 0; f < nf; ++f) {
    const auto o = m.owner[f];
    vol[o] += cone(f, reference(o, f));
    if (f < ni) {
      const auto n = m.neighbour[f];
      vol[n] -= cone(f, reference(n, f));
    }
  }
  return vol;
}

}  // namespace urbanvoro
