#pragma once
// A ready-to-run steady RANS wind case for simpleFoam (OpenFOAM v1912) next to
// a written constant/polyMesh (issue 8): initial and boundary conditions that
// follow from the patches City4CFD already names, k-epsilon with an
// atmospheric boundary-layer inlet, numerics chosen for polyhedral meshes.
//
// Use from `urbanvoro mesh` (two calls around the polyMesh writer):
//
//   if (cfg.wind.enabled) prepare_wind_mesh(mesh, cfg.wind);  // before write_polymesh
//   ... write_polymesh(mesh, out_dir) ...
//   if (cfg.wind.enabled) write_wind_case(out_dir, wind_case_inputs(mesh, cfg.wind));
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "core/config/case_config.h"
#include "core/domain/domain.h"
#include "core/geometry/vec3.h"
#include "core/voronoi/polymesh.h"

namespace urbanvoro {

/// What role assignment needs to know of one mesh patch.
struct WindPatchInfo {
  std::string name;           // OpenFOAM patch name
  std::string type;           // OpenFOAM patch type ("wall", "patch", "symmetry", ...)
  Vec3 mean_normal{0, 0, 0};  // area-weighted mean outward unit normal, normalised (0 if no faces)
  std::size_t face_count = 0;
  double area = 0.0;
  /// |sum of face area vectors| / area: 1 for a flat patch, about 0 for one
  /// that faces all ways (a round domain's Sides), which must be split.
  double alignment = 0.0;
};

/// Per-patch summary of a mesh (patches in mesh order).
std::vector<WindPatchInfo> wind_patch_infos(const PolyMesh& mesh);

/// The role a patch plays in the wind case, resolved (never `automatic`).
struct WindPatchRole {
  std::string name;
  std::string type;  // the mesh patch type
  WindRole role = WindRole::slip;
  double roughness_length = 0.0;  // z0 (m) of a rough wall; 0 otherwise
  std::string reason;             // why: "case file", "name Terrain", "normal opposes the flow"
};

/// Roles for every patch: an explicit role in wind.patches wins; else by
/// City4CFD name (Terrain*/Water*/Vegetation* rough walls, Buildings* smooth
/// walls, Top slip); else by geometry: of the side patches (non-wall, mean
/// normal mostly horizontal) the one whose normal opposes the flow most is the
/// inlet, the one along it most the outlet, and any further side more than
/// 60° into (out of) the flow an inlet (outlet) too, so that an oblique flow
/// enters through both upwind sides; the rest slip. Other wall-typed patches
/// are smooth walls, other downward-facing patches rough walls (ground).
/// Throws CaseError (path /wind/...) when no inlet or no outlet results, or a
/// role contradicts the patch type (a wall function needs a `wall` patch, a
/// symmetry condition a `symmetry` patch; prepare_wind_mesh() sets them).
std::vector<WindPatchRole> assign_wind_roles(const std::vector<WindPatchInfo>& patches,
                                             const WindParams& wind);

/// Roles the wind case of `domain`'s mesh will give its patches, known before
/// meshing (for the GUI and reports): the same rules on the input surface's
/// patches (outward normals), a `Sides` patch shown as its two halves
/// `Sides_inlet` / `Sides_outlet`. Patch types are not known yet, so they are
/// not checked; `type` is left empty. Throws CaseError like assign_wind_roles.
std::vector<WindPatchRole> preview_wind_roles(const Domain& domain, const WindParams& wind);

/// Replaces patch `patch_index` by two patches: first the faces whose outward
/// normal points against `direction` (normal·direction < 0) named
/// `against_name`, then the others named `along_name`; both keep the type.
/// Faces are only permuted inside the patch's range, so internal faces and
/// all other patches keep their numbering and boundary faces stay grouped per
/// patch. Either new patch may be empty.
void split_patch_by_normal(PolyMesh& mesh, std::size_t patch_index, const Vec3& direction,
                           const std::string& against_name, const std::string& along_name);

/// Makes a mesh ready for the wind case before it is written: a single
/// `Sides` patch (round City4CFD domains) with automatic role is split into
/// `Sides_inlet` and `Sides_outlet` by the sign of its face normals against
/// the flow; patch types are set to what the roles need (`wall` for walls,
/// `symmetry` for symmetry, `patch` for inlet/outlet/slip on a constraint
/// type). Returns one sentence per change, for the log.
std::vector<std::string> prepare_wind_mesh(PolyMesh& mesh, const WindParams& wind);

/// Largest angle (degrees) between an internal face's area vector and the
/// line joining its owner's and neighbour's cell centres, with cell centres
/// and face centres computed as OpenFOAM does (checkMesh "Mesh
/// non-orthogonality Max"). 0 for a mesh without internal faces.
double max_non_orthogonality_deg(const PolyMesh& mesh);

/// nNonOrthogonalCorrectors for a measured maximum non-orthogonality: 0 up to
/// 40°, 1 up to 60°, 2 up to 70°, 3 beyond (OpenFOAM user guide advice:
/// corrector loops pay only on strongly non-orthogonal meshes).
int non_orthogonal_correctors(double max_non_orthogonality_deg);

struct WindCaseInputs {
  std::vector<WindPatchInfo> patches;
  double max_non_orthogonality_deg = 0.0;
  /// Height of the ground (zGround of the inlet profile), in the coordinates
  /// the polyMesh is written in.
  double ground_height = 0.0;
  /// Size of the domain's bounding box: the parallel decomposition splits
  /// the longer horizontal side into more subdomains. Zero = square.
  Vec3 domain_extent{0, 0, 0};
  WindParams wind;
  /// Time steps between writes; 0 = only the last iteration.
  int write_interval = 0;
};

/// Inputs measured from a mesh: its patches, its non-orthogonality and the
/// lowest point (user coordinates: mesh.origin added) as the ground.
WindCaseInputs wind_case_inputs(const PolyMesh& mesh, const WindParams& wind);

/// Writes 0/{U,p,k,epsilon,nut}, constant/{transportProperties,
/// turbulenceProperties} and system/{controlDict,fvSchemes,fvSolution,
/// decomposeParDict} into `case_dir` (which holds or will hold
/// constant/polyMesh); overwrites these files, each through a temporary and a
/// rename. Throws CaseError for inconsistent roles (see assign_wind_roles)
/// before writing anything, std::runtime_error naming the file when one
/// cannot be written.
void write_wind_case(const std::filesystem::path& case_dir, const WindCaseInputs& inputs);

/// The files write_wind_case() writes, relative to the case folder (for a
/// job's list of outputs).
std::vector<std::filesystem::path> wind_case_file_names();

/// Name of a role as written in the case file ("inlet", "rough_wall", ...).
const char* wind_role_name(WindRole role);

}  // namespace urbanvoro
