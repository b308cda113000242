#pragma once
// Test meshes for the wind case: a hex box with City4CFD patch names, built in
// code as a PolyMesh in OpenFOAM order, optionally with a block of cells cut
// out as a building and with points mapped (sheared) to make it
// non-orthogonal. Tests write it with the product's writer
// (core/export/polymesh_writer.h).
#include <array>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/voronoi/polymesh.h"

namespace urbanvoro::windtest {

struct BoxSpec {
  int nx = 20, ny = 10, nz = 10;
  Vec3 size{200, 100, 100};
  /// Cells [b0, b1) cut out as a building (empty when b1 <= b0 on any axis).
  std::array<int, 3> b0{0, 0, 0}, b1{0, 0, 0};
  bool single_sides = false;             // one `Sides` patch instead of Front/Back/Side_1/Side_2
  std::function<Vec3(const Vec3&)> map;  // applied to every grid point
};

inline PolyMesh make_box_mesh(const BoxSpec& s) {
  const int nx = s.nx, ny = s.ny, nz = s.nz;
  auto solid = [&](int i, int j, int k) {
    return i >= s.b0[0] && i < s.b1[0] && j >= s.b0[1] && j < s.b1[1] && k >= s.b0[2] &&
           k < s.b1[2];
  };
  auto inside = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz && !solid(i, j, k);
  };
  std::vector<int> cell_id(static_cast<std::size_t>(nx) * ny * nz, -1);
  int cells = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if (inside(i, j, k)) cell_id[i + nx * (j + ny * k)] = cells++;
  auto cid = [&](int i, int j, int k) { return cell_id[i + nx * (j + ny * k)]; };

  std::map<long, std::uint32_t> point_id;  // grid point -> compact index (used points only)
  PolyMesh m;
  auto pid = [&](int i, int j, int k) {
    const long key = i + (nx + 1L) * (j + (ny + 1L) * k);
    auto [it, added] = point_id.emplace(key, static_cast<std::uint32_t>(m.points.size()));
    if (added) {
      Vec3 p{s.size.x * i / nx, s.size.y * j / ny, s.size.z * k / nz};
      m.points.push_back(s.map ? s.map(p) : p);
    }
    return it->second;
  };
  struct Face {
    std::array<std::uint32_t, 4> pts;
    int owner, neighbour;
  };
  // Face of cell (i,j,k) on axis a, side +1/-1, oriented outwards from the cell.
  auto make_face = [&](int i, int j, int k, int a, int side) {
    std::array<int, 3> base{i, j, k};
    if (side > 0) base[a] += 1;
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const int du[4] = {0, 1, 1, 0}, dv[4] = {0, 0, 1, 1};
    std::array<std::uint32_t, 4> pts{};
    for (int q = 0; q < 4; ++q) {
      std::array<int, 3> g = base;
      g[b] += du[q];
      g[c] += dv[q];
      pts[q] = pid(g[0], g[1], g[2]);
    }
    if (side < 0) std::swap(pts[1], pts[3]);
    return pts;
  };
  const std::vector<std::string> names =
      s.single_sides ? std::vector<std::string>{"Terrain", "Buildings", "Sides", "Top"}
                     : std::vector<std::string>{"Terrain", "Buildings", "Front", "Back",
                                                "Side_1",  "Side_2",    "Top"};
  std::vector<Face> internal;
  std::map<std::string, std::vector<Face>> boundary;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (!inside(i, j, k)) continue;
        const int c = cid(i, j, k);
        for (int a = 0; a < 3; ++a)
          for (int side : {-1, 1}) {
            std::array<int, 3> n{i, j, k};
            n[a] += side;
            if (inside(n[0], n[1], n[2])) {
              if (side > 0)
                internal.push_back({make_face(i, j, k, a, side), c, cid(n[0], n[1], n[2])});
              continue;
            }
            std::string patch;
            if (n[a] >= 0 && n[a] < (a == 0 ? nx : a == 1 ? ny : nz))
              patch = "Buildings";
            else if (a == 2)
              patch = side < 0 ? "Terrain" : "Top";
            else if (s.single_sides)
              patch = "Sides";
            else if (a == 0)
              patch = side < 0 ? "Front" : "Back";
            else
              patch = side < 0 ? "Side_1" : "Side_2";
            boundary[patch].push_back({make_face(i, j, k, a, side), c, -1});
          }
      }
  // Upper-triangular order: by owner, then neighbour (cells are numbered so
  // that a +axis neighbour has the higher index).
  std::stable_sort(internal.begin(), internal.end(), [](const Face& x, const Face& y) {
    return x.owner != y.owner ? x.owner < y.owner : x.neighbour < y.neighbour;
  });
  auto push = [&](const Face& f) {
    for (auto p : f.pts) m.face_points.push_back(p);
    m.face_offsets.push_back(static_cast<std::uint32_t>(m.face_points.size()));
    m.owner.push_back(f.owner);
  };
  for (const Face& f : internal) {
    push(f);
    m.neighbour.push_back(f.neighbour);
  }
  for (const auto& name : names) {
    const auto& faces = boundary[name];
    if (name == "Buildings" && faces.empty()) continue;
    PolyMeshPatch p;
    p.name = name;
    p.type = (name == "Terrain" || name == "Buildings") ? "wall" : "patch";
    p.start = m.owner.size();
    p.size = faces.size();
    for (const Face& f : faces) push(f);
    m.patches.push_back(p);
  }
  m.cell_count = static_cast<std::size_t>(cells);
  return m;
}

}  // namespace urbanvoro::windtest
