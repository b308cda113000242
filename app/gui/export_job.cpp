#include "app/gui/export_job.h"

#include "core/util/errors.h"

namespace urbanvoro::gui {

// The report's figures a user checks first (report.json has them all).
std::string report_headline(const nlohmann::json& r) {
  std::string s;
  char buf[256];
  if (r.contains("mesh") && r["mesh"].is_object()) {
    std::snprintf(buf, sizeof buf, ": %zu cells", r["mesh"].value("cells", std::size_t{0}));
    s += buf;
  }
  if (r.contains("quality") && r["quality"].is_object()) {
    const auto& q = r["quality"];
    std::snprintf(buf, sizeof buf, ", non-orthogonality max %.1f deg, skewness max %.2f",
                  q.value("max_non_orthogonality_deg", 0.0), q.value("max_skewness", 0.0));
    s += buf;
  }
  if (r.contains("conformity") && r["conformity"].is_object()) {
    std::snprintf(buf, sizeof buf, ", volume error %.2g",
                  r["conformity"].value("volume_relative_error", 0.0));
    s += buf;
  }
  return s;
}

class ExportJob::Sink final : public ProgressSink {
 public:
  explicit Sink(ExportJob& job) : job_(job) {}
  void stage_begin(std::string_view stage) override {
    std::lock_guard<std::mutex> lock(job_.mutex_);
    job_.status_.stage = stage;
    job_.status_.detail.clear();
  }
  void stage_progress(double, std::string_view detail) override {
    std::lock_guard<std::mutex> lock(job_.mutex_);
    job_.status_.detail = detail;
  }
  void stage_end(std::string_view, double) override {}
  void note(std::string_view) override {}

 private:
  ExportJob& job_;
};

ExportJob::ExportJob(MeshJob job)
    : thread_([this, j = std::move(job)]() mutable { run(std::move(j)); }) {}

ExportJob::~ExportJob() {
  cancel_ = true;
  thread_.join();
}

ExportJob::Status ExportJob::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

void ExportJob::run(MeshJob job) {
  Sink sink(*this);
  job.cancel = &cancel_;
  job.progress = &sink;
  Status end;
  try {
    MeshOutcome out = run_mesh_job(job);
    if (!out.input_valid) {
      end.error = "the input is invalid; nothing was written (see Diagnostics)";
    } else {
      end.ok = true;
      end.files = out.files;
      end.summary =
          std::to_string(out.files.size()) + " files in " + job.output_dir.string() +
          report_headline(out.report) +
          (job.config.wind.enabled ? "; simpleFoam wind case: run `simpleFoam` there" : "") +
          (out.converged ? "" : " (refinement did not converge: see report.json)");
    }
  } catch (const Cancelled&) {
    end.error = "export cancelled; nothing was written";
  } catch (const std::exception& e) {
    end.error = e.what();
  }
  end.done = true;
  std::lock_guard<std::mutex> lock(mutex_);
  status_ = std::move(end);
}

}  // namespace urbanvoro::gui
