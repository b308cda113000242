#include "app/gui/mesh_job.h"

#include <algorithm>
#include <cstdio>

#include "core/pipeline/pipeline.h"
#include "core/quality/quality.h"
#include "core/util/errors.h"

namespace urbanvoro::gui {

std::string BuiltMesh::summary() const {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "%zu cells from iteration %d%s; non-orthogonality max %.1f deg, skewness max "
                "%.2f, cell volume %.3g .. %.3g",
                mesh.cell_count, iteration, converged ? "" : " (not converged)",
                max_non_orthogonality_deg, max_skewness, min_cell_volume, max_cell_volume);
  return buf;
}

MeshBuildJob::MeshBuildJob(std::shared_ptr<const RefinementSnapshot> snapshot, CaseConfig config)
    : thread_([this, s = std::move(snapshot), c = std::move(config)]() mutable {
        run(std::move(s), std::move(c));
      }) {}

MeshBuildJob::~MeshBuildJob() {
  cancel_ = true;
  thread_.join();
}

MeshBuildJob::Status MeshBuildJob::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

void MeshBuildJob::set_stage(const char* stage, double fraction) {
  if (cancel_) throw Cancelled();
  std::lock_guard<std::mutex> lock(mutex_);
  status_.stage = stage;
  status_.fraction = fraction;
}

void MeshBuildJob::run(std::shared_ptr<const RefinementSnapshot> snapshot, CaseConfig config) {
  Status end;
  try {
    auto built = std::make_shared<BuiltMesh>();
    built->iteration = snapshot->report.iteration;
    built->converged = snapshot->converged;
    const RefinedSurface& surface = snapshot->surface;
    // The stages `mesh` runs (core/pipeline/pipeline.h), so that the preview
    // is the mesh an export of this iteration writes: vertex sites, grading
    // when the case asks, the skewness repair.
    Sites sites;
    sites.seed_pairs = snapshot->seed_pairs;
    set_stage("interior sites", -1);
    interior_stage(surface, sites, config, nullptr,
                   [&](double f) { set_stage("interior sites", f); });
    set_stage("Voronoi", -1);
    built->mesh = voronoi_stage(surface, sites, config, snapshot->converged, nullptr,
                                [&](double f, const char*) { set_stage("Voronoi", f); });
    built->interior_sites = sites.interior.size();  // with those the repair added
    set_stage("quality", -1);
    MeshGeometry g = compute_geometry(built->mesh);
    const QualityReport q = measure_quality(built->mesh, g);
    const PolyMesh& m = built->mesh;
    const std::size_t nc = m.cell_count;
    built->cell_non_orthogonality_deg.assign(nc, 0.0);
    built->cell_skewness.assign(nc, 0.0);
    auto worst = [](std::vector<double>& v, std::int32_t c, double x) {
      v[static_cast<std::size_t>(c)] = std::max(v[static_cast<std::size_t>(c)], x);
    };
    for (std::size_t f = 0; f < m.face_count(); ++f) {
      if (f < q.skewness.size()) worst(built->cell_skewness, m.owner[f], q.skewness[f]);
      if (f < m.internal_face_count()) {
        if (f < q.skewness.size()) worst(built->cell_skewness, m.neighbour[f], q.skewness[f]);
        if (f < q.non_orthogonality_deg.size()) {
          worst(built->cell_non_orthogonality_deg, m.owner[f], q.non_orthogonality_deg[f]);
          worst(built->cell_non_orthogonality_deg, m.neighbour[f], q.non_orthogonality_deg[f]);
        }
      }
    }
    built->max_non_orthogonality_deg = q.max_non_orthogonality_deg;
    built->max_skewness = q.max_skewness;
    built->min_cell_volume = q.min_cell_volume;
    built->max_cell_volume = q.max_cell_volume;
    built->cell_centre = std::move(g.cell_centre);
    built->cell_volume = std::move(g.cell_volume);
    built->slice_index = std::make_unique<SliceIndex>(built->mesh);
    end.ok = true;
    end.mesh = std::move(built);
  } catch (const Cancelled&) {
    end.error = "mesh build cancelled";
  } catch (const std::exception& e) {
    end.error = e.what();
    if (!snapshot->converged)
      end.error += " (iteration " + std::to_string(snapshot->report.iteration) +
                   " still has uncovered triangles: refine to convergence first)";
  }
  end.done = true;
  std::lock_guard<std::mutex> lock(mutex_);
  status_ = std::move(end);
}

}  // namespace urbanvoro::gui
