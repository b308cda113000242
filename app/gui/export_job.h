#pragma once
// Export from the GUI: the CLI's `urbanvoro mesh` pipeline (run_mesh_job: the
// same stages and writers) on its own thread, with progress and cancel.
#include <atomic>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/pipeline/pipeline.h"
#include "core/util/progress.h"

namespace urbanvoro::gui {

/// "N cells, non-orthogonality max …, skewness max …, volume error …" from a report.json.
std::string report_headline(const nlohmann::json& report);

class ExportJob {
 public:
  struct Status {
    bool done = false;
    bool ok = false;            // files written
    std::string stage, detail;  // what runs now
    std::string error;          // why it failed (input invalid, cancelled, I/O, ...)
    std::string summary;        // the report's headline when done
    std::vector<std::filesystem::path> files;
  };

  explicit ExportJob(MeshJob job);
  ~ExportJob();  // cancels and waits for the stage in progress
  ExportJob(const ExportJob&) = delete;
  ExportJob& operator=(const ExportJob&) = delete;
  void cancel() { cancel_ = true; }
  Status status() const;

 private:
  class Sink;
  void run(MeshJob job);
  mutable std::mutex mutex_;
  Status status_;
  std::atomic<bool> cancel_{false};
  std::thread thread_;
};

}  // namespace urbanvoro::gui
