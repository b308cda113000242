#include "core/pipeline/assembly_stage.h"

namespace urbanvoro {

AssemblyDecision decide_assembly(const TriangleSoup& soup, const AssemblyParams& params) {
  AssemblyDecision d;
  const RawInputSigns signs =
      params.mode == AssemblyMode::off ? RawInputSigns{} : detect_raw_city4cfd(soup);
  d.coincident_faces = signs.coincident_faces;
  d.run =
      params.mode == AssemblyMode::on || (params.mode == AssemblyMode::automatic && signs.raw());
  d.mode = params.mode == AssemblyMode::off  ? "off"
           : params.mode == AssemblyMode::on ? "on"
                                             : "auto";
  d.reason = params.mode == AssemblyMode::off  ? "assembly mode \"off\" in the case file"
             : params.mode == AssemblyMode::on ? "assembly mode \"on\" in the case file"
             : signs.raw() ? "raw City4CFD output: " + std::to_string(signs.coincident_faces) +
                                 " faces coincide exactly with another (building bottoms on the "
                                 "terrain, shared partition walls)"
                           : "no coincident faces: not raw City4CFD output";
  return d;
}

AssembleOptions assemble_options(const CaseConfig& config) {
  const AssemblyParams& ap = config.assembly;
  AssembleOptions options;
  options.skip_bad_buildings = ap.skip_bad_buildings;
  options.collapse_edges_relative = ap.collapse_edges_relative;
  options.close_holes_max_edges = ap.close_holes_max_edges;
  options.snap_tolerance = ap.snap_tolerance;
  options.touch_offset = ap.touch_offset;
  options.building_merge_tolerance = ap.building_merge_tolerance;
  // The collapse must not remove an edge the refiner would protect (§4.1.1).
  options.sharp_angle_deg = config.patch_defaults.sharp_angle_deg;
  return options;
}

Diagnostic assembly_failure_diagnostic(const AssembleResult& result) {
  Diagnostic d;
  d.kind = "assembly_failed";
  d.message =
      "the input looks like raw City4CFD output but could not be assembled into a "
      "valid domain (`urbanvoro assemble --report R.json` gives the details; "
      "\"assembly\": {\"skip_bad_buildings\": true} leaves out the buildings "
      "named here)";
  for (const auto& n : result.report.notes) d.message += "; " + n;
  d.count = result.report.problems.size();
  for (const auto& p : result.report.problems) {
    if (d.where.size() >= 20) break;
    DiagnosticLocation w;
    w.has_point = true;
    w.point = p.location;
    w.detail = "building " + std::to_string(p.building) + ": " + p.what;
    d.where.push_back(w);
  }
  return d;
}

}  // namespace urbanvoro
