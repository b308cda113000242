#include "core/pipeline/report.h"

#include "core/config/case_file.h"

namespace urbanvoro {

using nlohmann::json;

namespace {

json vec(const Vec3& v) {
  return json::array({v.x, v.y, v.z});
}

json config_json(const CaseConfig& c) {
  return to_json(c);
}

}  // namespace

json make_report(const ReportData& d) {
  json r;
  r["stopped_after"] = d.stopped_after;

  json input;
  input["files"] = d.input_files;
  input["triangles"] = d.input_triangles;
  input["patches"] = json::object();
  for (const auto& [name, n] : d.input_patches) input["patches"][name] = n;
  if (d.domain) {
    input["validated_triangles"] = d.domain->surface.triangles.size();
    input["enclosed_volume"] = d.domain->enclosed_volume;
    input["area"] = d.domain->area;
    input["shells"] = d.domain->shell_count;
    input["origin"] = vec(d.domain->surface.origin);
  }
  r["input"] = input;

  if (d.refinement.ran) {
    const auto& f = d.refinement;
    json ref;
    ref["converged"] = f.converged;
    ref["stop_reason"] = f.stop_reason;
    ref["iterations"] = f.history.empty() ? 0 : f.history.back().iteration;
    ref["surface_triangles"] = f.surface_triangles;
    ref["uncovered_triangles"] = f.uncovered_triangles;
    ref["surface_enclosed_volume"] = f.surface_volume;
    if (d.domain && d.domain->enclosed_volume > 0)
      ref["volume_relative_to_input"] =
          (f.surface_volume - d.domain->enclosed_volume) / d.domain->enclosed_volume;
    ref["history"] = json::array();
    for (const auto& it : f.history)
      ref["history"].push_back({{"iteration", it.iteration},
                                {"triangles", it.triangles},
                                {"uncovered_triangles", it.uncovered_triangles},
                                {"covered_seeds", it.covered_seeds},
                                {"seconds", it.seconds}});
    ref["non_converging_regions"] = json::array();
    for (const auto& g : f.non_converging)
      ref["non_converging_regions"].push_back({{"triangles", g.triangles},
                                               {"center", vec(g.center)},
                                               {"patch", g.patch},
                                               {"limiting_condition", g.condition}});
    r["refinement"] = ref;
  } else {
    r["refinement"] = nullptr;
  }

  r["seeds"] = {{"surface", d.seeds_surface ? json(*d.seeds_surface) : json(nullptr)},
                {"interior", d.seeds_interior ? json(*d.seeds_interior) : json(nullptr)}};
  if (!d.seeds_extra.empty()) r["seeds"]["interior_sampling"] = d.seeds_extra;

  if (d.mesh) {
    const PolyMesh& m = *d.mesh;
    json mesh = {{"points", m.points.size()},
                 {"faces", m.face_count()},
                 {"internal_faces", m.internal_face_count()},
                 {"cells", m.cell_count}};
    mesh["boundary_faces"] = json::object();
    mesh["patch_types"] = json::object();
    for (const auto& p : m.patches) {
      mesh["boundary_faces"][p.name] = p.size;
      mesh["patch_types"][p.name] = p.type;
    }
    if (!d.voronoi_stats.empty()) mesh["voronoi"] = d.voronoi_stats;
    if (!d.skewness_repair_history.empty()) {
      json rounds = json::array();
      for (const auto& round : d.skewness_repair_history)
        rounds.push_back({{"faces_above_target", round.faces_above_target},
                          {"max_skewness", round.max_skewness}});
      mesh["skewness_repair_history"] = rounds;
    }
    // The short-edge pass (core/voronoi/short_edges.h) at the top level too.
    for (const auto& [key, from] :
         {std::pair<const char*, const char*>{"short_edges_collapsed", "short_edges_collapsed"},
          {"faces_removed", "short_edge_faces_removed"}})
      if (auto it = d.voronoi_stats.find(from); it != d.voronoi_stats.end())
        mesh[key] = static_cast<std::size_t>(it->second);
    r["mesh"] = mesh;
  } else {
    r["mesh"] = nullptr;
  }

  if (d.quality) {
    const auto& q = *d.quality;
    r["quality"] = {{"max_non_orthogonality_deg", q.max_non_orthogonality_deg},
                    {"mean_non_orthogonality_deg", q.mean_non_orthogonality_deg},
                    {"max_skewness", q.max_skewness},
                    {"min_cell_volume", q.min_cell_volume},
                    {"max_cell_volume", q.max_cell_volume},
                    {"max_neighbour_volume_ratio", q.max_neighbour_volume_ratio},
                    {"total_volume", q.total_volume},
                    {"neighbour_volume_ratio",
                     {{"surface_surface", q.max_neighbour_volume_ratio_surface_surface},
                      {"surface_interior", q.max_neighbour_volume_ratio_surface_interior},
                      {"interior_interior", q.max_neighbour_volume_ratio_interior_interior},
                      {"faces_above_4", q.faces_above_neighbour_volume_ratio_4},
                      {"faces_above_4_by_kind",
                       {{"surface_surface", q.faces_above_4_surface_surface},
                        {"surface_larger", q.faces_above_4_surface_larger},
                        {"interior_larger", q.faces_above_4_interior_larger},
                        {"interior_interior", q.faces_above_4_interior_interior}}},
                      {"max_at", vec(q.max_neighbour_volume_ratio_at +
                                     (d.mesh ? d.mesh->origin : Vec3{0, 0, 0}))}}},
                    {"min_face_area_relative", q.min_face_area_relative},
                    {"min_edge_length_relative", q.min_edge_length_relative},
                    {"tiny_faces", q.tiny_faces}};
  } else {
    r["quality"] = nullptr;
  }

  if (d.conformity) {
    const auto& c = *d.conformity;
    r["conformity"] = {{"volume_relative_error", c.volume_relative_error},
                       {"patch_area_relative_error", c.patch_area_relative_error},
                       {"hausdorff_relative", c.hausdorff_relative},
                       {"mesh_volume", c.mesh_volume},
                       {"surface_volume", c.surface_volume}};
    if (d.domain && d.domain->enclosed_volume > 0)
      r["conformity"]["volume_relative_error_to_input"] =
          std::abs(c.mesh_volume - d.domain->enclosed_volume) / d.domain->enclosed_volume;
  } else {
    r["conformity"] = nullptr;
  }

  // Issue 4's six stages always appear; null when the stage did not run.
  json timings = d.timings;
  for (const char* k : {"load", "refine", "seeds", "voronoi", "export", "total"})
    if (!timings.contains(k)) timings[k] = nullptr;
  r["timings_s"] = timings;
  r["peak_memory_mb"] = d.peak_memory_mb;
  r["config"] = d.config ? config_json(*d.config) : json(nullptr);
  return r;
}

}  // namespace urbanvoro
