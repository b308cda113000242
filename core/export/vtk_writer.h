#pragma once
// ParaView output of the Voronoi mesh (issue 4, "Export"): an XML
// UnstructuredGrid with one VTK_POLYHEDRON (type 42) per cell, so cells are
// shown as they are, not triangulated, with per-cell quality arrays.
#include <filesystem>
#include <string>
#include <vector>

#include "core/voronoi/polymesh.h"

namespace urbanvoro {

/// One value per cell (volume, non-orthogonality, faces per cell, distance to
/// the surface, ...), computed by the caller (core/quality).
struct VtkCellArray {
  std::string name;
  std::vector<double> values;
};

enum class VtkEncoding {
  ascii,   // human-readable
  base64,  // format="binary": base64 of a UInt64 byte count and the raw data
};

/// Writes `mesh` (points in user coordinates) with `cell_data` to `file`
/// (through a temporary and a rename). Throws PolyMeshError when the mesh is
/// invalid and std::invalid_argument when an array's length is not the cell
/// count.
void write_vtu(const PolyMesh& mesh, const std::vector<VtkCellArray>& cell_data,
               const std::filesystem::path& file, VtkEncoding encoding = VtkEncoding::ascii);

}  // namespace urbanvoro
