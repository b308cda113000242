#pragma once
// Test-only: a minimal ASCII polyMesh writer and a checkMesh runner, so the
// Voronoi tests can ask OpenFOAM itself about a mesh before the export
// engineer's writer (core/export) is merged. Not for production use.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "core/voronoi/polymesh.h"

namespace urbanvoro::test {

inline void foam_header(std::ostream& o, const char* cls, const char* object) {
  o << "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class " << cls
    << ";\n    location \"constant/polyMesh\";\n    object " << object << ";\n}\n";
}

inline void write_test_case(const PolyMesh& m, const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  fs::remove_all(dir);
  fs::create_directories(dir / "constant" / "polyMesh");
  fs::create_directories(dir / "system");
  const fs::path pm = dir / "constant" / "polyMesh";
  {
    std::ofstream o(pm / "points");
    o.precision(17);
    foam_header(o, "vectorField", "points");
    o << m.points.size() << "\n(\n";
    for (const Vec3& p : m.points)
      o << "(" << p.x + m.origin.x << " " << p.y + m.origin.y << " " << p.z + m.origin.z << ")\n";
    o << ")\n";
  }
  {
    std::ofstream o(pm / "faces");
    foam_header(o, "faceList", "faces");
    o << m.face_count() << "\n(\n";
    for (std::size_t f = 0; f < m.face_count(); ++f) {
      o << m.face_size(f) << "(";
      for (std::uint32_t i = m.face_offsets[f]; i < m.face_offsets[f + 1]; ++i)
        o << (i > m.face_offsets[f] ? " " : "") << m.face_points[i];
      o << ")\n";
    }
    o << ")\n";
  }
  auto labels = [&](const char* name, const std::vector<std::int32_t>& v) {
    std::ofstream o(pm / name);
    foam_header(o, "labelList", name);
    o << v.size() << "\n(\n";
    for (auto x : v) o << x << "\n";
    o << ")\n";
  };
  labels("owner", m.owner);
  labels("neighbour", m.neighbour);
  {
    std::ofstream o(pm / "boundary");
    foam_header(o, "polyBoundaryMesh", "boundary");
    o << m.patches.size() << "\n(\n";
    for (const auto& p : m.patches)
      o << p.name << "\n{\n    type " << p.type << ";\n    nFaces " << p.size << ";\n    startFace "
        << p.start << ";\n}\n";
    o << ")\n";
  }
  {
    std::ofstream o(dir / "system" / "controlDict");
    o << "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class dictionary;\n    object "
         "controlDict;\n}\n"
         "application simpleFoam;\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\nendTime "
         "1;\n"
         "deltaT 1;\nwriteControl timeStep;\nwriteInterval 1;\n";
  }
  {
    std::ofstream o(dir / "system" / "fvSchemes");
    o << "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class dictionary;\n    object "
         "fvSchemes;\n}\n"
         "ddtSchemes { default steadyState; }\ngradSchemes { default Gauss linear; }\n"
         "divSchemes { default none; }\nlaplacianSchemes { default Gauss linear corrected; }\n"
         "interpolationSchemes { default linear; }\nsnGradSchemes { default corrected; }\n";
  }
  {
    std::ofstream o(dir / "system" / "fvSolution");
    o << "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class dictionary;\n    object "
         "fvSolution;\n}\n";
  }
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
