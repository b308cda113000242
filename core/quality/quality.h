#pragma once
// Cell quality with OpenFOAM's definitions (so the figures match checkMesh)
// and conformity of the mesh boundary with the refined surface (thesis §2.3.1:
// boundary faces must coincide with the domain boundary).
#include <map>
#include <string>
#include <vector>

#include "core/geometry/vec3.h"
#include "core/seeds/sites.h"
#include "core/voronoi/polymesh.h"

namespace urbanvoro {

/// Face centres and area vectors by triangle decomposition about the face's
/// average point; cell centroids and volumes by pyramid decomposition about
/// the average of the cell's face centres (OpenFOAM primitiveMesh).
struct MeshGeometry {
  std::vector<Vec3> face_centre, face_area;  // area vector: owner → neighbour / outward
  std::vector<Vec3> cell_centre;
  std::vector<double> cell_volume;
};
MeshGeometry compute_geometry(const PolyMesh& mesh);

/// A face smaller than the square of the edge the Voronoi stage collapses
/// (kShortEdgeRelative = 1e-6 of the cell size, core/voronoi/short_edges.h)
/// counts as near-zero-area.
constexpr double kTinyFaceAreaRelative = 1e-12;

struct QualityReport {
  double max_non_orthogonality_deg = 0;           // internal faces, as checkMesh
  double mean_non_orthogonality_deg = 0;          // internal faces
  double max_boundary_non_orthogonality_deg = 0;  // face centre − cell centre vs face normal
  double max_skewness = 0;                        // all faces, as checkMesh
  double min_cell_volume = 0, max_cell_volume = 0;
  double total_volume = 0;
  double max_neighbour_volume_ratio = 1;  // largest V_a/V_b over internal faces
  /// The same by kind of face-neighbour pair (a surface cell has a boundary
  /// face; issue 4 aims at 4 for all), and the internal faces above 4.
  double max_neighbour_volume_ratio_surface_surface = 1;
  double max_neighbour_volume_ratio_surface_interior = 1;
  double max_neighbour_volume_ratio_interior_interior = 1;
  std::size_t faces_above_neighbour_volume_ratio_4 = 0;
  /// Those faces by kind, the surface–interior ones by which cell is the
  /// larger: the kind says what to change (issue 4, measured on main
  /// 2026-12-13: "interior larger" was the most frequent on every sample —
  /// the interior sizing field, core/seeds/interior.h; surface–surface the
  /// next — refinement's triangle sizes and seed heights).
  std::size_t faces_above_4_surface_surface = 0;
  std::size_t faces_above_4_surface_larger = 0;   // surface cell larger than its interior neighbour
  std::size_t faces_above_4_interior_larger = 0;  // interior cell larger than its surface neighbour
  std::size_t faces_above_4_interior_interior = 0;
  /// Centre of the internal face with the largest ratio (local coordinates).
  Vec3 max_neighbour_volume_ratio_at{0, 0, 0};
  /// Face area over the local cell size squared, h = cbrt(min(V_owner,
  /// V_neighbour)), and edge length over h; the smallest of each, and the
  /// faces below kTinyFaceAreaRelative (issue 4: no near-zero-area face).
  double min_face_area_relative = 0, min_edge_length_relative = 0;
  std::size_t tiny_faces = 0;
  std::vector<double> non_orthogonality_deg;  // per internal face
  std::vector<double> skewness;               // per face
};
QualityReport measure_quality(const PolyMesh& mesh, const MeshGeometry& geometry);
QualityReport measure_quality(const PolyMesh& mesh);

struct ConformityReport {
  double mesh_volume = 0, surface_volume = 0;
  double volume_relative_error = 0;  // |V_mesh − V_surface| / V_surface
  /// Keyed by mesh patch name: |A_mesh − A_surface| / A_surface.
  std::map<std::string, double> patch_area_relative_error;
  /// Symmetric Hausdorff distance (sampled at vertices, edge midpoints and
  /// face centres) between the boundary faces and the surface, over the
  /// surface's bounding-box diagonal.
  double hausdorff_relative = 0;
};
/// `mesh_patch_of` maps a surface patch name to the mesh patch it became
/// (when renamed by the case file); absent names map to themselves.
ConformityReport measure_conformity(const PolyMesh& mesh, const RefinedSurface& surface,
                                    const std::map<std::string, std::string>& mesh_patch_of = {});

/// Volume enclosed by a closed, consistently oriented triangulation.
double enclosed_volume(const RefinedSurface& surface);

}  // namespace urbanvoro
