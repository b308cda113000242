#pragma once
// Hand-made polyMeshes for the writer tests: a structured block of hexahedra
// with internal faces in OpenFOAM's upper-triangular order and boundary faces
// grouped in three patches (Terrain below, Top above, Sides around).
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/voronoi/polymesh.h"

namespace urbanvoro::test {

inline PolyMesh hex_block(int nx, int ny, int nz, Vec3 spacing = {1, 1, 1},
                          Vec3 origin = {0, 0, 0}) {
  PolyMesh m;
  m.origin = origin;
  auto pid = [&](int i, int j, int k) {
    return static_cast<std::uint32_t>(i + (nx + 1) * (j + (ny + 1) * k));
  };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        m.points.push_back({i * spacing.x, j * spacing.y, k * spacing.z});
  auto cid = [&](int i, int j, int k) { return i + nx * (j + ny * k); };
  m.cell_count = static_cast<std::size_t>(nx * ny * nz);
  // Face of cell (i,j,k) on side `axis` (0,1,2), at the low (0) or high (1)
  // end, oriented along +axis when `positive`.
  auto face = [&](int i, int j, int k, int axis, int high, bool positive) {
    std::array<int, 3> base{i, j, k};
    base[axis] += high;
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    std::array<std::array<int, 3>, 4> q;
    q.fill(base);
    q[1][a] += 1;
    q[2][a] += 1;
    q[2][b] += 1;
    q[3][b] += 1;  // (a × b) = +axis
    std::vector<std::uint32_t> loop;
    for (auto& c : q) loop.push_back(pid(c[0], c[1], c[2]));
    if (!positive) std::swap(loop[1], loop[3]);
    m.face_points.insert(m.face_points.end(), loop.begin(), loop.end());
    m.face_offsets.push_back(static_cast<std::uint32_t>(m.face_points.size()));
  };
  auto internal = [&](int i, int j, int k, int axis, int n) {
    face(i, j, k, axis, 1, true);
    m.owner.push_back(cid(i, j, k));
    m.neighbour.push_back(n);
  };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (i + 1 < nx) internal(i, j, k, 0, cid(i + 1, j, k));
        if (j + 1 < ny) internal(i, j, k, 1, cid(i, j + 1, k));
        if (k + 1 < nz) internal(i, j, k, 2, cid(i, j, k + 1));
      }
  auto boundary = [&](int i, int j, int k, int axis, int high) {
    face(i, j, k, axis, high, high == 1);
    m.owner.push_back(cid(i, j, k));
  };
  auto patch = [&](const std::string& name, const std::string& type, auto&& body) {
    PolyMeshPatch p{name, type, m.owner.size(), 0};
    body();
    p.size = m.owner.size() - p.start;
    m.patches.push_back(p);
  };
  patch("Terrain", "wall", [&] {
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) boundary(i, j, 0, 2, 0);
  });
  patch("Top", "patch", [&] {
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) boundary(i, j, nz - 1, 2, 1);
  });
  patch("Sides", "patch", [&] {
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        boundary(0, j, k, 0, 0);
        boundary(nx - 1, j, k, 0, 1);
      }
    for (int k = 0; k < nz; ++k)
      for (int i = 0; i < nx; ++i) {
        boundary(i, 0, k, 1, 0);
        boundary(i, ny - 1, k, 1, 1);
      }
  });
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        m.cell_site.push_back(
            {(i + 0.5) * spacing.x, (j + 0.5) * spacing.y, (k + 0.5) * spacing.z});
  return m;
}

/// Runs OpenFOAM's checkMesh on a case folder; returns its output (stdout and
/// stderr) and sets `status` to its exit status.
inline std::string run_check_mesh(const std::filesystem::path& case_dir, int* status) {
  const std::filesystem::path log =
      case_dir.parent_path() / (case_dir.filename().string() + ".checkMesh.log");
  const std::string cmd = "WM_PROJECT_DIR=/usr/share/openfoam checkMesh -case '" +
                          case_dir.string() + "' > '" + log.string() + "' 2>&1";
  *status = std::system(cmd.c_str());
  std::string out;
  if (FILE* f = std::fopen(log.c_str(), "rb")) {
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
    std::fclose(f);
  }
  return out;
}

/// A fresh empty folder under the system temp directory.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("urbanvoro_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace urbanvoro::test
