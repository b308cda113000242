#pragma once
// OpenFOAM polyMesh output (issue 4, "Export"; thesis §2.3.1, §5.2.2). The
// thesis prototype's writer produced infinite values and mis-numbered
// vertices; here the mesh is checked before a byte is written.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/voronoi/polymesh.h"

namespace urbanvoro {

enum class FoamFormat { ascii, binary };

/// A PolyMesh that breaks the polyMesh conventions: a bug upstream, never
/// written to disk.
class PolyMeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Every convention a writer relies on: face offsets and point indices in
/// range, at least three distinct points per face, finite points, owner <
/// neighbour, internal faces first in upper-triangular order, patches
/// contiguous and covering the boundary faces, valid unique patch names, every
/// cell closed (its oriented face areas sum to zero, so face normals point
/// from owner to neighbour and out of the domain). Returns at most
/// `max_problems` sentences; empty when the mesh is sound.
std::vector<std::string> polymesh_problems(const PolyMesh& mesh, std::size_t max_problems = 10);

/// Throws PolyMeshError listing the problems when polymesh_problems() finds any.
void validate_polymesh(const PolyMesh& mesh);

/// Writes `case_dir`/constant/polyMesh/{points,faces,owner,neighbour,boundary}
/// (points in user coordinates: `mesh.origin` added back, written with the
/// shortest decimal form that reads back to the same double). Validates
/// first. Files are written through temporaries and renames; for a whole
/// output that appears at once, write into a StagingDirectory.
void write_polymesh(const PolyMesh& mesh, const std::filesystem::path& case_dir,
                    FoamFormat format = FoamFormat::ascii);

/// Minimal but valid system/{controlDict,fvSchemes,fvSolution} so that
/// OpenFOAM tools (checkMesh -case DIR) run in `case_dir` directly.
void write_foam_system_files(const std::filesystem::path& case_dir);

/// Reads a polyMesh written by OpenFOAM or write_polymesh() (ASCII or
/// binary; label 32, scalar 64) back; points stay in user coordinates
/// (origin 0). Throws std::runtime_error naming the file on malformed input.
PolyMesh read_polymesh(const std::filesystem::path& case_dir);

/// Signed volume of each cell (positive when faces are oriented as in
/// OpenFOAM), computed from its faces by the divergence theorem.
std::vector<double> polymesh_cell_volumes(const PolyMesh& mesh);

}  // namespace urbanvoro
