#include "core/export/surface_writers.h"

#include <stdexcept>

#include "core/export/number_format.h"
#include "core/util/atomic_file.h"

namespace urbanvoro {
namespace {

void append_xyz(std::string& s, const Vec3& p, char sep) {
  append_number(s, p.x);
  s += sep;
  append_number(s, p.y);
  s += sep;
  append_number(s, p.z);
}

// CSV fields: patch names are OBJ group names (no commas in practice), but
// quote when needed so the file always parses.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

const std::string& patch_of(const RefinedSurface& s, std::uint32_t triangle) {
  static const std::string none;
  if (triangle >= s.triangle_patch.size()) return none;
  const auto p = s.triangle_patch[triangle];
  return p < s.patch_names.size() ? s.patch_names[p] : none;
}

void flush_if_large(AtomicFileWriter& out, std::string& s) {
  if (s.size() > (1u << 16)) {
    out << s;
    s.clear();
  }
}

}  // namespace

void write_surface_obj(const RefinedSurface& surface, const std::filesystem::path& file) {
  const std::size_t nt = surface.triangles.size();
  if (surface.triangle_patch.size() != nt)
    throw std::invalid_argument("refined surface: triangle_patch has " +
                                std::to_string(surface.triangle_patch.size()) + " entries for " +
                                std::to_string(nt) + " triangles");
  AtomicFileWriter out(file);
  std::string s = "# UrbanVoro refined surface: " + std::to_string(surface.vertices.size()) +
                  " vertices, " + std::to_string(nt) + " triangles, outward normals\n";
  for (const auto& v : surface.vertices) {
    s += "v ";
    append_xyz(s, v + surface.origin, ' ');
    s += '\n';
    flush_if_large(out, s);
  }
  // Group triangles per patch (counting sort keeps the order within a patch).
  std::vector<std::size_t> start(surface.patch_names.size() + 1, 0);
  for (auto p : surface.triangle_patch) {
    if (p >= surface.patch_names.size())
      throw std::invalid_argument("refined surface: patch index " + std::to_string(p) +
                                  " beyond the " + std::to_string(surface.patch_names.size()) +
                                  " patch names");
    ++start[p + 1];
  }
  for (std::size_t p = 0; p + 1 < start.size(); ++p) start[p + 1] += start[p];
  std::vector<std::uint32_t> order(nt);
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t t = 0; t < nt; ++t)
      order[fill[surface.triangle_patch[t]]++] = static_cast<std::uint32_t>(t);
  }
  for (std::size_t p = 0; p < surface.patch_names.size(); ++p) {
    if (start[p] == start[p + 1]) continue;
    s += "g " + surface.patch_names[p] + "\n";
    for (std::size_t k = start[p]; k < start[p + 1]; ++k) {
      const auto& t = surface.triangles[order[k]];
      s += "f ";
      for (int i = 0; i < 3; ++i) {
        if (t[i] >= surface.vertices.size())
          throw std::invalid_argument("refined surface: triangle " + std::to_string(order[k]) +
                                      " refers to vertex " + std::to_string(t[i]));
        append_number(s, std::uint64_t{t[i]} + 1);
        s += i < 2 ? ' ' : '\n';
      }
      flush_if_large(out, s);
    }
  }
  out << s;
  out.commit();
}

void write_spheres_csv(const RefinedSurface& surface,
                       const std::vector<std::string>& limiting_condition,
                       const std::filesystem::path& file) {
  if (surface.radius.size() != surface.vertices.size())
    throw std::invalid_argument("refined surface: " + std::to_string(surface.radius.size()) +
                                " radii for " + std::to_string(surface.vertices.size()) +
                                " vertices");
  AtomicFileWriter out(file);
  std::string s = "x,y,z,radius,limiting_condition\n";
  for (std::size_t v = 0; v < surface.vertices.size(); ++v) {
    append_xyz(s, surface.vertices[v] + surface.origin, ',');
    s += ',';
    append_number(s, surface.radius[v]);
    s += ',';
    if (v < limiting_condition.size()) s += csv_field(limiting_condition[v]);
    s += '\n';
    flush_if_large(out, s);
  }
  out << s;
  out.commit();
}

void write_seed_pairs_csv(const RefinedSurface& surface, const std::vector<SeedPair>& seed_pairs,
                          const std::filesystem::path& file) {
  AtomicFileWriter out(file);
  std::string s = "triangle,patch,inside_x,inside_y,inside_z,outside_x,outside_y,outside_z\n";
  for (const auto& sp : seed_pairs) {
    append_number(s, std::uint64_t{sp.triangle});
    s += ',' + csv_field(patch_of(surface, sp.triangle)) + ',';
    append_xyz(s, sp.inside + surface.origin, ',');
    s += ',';
    append_xyz(s, sp.outside + surface.origin, ',');
    s += '\n';
    flush_if_large(out, s);
  }
  out << s;
  out.commit();
}

void write_sites_csv(const RefinedSurface& surface, const Sites& sites,
                     const std::filesystem::path& file) {
  AtomicFileWriter out(file);
  std::string s = "x,y,z,kind,triangle,patch\n";
  for (const auto& sp : sites.seed_pairs) {
    const std::string tail =
        "," + std::to_string(sp.triangle) + "," + csv_field(patch_of(surface, sp.triangle)) + "\n";
    append_xyz(s, sp.inside + surface.origin, ',');
    s += ",inside" + tail;
    append_xyz(s, sp.outside + surface.origin, ',');
    s += ",outside" + tail;
    flush_if_large(out, s);
  }
  for (const auto& p : sites.interior) {
    append_xyz(s, p + surface.origin, ',');
    s += ",interior,-1,\n";
    flush_if_large(out, s);
  }
  out << s;
  out.commit();
}

double enclosed_volume(const std::vector<Vec3>& vertices,
                       const std::vector<std::array<std::uint32_t, 3>>& triangles) {
  if (vertices.empty()) return 0;
  const Vec3 o = vertices.front();
  double v = 0;
  for (const auto& t : triangles)
    v += dot(vertices[t[0]] - o, cross(vertices[t[1]] - o, vertices[t[2]] - o));
  return v / 6.0;
}

}  // namespace urbanvoro
