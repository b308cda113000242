#include "core/pipeline/pipeline.h"

#include <sys/resource.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>

#include "core/assemble/assemble.h"
#include "core/assemble/assemble_json.h"
#include "core/config/case_file.h"
#include "core/export/surface_distance.h"
#include "core/export/surface_writers.h"
#include "core/export/vtk_writer.h"
#include "core/io/read.h"
#include "core/pipeline/assembly_stage.h"
#include "core/pipeline/report.h"
#include "core/quality/quality.h"
#include "core/refine/refiner.h"
#include "core/util/atomic_file.h"
#include "core/util/errors.h"
#include "core/windcase/wind_case.h"

namespace urbanvoro {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void check_cancel(const MeshJob& job) {
  if (job.cancel && job.cancel->load()) throw Cancelled();
}

// Stage bookkeeping: progress begin/end and the timing entry.
class StageScope {
 public:
  StageScope(const MeshJob& job, StageTimings& timings, const char* name)
      : job_(job), timings_(timings), name_(name), t0_(Clock::now()) {
    check_cancel(job_);
    if (job_.progress) job_.progress->stage_begin(name_);
  }
  void progress(double fraction, std::string_view detail) {
    if (job_.progress) job_.progress->stage_progress(fraction, detail);
  }
  void done() {
    const double s = seconds_since(t0_);
    timings_.seconds[name_] += s;
    if (job_.progress) job_.progress->stage_end(name_, s);
  }

 private:
  const MeshJob& job_;
  StageTimings& timings_;
  const char* name_;
  Clock::time_point t0_;
};

std::map<std::string, double> voronoi_stats_map(const VoronoiStats& s) {
  return {{"sites", double(s.sites)},
          {"inside_sites", double(s.inside_sites)},
          {"delaunay_cells", double(s.delaunay_cells)},
          {"voronoi_vertices", double(s.voronoi_vertices)},
          {"snapped_to_surface_vertex", double(s.snapped_to_surface_vertex)},
          {"cospherical_merges", double(s.cospherical_merges)},
          {"snap_conflicts", double(s.snap_conflicts)},
          {"vanished_faces", double(s.vanished_faces)},
          {"foreign_boundary_faces", double(s.foreign_boundary_faces)},
          {"pinched_faces", double(s.pinched_faces)},
          {"short_edges", double(s.short_edges)},
          {"tiny_faces", double(s.tiny_faces)},
          // The short-edge pass (core/voronoi/short_edges.h).
          {"short_edge_threshold_relative", kShortEdgeRelative},
          {"short_edges_below_threshold", double(s.short_edge_cleanup.edges_below_threshold)},
          {"short_edges_collapsed", double(s.short_edge_cleanup.edges_collapsed)},
          {"short_edges_kept", double(s.short_edge_cleanup.edges_kept)},
          {"short_edge_points_merged", double(s.short_edge_cleanup.points_merged)},
          {"short_edge_faces_removed", double(s.short_edge_cleanup.faces_removed)},
          {"short_edge_seconds", s.short_edge_cleanup.seconds},
          {"delaunay_seconds", s.delaunay_seconds},
          {"dual_seconds", s.dual_seconds},
          // The last build (after the skewness repair's rounds): on the kept
          // triangulation, with these many sites inserted and removed.
          {"reused_triangulation", s.reused_triangulation ? 1.0 : 0.0},
          {"inserted_sites", double(s.inserted_sites)},
          {"removed_sites", double(s.removed_sites)}};
}

// Per-cell arrays for ParaView: volume, the worst non-orthogonality of the
// cell's internal faces, its face count and how far its centroid is from the
// surface (grading, thesis §4.3).
std::vector<VtkCellArray> mesh_cell_arrays(const PolyMesh& mesh,
                                           const std::vector<double>& cell_volume,
                                           const std::vector<Vec3>& cell_centre,
                                           const std::vector<double>& face_non_orthogonality,
                                           const RefinedSurface& surface) {
  const std::size_t nc = mesh.cell_count;
  std::vector<double> non_orth(nc, 0.0), faces(nc, 0.0);
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    faces[mesh.owner[f]] += 1;
    if (f < mesh.internal_face_count()) {
      faces[mesh.neighbour[f]] += 1;
      if (f < face_non_orthogonality.size()) {
        const double a = face_non_orthogonality[f];
        non_orth[mesh.owner[f]] = std::max(non_orth[mesh.owner[f]], a);
        non_orth[mesh.neighbour[f]] = std::max(non_orth[mesh.neighbour[f]], a);
      }
    }
  }
  std::vector<VtkCellArray> arrays{{"volume", cell_volume}, {"faces_per_cell", faces}};
  if (!face_non_orthogonality.empty()) arrays.push_back({"non_orthogonality_max_deg", non_orth});
  arrays.push_back({"distance_to_surface", distance_to_surface(surface, cell_centre)});
  return arrays;
}

}  // namespace

TriangleSoup load_stage(const CaseConfig& config) {
  if (config.inputs.empty()) throw CaseError("/input", "no input file given");
  return read_surface(config.inputs, read_options(config));
}

VoronoiOptions voronoi_options(const CaseConfig& config,
                               const std::vector<std::string>& patch_names) {
  VoronoiOptions options;
  options.threads = config.threads;
  for (const auto& name : patch_names) {
    const BoundaryNaming n = boundary_naming(config, name);
    options.patch_overrides[name] = PatchOverride{n.type, n.name};
  }
  return options;
}

void interior_stage(const RefinedSurface& surface, Sites& sites, const CaseConfig& config,
                    InteriorStats* stats, const ProgressCallback& progress) {
  sites.interior = sample_interior(surface, sites.seed_pairs, config.interior, config.random_seed,
                                   InteriorTuning{}, stats, progress, &sites.interior_vertex);
}

PolyMesh voronoi_stage(const RefinedSurface& surface, Sites& sites, const CaseConfig& config,
                       bool converged, VoronoiStageStats* stats,
                       const std::function<void(double, const char*)>& progress) {
  VoronoiStageStats local;
  VoronoiStageStats& st = stats ? *stats : local;
  const VoronoiOptions options = voronoi_options(config, surface.patch_names);
  auto report = [&](double f, const char* what) {
    if (progress) progress(f, what);
  };
  // Interior sites matched to the surface cells, then Lloyd-smoothed
  // (core/voronoi/interior_grading.h): 2 more builds, for cell volumes that
  // change gradually (issue 4); only when the case file asks
  // (interior.grade_to_surface_cells, see case_config.h for why it is off by
  // default). Not on an unconverged surface: its mesh is usually refused, and
  // there the builds tripled the stage's time for nothing (fandisk at a radius
  // floor of 3e-5: 9 -> 27 s).
  const bool grade = converged && config.interior.grade_to_surface_cells;
  if (grade)
    grade_interior_sites(surface, sites, config.interior, config.random_seed, options,
                         InteriorGradingOptions{}, &st.grading,
                         [&](double f) { report(0.5 * f, "grading interior sites"); });
  // With the skewness repair (core/voronoi/skewness_repair.h): it may add and
  // remove interior sites, never seeds.
  return build_voronoi_repaired(surface, sites, options, SkewnessRepairOptions{}, &st.voronoi,
                                &st.repair,
                                [&](double f) { report(grade ? 0.5 + 0.5 * f : f, ""); });
}

MeshOutcome run_mesh_job(const MeshJob& job) {
  const auto t_total = Clock::now();
  MeshOutcome outcome;
  StageTimings timings;
  ReportData data;
  data.config = &job.config;
  data.stopped_after = job.stop_after == StopAfter::refine  ? "refine"
                       : job.stop_after == StopAfter::seeds ? "seeds"
                                                            : "mesh";

  // Thread count for every TBB loop of the run (0 = all cores).
  std::optional<tbb::global_control> threads;
  if (job.config.threads > 0)
    threads.emplace(tbb::global_control::max_allowed_parallelism,
                    static_cast<std::size_t>(job.config.threads));

  // Output problems (a file where the folder should be, no permission)
  // surface before any work is done.
  StagingDirectory staging(job.output_dir);

  // --- load
  TriangleSoup soup;
  {
    StageScope stage(job, timings, "load");
    soup = load_stage(job.config);
    stage.done();
  }
  data.input_files = soup.source_files;
  data.input_triangles = soup.triangles.size();
  for (const auto& name : soup.patch_names) data.input_patches[name] = 0;
  for (auto p : soup.triangle_patch) ++data.input_patches[soup.patch_names[p]];

  // --- assemble (issue 5): City4CFD's raw output into a valid domain
  nlohmann::json assembly_json;
  std::optional<ValidationResult> assembled;
  {
    const AssemblyDecision decision = decide_assembly(soup, job.config.assembly);
    const bool run = decision.run;
    const std::string& reason = decision.reason;
    assembly_json = {{"ran", run},
                     {"mode", decision.mode},
                     {"reason", reason},
                     {"coincident_faces", decision.coincident_faces}};
    if (run) {
      StageScope stage(job, timings, "assemble");
      if (job.progress) job.progress->note("assembling the input first (" + reason + ")");
      AssembleResult r = assemble(std::move(soup), assemble_options(job.config));
      stage.done();
      assembly_json.update(assembly_report_json(r));
      if (job.progress)
        for (const auto& n : r.report.notes) job.progress->note("assembly: " + n);
      if (!r.valid()) {
        // What assembly could not repair, per building, before what
        // validation says about the assembled surface.
        outcome.diagnostics.items.push_back(assembly_failure_diagnostic(r));
        for (auto& item : r.validation.diagnostics.items) outcome.diagnostics.items.push_back(item);
        outcome.input_valid = false;
        return outcome;
      }
      if (job.progress)
        job.progress->note("assembly: valid domain of " + std::to_string(r.report.triangles_out) +
                           " triangles, fluid volume " + std::to_string(r.report.volume_after));
      assembled = std::move(r.validation);
    }
  }

  // --- validate
  Domain domain;
  {
    StageScope stage(job, timings, "validate");
    // Assembly ends with the validation of its result.
    ValidationResult result = assembled ? std::move(*assembled) : validate(std::move(soup));
    stage.done();
    outcome.diagnostics = result.diagnostics;
    if (!result.valid()) {
      outcome.input_valid = false;
      return outcome;
    }
    domain = std::move(result.domain);
  }
  outcome.input_valid = true;
  data.domain = &domain;
  if (job.progress)
    for (const auto& w : unmatched_patch_keys(job.config, domain.surface.patch_names))
      job.progress->note("warning: " + w);
  {
    // Sizing that cannot fit in memory is a case error (exit 2) now, with the
    // key to change, rather than an out-of-memory kill an hour into refinement.
    std::map<std::string, double> patch_area;
    for (const auto& p : domain.patches) patch_area[p.name] = p.area;
    check_scale(job.config, domain.bbox, patch_area);
  }

  // --- refine
  Refiner refiner(domain, job.config);
  {
    StageScope stage(job, timings, "refine");
    refiner.run(job.config.limits.max_iterations, job.cancel, [&](const IterationReport& r) {
      stage.progress(-1.0, "iteration " + std::to_string(r.iteration) + ": " +
                               std::to_string(r.uncovered_triangles) + " uncovered of " +
                               std::to_string(r.triangles) + " triangles");
    });
    stage.done();
  }
  const auto snapshot = refiner.snapshot();
  const RefinedSurface& surface = snapshot->surface;
  data.refinement.ran = true;
  data.refinement.converged = refiner.converged();
  data.refinement.stop_reason = refiner.stop_reason();
  data.refinement.surface_triangles = surface.triangles.size();
  data.refinement.uncovered_triangles = snapshot->uncovered_triangles.size();
  for (const auto& r : refiner.history())
    data.refinement.history.push_back(
        {r.iteration, r.triangles, r.uncovered_triangles, r.covered_seeds, r.seconds});
  for (const auto& region : snapshot->non_converging) {
    ReportData::Region out;
    out.triangles = region.triangles;
    out.center = region.center + surface.origin;
    out.patch = region.patch < surface.patch_names.size() ? surface.patch_names[region.patch] : "";
    out.condition = to_string(region.condition);
    data.refinement.non_converging.push_back(out);
  }
  data.refinement.surface_volume = enclosed_volume(surface.vertices, surface.triangles);
  outcome.converged = data.refinement.converged;
  if (!outcome.converged && job.progress)
    job.progress->note(
        "warning: refinement did not converge (" + data.refinement.stop_reason +
        "): " + std::to_string(data.refinement.uncovered_triangles) + " uncovered triangles in " +
        std::to_string(data.refinement.non_converging.size()) + " regions; the report lists them");

  Sites sites;
  sites.seed_pairs = snapshot->seed_pairs;
  data.seeds_surface = sites.seed_pairs.size() * 2;  // inside and outside of each pair
  std::vector<std::string> conditions;
  conditions.reserve(snapshot->condition.size());
  for (auto c : snapshot->condition) conditions.push_back(to_string(c));

  auto write_refinement_outputs = [&] {
    write_surface_obj(surface, staging.file("refined_surface.obj"));
    write_spheres_csv(surface, conditions, staging.file("spheres.csv"));
    write_seed_pairs_csv(surface, sites.seed_pairs, staging.file("seed_pairs.csv"));
    outcome.files.insert(outcome.files.end(),
                         {"refined_surface.obj", "spheres.csv", "seed_pairs.csv"});
  };

  std::vector<std::string> wind_notes;  // what prepare_wind_mesh changed (issue 8)
  nlohmann::json mesh_error;            // why no polyMesh was written (unconverged input)
  auto finish = [&] {
    timings.seconds["total"] = seconds_since(t_total);
    data.timings = timings.seconds;
    data.peak_memory_mb = peak_memory_mb();
    outcome.report = make_report(data);
    outcome.report["assembly"] = assembly_json;
    if (!wind_notes.empty() || job.config.wind.enabled)
      outcome.report["wind_case"] = {{"enabled", job.config.wind.enabled}, {"notes", wind_notes}};
    if (!mesh_error.is_null()) outcome.report["mesh_error"] = mesh_error;
    write_file_atomic(staging.file("report.json"), outcome.report.dump(2) + "\n");
    outcome.files.push_back("report.json");
    check_cancel(job);
    staging.commit();
    return outcome;
  };

  if (job.stop_after == StopAfter::refine) {
    StageScope stage(job, timings, "export");
    write_refinement_outputs();
    stage.done();
    return finish();
  }

  // --- interior seeds (thesis §4.3)
  {
    StageScope stage(job, timings, "seeds");
    InteriorStats interior_stats;
    interior_stage(surface, sites, job.config, &interior_stats, [&](double f) {
      check_cancel(job);
      stage.progress(f, "");
    });
    data.seeds_extra = {{"candidates", double(interior_stats.candidates)},
                        {"rejected_outside_domain", double(interior_stats.rejected_outside_domain)},
                        {"rejected_in_sphere", double(interior_stats.rejected_in_sphere)},
                        {"rejected_too_close", double(interior_stats.rejected_too_close)},
                        {"transition_sites", double(interior_stats.transition_sites)},
                        {"lattice_sites", double(interior_stats.lattice_sites)},
                        {"vertex_sites", double(interior_stats.vertex_sites)},
                        {"vertex_sites_rejected", double(interior_stats.vertex_sites_rejected)},
                        {"surface_spacing_min", interior_stats.surface_spacing_min},
                        {"far_spacing", interior_stats.far_spacing}};
    stage.done();
  }
  data.seeds_interior = sites.interior.size();
  if (job.stop_after == StopAfter::seeds) {
    StageScope stage(job, timings, "export");
    write_refinement_outputs();
    write_sites_csv(surface, sites, staging.file("sites.csv"));
    outcome.files.push_back("sites.csv");
    stage.done();
    return finish();
  }

  // --- Voronoi (thesis §5.1.3)
  std::map<std::string, std::string> mesh_patch_of;
  for (const auto& name : surface.patch_names)
    mesh_patch_of[name] = boundary_naming(job.config, name).name;
  // Where refinement did not converge the seeds of uncovered triangles are
  // missing or covered, and the dual there can be degenerate (plc/u.off:
  // faces of zero area; Delft LoD1.2 at its triangle cap: an inside seed
  // outside the hull of the outside ones). Such a mesh is never written: the
  // report and the refinement outputs say where, and the user is told what
  // to change. (A converged surface that gives an invalid mesh is a bug: the
  // writer refuses it, and build_voronoi's own errors stay internal errors.)
  auto refuse_unconverged = [&](const std::string& what, const std::vector<std::string>& problems) {
    const std::string advice =
        "refinement did not converge (" + std::to_string(data.refinement.uncovered_triangles) +
        " uncovered triangles in " + std::to_string(data.refinement.non_converging.size()) +
        " regions, listed in report.json under refinement), and the Voronoi mesh of the "
        "unconverged surface " +
        what + " (" + problems.front() +
        "); no polyMesh was written. Let refinement converge: raise "
        "refinement.max_iterations in a case file, or give the patches around those regions "
        "another max_triangle_area";
    mesh_error = {{"problems", problems}, {"advice", advice}};
    {
      StageScope stage(job, timings, "export");
      write_refinement_outputs();
      stage.done();
    }
    finish();
    // No JSON path: the parameters are fine in themselves, only not for
    // this surface; the advice names the keys to change.
    throw CaseError("", advice + " (see " + (job.output_dir / "report.json").string() + ")");
  };
  VoronoiStageStats stage_stats;
  const VoronoiStats& voronoi_stats = stage_stats.voronoi;
  const SkewnessRepairStats& repair_stats = stage_stats.repair;
  const InteriorGradingStats& grading_stats = stage_stats.grading;
  PolyMesh mesh;
  {
    StageScope stage(job, timings, "voronoi");
    try {
      mesh = voronoi_stage(surface, sites, job.config, outcome.converged, &stage_stats,
                           [&](double f, const char* what) {
                             check_cancel(job);
                             stage.progress(f, what);
                           });
    } catch (const VoronoiError& e) {
      if (outcome.converged) throw;
      refuse_unconverged("cannot be built", {e.what()});
    }
    stage.done();
  }
  // The wind case may split a `Sides` patch and set patch types (issue 8);
  // it reorders boundary faces, so it comes before quality and export.
  if (job.config.wind.enabled) wind_notes = prepare_wind_mesh(mesh, job.config.wind);
  data.mesh = &mesh;
  data.voronoi_stats = voronoi_stats_map(voronoi_stats);
  data.voronoi_stats["skewness_repair_rounds"] = repair_stats.rounds;
  for (const auto& round : repair_stats.history)
    data.skewness_repair_history.push_back({round.faces_above, round.max_skewness});
  data.voronoi_stats["skewness_repair_added_sites"] = double(repair_stats.added_sites);
  data.voronoi_stats["skewness_repair_removed_sites"] = double(repair_stats.removed_sites);
  data.voronoi_stats["skewness_repair_vertex_sites"] = double(repair_stats.added_vertex_sites);
  data.voronoi_stats["skewness_before_repair"] = repair_stats.initial_max_skewness;
  data.voronoi_stats["faces_above_repair_target_before"] = double(repair_stats.initial_faces_above);
  data.voronoi_stats["faces_above_repair_target_after"] = double(repair_stats.final_faces_above);
  data.voronoi_stats["interior_grading_builds"] = double(grading_stats.voronoi_builds);
  data.voronoi_stats["interior_sites_before_grading"] = double(grading_stats.sites_before);
  data.voronoi_stats["interior_grading_lloyd_moves"] = double(grading_stats.lloyd_moves);
  data.seeds_interior = sites.interior.size();

  // --- quality and conformity
  std::vector<double> cell_volume;
  std::vector<Vec3> cell_centre;
  std::vector<double> face_non_orthogonality;
  {
    StageScope stage(job, timings, "quality");
    MeshGeometry geometry = compute_geometry(mesh);
    QualityReport quality = measure_quality(mesh, geometry);
    data.conformity = measure_conformity(mesh, surface, mesh_patch_of);
    stage.done();
    // The report keeps the scalars; the per-face arrays are not carried along.
    face_non_orthogonality = std::move(quality.non_orthogonality_deg);
    std::vector<double>().swap(quality.skewness);
    data.quality = std::move(quality);
    cell_volume = std::move(geometry.cell_volume);
    cell_centre = std::move(geometry.cell_centre);
  }

  // See refuse_unconverged above.
  if (!outcome.converged) {
    const std::vector<std::string> problems = polymesh_problems(mesh);
    if (!problems.empty()) refuse_unconverged("is not a valid polyMesh", problems);
  }

  // --- export
  {
    StageScope stage(job, timings, "export");
    write_polymesh(mesh, staging.path(), job.format);
    write_foam_system_files(staging.path());
    outcome.files.insert(
        outcome.files.end(),
        {"constant/polyMesh/points", "constant/polyMesh/faces", "constant/polyMesh/owner",
         "constant/polyMesh/neighbour", "constant/polyMesh/boundary", "system/controlDict",
         "system/fvSchemes", "system/fvSolution"});
    if (job.config.wind.enabled) {
      // Replaces the minimal system/ files with the simpleFoam ones.
      write_wind_case(staging.path(), wind_case_inputs(mesh, job.config.wind));
      for (const auto& f : wind_case_file_names())
        if (std::find(outcome.files.begin(), outcome.files.end(), f) == outcome.files.end())
          outcome.files.push_back(f);
    }
    write_refinement_outputs();
    if (job.write_vtk) {
      write_vtu(mesh,
                mesh_cell_arrays(mesh, cell_volume, cell_centre, face_non_orthogonality, surface),
                staging.file("mesh.vtu"),
                job.format == FoamFormat::binary ? VtkEncoding::base64 : VtkEncoding::ascii);
      outcome.files.push_back("mesh.vtu");
    }
    stage.done();
  }
  return finish();
}

}  // namespace urbanvoro
