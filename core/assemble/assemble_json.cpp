#include "core/assemble/assemble_json.h"

namespace urbanvoro {
namespace {

nlohmann::json json_vec(const Vec3& p) {
  return nlohmann::json::array({p.x, p.y, p.z});
}

}  // namespace

nlohmann::json assembly_report_json(const AssembleResult& r) {
  const AssembleReport& rep = r.report;
  nlohmann::json j;
  j["valid"] = r.valid();
  j["triangles_in"] = rep.triangles_in;
  j["triangles_out"] = rep.triangles_out;
  j["points_merged"] = rep.points_merged;
  j["identical_copies_removed"] = rep.identical_copies_removed;
  j["coincident_pairs_removed"] = rep.coincident_pairs_removed;
  j["coincident_building_on_other_patch"] = rep.coincident_building_terrain;
  j["coincident_partition_walls"] = rep.coincident_building_building;
  j["intersecting_pairs_after_coincidences"] = rep.intersecting_pairs_after_coincidences;
  j["coplanar_overlaps_after_coincidences"] = rep.coplanar_overlaps_after_coincidences;
  j["intersections_resolved"] = rep.intersections_resolved;
  j["building_solids_united"] = rep.solids_united;
  j["building_clusters"] = rep.solid_clusters;
  j["touch_offset"] = {{"distance", rep.offset_distance},
                       {"buildings", rep.buildings_offset},
                       {"groups", rep.offset_groups},
                       {"scaled_not_mitered", rep.buildings_offset_scaled},
                       {"max_displacement", rep.offset_max_displacement},
                       {"building_ids", rep.offset_building_ids}};
  j["buildings_repaired"] = rep.buildings_repaired;
  j["sealed_pockets_filled"] = rep.sealed_pockets_filled;
  j["sealed_pocket_volume"] = rep.sealed_pocket_volume;
  j["buildings_in"] = rep.buildings_in;
  j["buildings_out"] = rep.buildings_out;
  j["buildings_skipped"] = rep.buildings_skipped;
  j["holes_closed"] = rep.holes_closed;
  j["hole_faces_added"] = rep.hole_faces_added;
  nlohmann::json holes = nlohmann::json::array();
  for (const auto& h : rep.holes)
    holes.push_back({{"where", h.where},
                     {"location", json_vec(h.location)},
                     {"edges", h.edges},
                     {"perimeter", h.perimeter},
                     {"extent", h.extent},
                     {"plane_deviation", h.plane_deviation},
                     {"closed", h.closed},
                     {"closed_as", h.closed_as},
                     {"what", h.what}});
  j["holes"] = holes;
  const GapReport& g = rep.gaps;
  nlohmann::json reverted = nlohmann::json::array();
  for (const auto& [b, why] : g.reverted) reverted.push_back({{"building", b}, {"why", why}});
  j["gaps_closed"] = {{"tolerance", g.tolerance},
                      {"margin", g.margin},
                      {"buildings_changed", g.buildings_changed},
                      {"vertices_moved", g.vertices_moved},
                      {"vertices_lowered", g.vertices_lowered},
                      {"vertices_in_contact", g.vertices_in_contact},
                      {"vertices_not_placed", g.vertices_unplaced},
                      {"vertices_kept_face_would_turn", g.vertices_kept},
                      {"vertices_kept_wall_would_tilt", g.vertices_kept_tilting},
                      {"max_displacement", g.max_displacement},
                      {"building_ids", g.building_ids},
                      {"buildings_kept_as_read", reverted}};
  const CollapseReport& c = rep.collapse;
  j["short_edges"] = {{"max_length", c.max_length},
                      {"candidates", c.candidates},
                      {"collapsed", c.collapsed},
                      {"kept_both_ends_on_features", c.kept_feature},
                      {"kept_would_bend_a_face", c.kept_geometry},
                      {"reverted", c.reverted},
                      {"volume_change", c.volume_change},
                      {"shortest_edge_before", c.shortest_edge_before},
                      {"shortest_edge_after", c.shortest_edge_after},
                      {"smallest_angle_deg_before", c.smallest_angle_deg_before},
                      {"smallest_angle_deg_after", c.smallest_angle_deg_after}};
  const SnapReport& sn = rep.snap;
  j["snap"] = {{"tolerance", sn.tolerance},
               {"applied", sn.applied},
               {"reverted", sn.reverted},
               {"vertex_groups", sn.clusters},
               {"vertices_merged", sn.vertices_merged},
               {"vertices_onto_edges", sn.vertices_onto_edges},
               {"faces_removed", sn.faces_removed},
               {"vertices_kept_in_place", sn.vertices_kept},
               {"rounds", sn.rounds},
               {"folds_prevented", sn.folds_prevented},
               {"folds_left", sn.folds_left},
               {"narrow_angles_prevented", sn.narrow_angles_prevented},
               {"narrow_angles_left", sn.narrow_angles_left},
               {"max_displacement", sn.max_displacement},
               {"volume_before", sn.volume_before},
               {"volume_after", sn.volume_after},
               {"note", sn.note}};
  j["volume_before"] =
      rep.volume_before_defined ? nlohmann::json(rep.volume_before) : nlohmann::json(nullptr);
  j["volume_after"] = r.valid() ? nlohmann::json(rep.volume_after) : nlohmann::json(nullptr);
  j["patches_in"] = rep.patch_names_in;
  nlohmann::json patches = nlohmann::json::array();
  if (r.valid())
    for (const auto& p : r.validation.domain.patches)
      if (p.faces > 0) patches.push_back({{"name", p.name}, {"faces", p.faces}, {"area", p.area}});
  j["patches_out"] = patches;
  j["notes"] = rep.notes;
  nlohmann::json probs = nlohmann::json::array();
  for (const auto& p : rep.problems)
    probs.push_back({{"building", p.building},
                     {"location", json_vec(p.location)},
                     {"bbox_min", json_vec(p.bbox.min)},
                     {"bbox_max", json_vec(p.bbox.max)},
                     {"faces", p.faces},
                     {"open_edges_as_read", p.open_edges},
                     {"intersecting_pairs", p.intersecting_pairs},
                     {"coplanar_overlaps", p.coplanar_overlaps},
                     {"non_manifold_edges", p.non_manifold_edges},
                     {"border_edges", p.border_edges},
                     {"partners", p.partners},
                     {"what", p.what},
                     {"skipped", p.skipped}});
  j["building_problems"] = probs;
  nlohmann::json diags = nlohmann::json::array();
  for (const auto& d : r.validation.diagnostics.items)
    diags.push_back({{"severity", to_string(d.severity)},
                     {"kind", d.kind},
                     {"count", d.count},
                     {"message", d.message}});
  j["validation"] = diags;
  return j;
}

}  // namespace urbanvoro
