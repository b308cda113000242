#pragma once
// Test-only: write a PolyMesh as an OpenFOAM case and run checkMesh on it, so
// the Voronoi tests can ask OpenFOAM itself about a mesh.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "core/export/polymesh_writer.h"
#include "core/voronoi/polymesh.h"

namespace urbanvoro::test {

/// The product's writer (validated, shortest round-trip decimals) plus the
/// minimal system/ files, into a fresh `dir`.
inline void write_test_case(const PolyMesh& m, const std::filesystem::path& dir) {
  std::filesystem::remove_all(dir);
  write_polymesh(m, dir);
  write_foam_system_files(dir);
}

struct CheckMeshResult {
  bool ran = false, ok = false;
  double max_non_orthogonality = -1, mean_non_orthogonality = -1, max_skewness = -1;
  double min_volume = -1, max_volume = -1, total_volume = -1;
  std::string log;
};

inline double match_number(const std::string& s, const std::string& pattern) {
  std::smatch m;
  if (std::regex_search(s, m, std::regex(pattern))) return std::stod(m[1]);
  return -1;
}

inline CheckMeshResult run_check_mesh(const std::filesystem::path& dir) {
  CheckMeshResult r;
  const std::string cmd = "WM_PROJECT_DIR=/usr/share/openfoam checkMesh -case '" + dir.string() +
                          "' > '" + (dir / "checkMesh.log").string() + "' 2>&1";
  if (std::system("command -v checkMesh > /dev/null 2>&1") != 0) return r;
  std::system(cmd.c_str());
  std::ifstream in(dir / "checkMesh.log");
  r.log.assign(std::istreambuf_iterator<char>(in), {});
  r.ran = true;
  r.ok = r.log.find("Mesh OK.") != std::string::npos;
  const std::string num = "([-+0-9.eE]+)";
  r.max_non_orthogonality = match_number(r.log, "Mesh non-orthogonality Max: " + num);
  r.mean_non_orthogonality =
      match_number(r.log, "Mesh non-orthogonality Max: [-+0-9.eE]+ average: " + num);
  r.max_skewness = match_number(r.log, "Max skewness = " + num);
  r.min_volume = match_number(r.log, "Min volume = " + num);
  r.max_volume = match_number(r.log, "Max volume = " + num);
  r.total_volume = match_number(r.log, "Total volume = " + num);
  return r;
}

}  // namespace urbanvoro::test
