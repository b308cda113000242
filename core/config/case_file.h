#pragma once
// Reading, validating and writing the case file (issue 2, "Case file").
//
// Layout (every key optional except "input"; assets/cases/default.json lists
// each with its default and meaning; keys beginning with "//" are comments
// and are ignored at any level):
//
//   input            string or array of strings: files or folders, relative
//                    to the case file's folder
//   merge_tolerance  number >= 0
//   stl_axes         "z_up" | "y_up"
//   patch_defaults   {sharp_angle_deg, max_triangle_area, boundary_type,
//                     boundary_name}
//   patches          {NAME or GLOB: same keys as patch_defaults}
//   refinement       {lipschitz, deep_coverage_alpha, max_iterations,
//                     max_shrink_iterations, smoothing_iterations,
//                     stagnation_iterations, min_radius_relative}
//   interior         {method, spacing, density, graded_iterations, growth}
//   random_seed      integer >= 0
//   threads          integer >= 0 (0 = all cores)
//   wind             {enabled, flow_direction, ..., patches} (issue 8)
//   assembly         {mode, skip_bad_buildings, collapse_edges_relative,
//                     close_holes_max_edges, snap_tolerance} (issue 5)
//
// Every mistake throws CaseError naming the JSON path (RFC 6901, e.g.
// "/patches/Buildings/sharp_angle_deg") and what is allowed there.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "core/config/case_config.h"

namespace urbanvoro {

/// Parses case-file text. Relative input paths are resolved against
/// `case_dir` (left relative when it is empty). Does not touch the file
/// system. Throws CaseError (syntax errors carry line:column).
CaseConfig parse_case_text(std::string_view json_text, const std::filesystem::path& case_dir);

/// Reads and parses a case file; inputs are resolved against its folder and
/// must exist. Throws CaseError (also when the file cannot be read).
CaseConfig load_case_file(const std::filesystem::path& path);

/// What `urbanvoro check|mesh INPUT|CASE.json` and the GUI's open dialog do
/// with a path: a .json file (any case) is a case file (load_case_file);
/// anything else is a surface or folder meshed with every default (its
/// existence is left to the reader, whose InputError names it).
CaseConfig load_case_or_input(const std::filesystem::path& path);

/// Checks every value of a configuration (also one built or edited in code,
/// e.g. by CLI overrides or the GUI) against the ranges the case file
/// allows. Throws CaseError with the JSON path of the first bad value.
void validate(const CaseConfig& config);

/// The effective configuration in case-file layout (no comments): parsing
/// it again gives the same configuration. The mesh report embeds it.
nlohmann::json to_json(const CaseConfig& config);

/// Largest number of surface triangles or interior sites a configuration
/// may imply before check_scale refuses it (memory would run out first).
constexpr double kMaxEstimatedElements = 1e8;

/// Checks what the configuration implies for a concrete domain, once it is
/// known (after validation): sizing, spacing or density that would need
/// more than kMaxEstimatedElements triangles or sites (a typo like spacing
/// 0.001 on a city block) throws CaseError naming the key and the smallest
/// value that fits, instead of running out of memory hours later.
/// `patch_area` maps each patch name to its area (input units squared).
void check_scale(const CaseConfig& config, const BoundingBox& bbox,
                 const std::map<std::string, double>& patch_area);

/// Warnings for entries of "patches" and "wind/patches" that match none of the given patch
/// names (a typo there would otherwise be silently ignored), each with the
/// closest patch name when there is one.
std::vector<std::string> unmatched_patch_keys(const CaseConfig& config,
                                              const std::vector<std::string>& patch_names);

/// Reader options that follow from a configuration.
ReadOptions read_options(const CaseConfig& config);

/// Accepted OpenFOAM boundary types for "boundary_type" ("" = by name).
const std::vector<std::string>& allowed_boundary_types();

}  // namespace urbanvoro
