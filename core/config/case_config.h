#pragma once
// One case file (JSON) describes a run (issue 2, "Case file"). Every value
// has a documented default (assets/cases/default.json); a file with only
// "input" works.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/vec3.h"
#include "core/io/read.h"  // StlAxes, shared with ReadOptions

namespace urbanvoro {

/// Per-patch parameters, keyed by patch name in the case file.
struct PatchParams {
  /// An edge is sharp (and protected) when the angle between its two face
  /// normals exceeds this many degrees (thesis §4.1.1, N(f_r)·N(f_l) < cos θ).
  double sharp_angle_deg = 30.0;
  /// Sizing: largest triangle area on this patch after refinement (thesis
  /// §4.1.2). 0 means automatic (derived from the domain size).
  double max_triangle_area = 0.0;
  /// OpenFOAM boundary type ("wall", "patch", "symmetry", ...); empty means
  /// the default by City4CFD name (Terrain/Buildings*/Water/Vegetation: wall).
  std::string boundary_type;
  /// Name in constant/polyMesh/boundary; empty keeps the input group name.
  std::string boundary_name;
};

enum class InteriorMethod { random, graded, lattice };

struct InteriorParams {
  InteriorMethod method = InteriorMethod::lattice;
  /// Lattice spacing / target interior cell size; 0 = automatic.
  double spacing = 0.0;
  /// random: points per unit volume; 0 = automatic.
  double density = 0.0;
  /// graded: number of shrinking distance bands.
  int graded_iterations = 6;
  /// graded/lattice transition: ratio between successive band sizes.
  double growth = 1.5;
  /// graded/lattice: re-sample the interior with sizes matched to the
  /// surface cells' volumes after a first Voronoi build, then one Lloyd
  /// step (core/voronoi/interior_grading.h). Off by default, by measurement:
  /// it lowers the neighbour volume ratio (faces above 4 -20 to -55 %) but
  /// costs ~2x the mesh time and +23 to +33 % cells, and raised the max
  /// non-orthogonality on single_building from 56 to 79 degrees.
  bool grade_to_surface_cells = false;
};

struct RefineLimits {
  int max_iterations = 200;         // refinement iterations (thesis §4.1.2)
  int max_shrink_iterations = 100;  // sphere-shrinking fixed point (§4.2.2)
  int smoothing_iterations = 0;     // smoothing passes per iteration (§4.2.4); 0 = off
  int stagnation_iterations = 25;   // stop when nothing improves this long
  /// Radius floor relative to the bounding-box diagonal; a sphere that would
  /// need a smaller radius marks its region as non-converging.
  double min_radius_relative = 1e-6;
  /// Refinement stops (not converged) before the surface would exceed this
  /// many triangles, so a region that cannot converge cannot exhaust memory.
  std::size_t max_triangles = 5'000'000;
};

/// Role of a patch in the wind case (issue 8). automatic: from the City4CFD
/// name and the flow direction (the side facing the flow is the inlet, the
/// opposite side the outlet, other sides and Top slip; Terrain, Water,
/// Vegetation rough walls; Buildings* smooth walls).
enum class WindRole { automatic, inlet, outlet, slip, symmetry, rough_wall, smooth_wall };

struct WindPatchParams {
  WindRole role = WindRole::automatic;
  /// Aerodynamic roughness length z0 of a rough wall (m); 0 = the wind
  /// section's roughness_length.
  double roughness_length = 0.0;
};

/// The steady RANS wind case written next to the mesh (issue 8).
struct WindParams {
  bool enabled = false;                 // write it (same as `mesh --wind-case`)
  Vec3 flow_direction{1.0, 0.0, 0.0};   // horizontal, any length: use flow_unit()
  double reference_speed = 10.0;        // m/s at reference_height (inlet ABL profile)
  double reference_height = 10.0;       // m above the terrain
  double roughness_length = 0.1;        // z0 (m): inlet profile, and rough walls by default
  double kinematic_viscosity = 1.5e-5;  // nu of air (m^2/s)
  int iterations = 500;                 // simpleFoam iterations (endTime)
  int processors = 1;                   // decomposeParDict numberOfSubdomains
  /// By patch name or glob pattern, the same matching rule as
  /// CaseConfig::patches; each entry complete.
  std::map<std::string, WindPatchParams> patches;

  /// Entry for a patch (exact name, else most specific pattern), else the
  /// default entry (role automatic, roughness from the section).
  const WindPatchParams& params_for(const std::string& patch) const;
  /// Roughness length z0 that applies to a patch.
  double roughness_for(const std::string& patch) const;
  /// flow_direction normalised.
  Vec3 flow_unit() const { return normalized(flow_direction); }
};

/// Whether `mesh` first assembles its input into a valid domain (issue 5):
/// automatic when the input is recognised as City4CFD's raw output (it has
/// exactly coincident faces: a building bottom on the terrain, a shared
/// partition wall), which no valid domain has.
enum class AssemblyMode { automatic, on, off };

struct AssemblyParams {
  AssemblyMode mode = AssemblyMode::automatic;
  /// Leave out buildings that cannot be joined (each one named), instead of
  /// refusing the input.
  bool skip_bad_buildings = false;
  /// Collapse edges shorter than this fraction of the bounding-box diagonal
  /// where that moves no patch boundary, sharp edge or corner; 0 = none.
  double collapse_edges_relative = 1e-4;
  /// Close open loops (gaps) of at most this many edges that are planar;
  /// 0 = none.
  int close_holes_max_edges = 64;
  /// Geometric tolerance in input units (metres for City4CFD): details of
  /// the assembled domain below it are snapped away (vertices closer than it
  /// merge, a vertex this close to an edge joins it); 0 = off. City4CFD's
  /// LoD1.2 footprints are accurate to ~10 cm.
  double snap_tolerance = 0.1;
  /// Touching buildings whose Boolean result would be non-manifold are
  /// offset outward by this (input units) and retried; 0 = never
  /// (AssembleOptions::touch_offset).
  double touch_offset = 1e-3;
  /// A building still not a closed solid after its gaps are closed has its
  /// points closer than this merged (input units); 0 = never
  /// (AssembleOptions::building_merge_tolerance).
  double building_merge_tolerance = 0.01;
};

struct CaseConfig {
  std::vector<std::filesystem::path> inputs;  // files or folders, resolved against the case dir
  double merge_tolerance = 0.0;               // vertex merging across files (0 = exact)
  StlAxes stl_axes = StlAxes::z_up;           // STL up axis (City4CFD's STL is y up)
  PatchParams patch_defaults;
  /// Overrides by patch name or glob pattern ('*' any run, '?' one character,
  /// e.g. "Buildings*"). Each entry is complete: keys it does not set were
  /// filled from patch_defaults when the case file was read.
  std::map<std::string, PatchParams> patches;
  double lipschitz = 0.5;            // L in [0,1) (thesis §3.2.3 C3)
  double deep_coverage_alpha = 0.1;  // α in (0,1) (thesis §3.2.3 C4)
  RefineLimits limits;
  InteriorParams interior;
  std::uint64_t random_seed = 1;
  int threads = 0;                  // 0 = all cores
  WindParams wind;                  // the wind case (issue 8)
  AssemblyParams assembly;          // raw City4CFD output into a domain (issue 5)
  std::filesystem::path case_dir;   // folder the case file was read from
  std::filesystem::path case_file;  // the case file itself; empty when built in code

  /// Parameters for a patch: an exact-name entry wins; else the matching glob
  /// pattern with the most literal (non-wildcard) characters, ties broken by
  /// the lexicographically first pattern; else patch_defaults.
  const PatchParams& params_for(const std::string& patch) const;
};

/// Glob match of a whole name: '*' matches any run (also empty), '?' exactly
/// one character; everything else literally (case-sensitive, like OpenFOAM).
bool glob_match(const std::string& pattern, const std::string& name);

/// True when the key contains a wildcard and so is a pattern, not a name.
bool is_glob_pattern(const std::string& key);

}  // namespace urbanvoro
