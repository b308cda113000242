// `urbanvoro mesh INPUT|CASE.json -o OUTDIR`: the whole pipeline (issue 4).
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>

#include "app/cli/commands.h"
#include "core/config/case_file.h"
#include "core/pipeline/pipeline.h"
#include "core/util/atomic_file.h"
#include "core/util/errors.h"
#include "core/util/progress.h"

namespace urbanvoro::cli {
namespace {

struct MeshArgs {
  std::string input;
  std::string output;
  bool vtk = false;
  bool wind_case = false;
  bool binary = false;
  std::string stop_after;
  int threads = -1;
  double snap_tolerance = -1;  // < 0: the case file's (assembly.snap_tolerance)
  bool quiet = false;
};

std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) {
  g_interrupted.store(true);
}

bool is_case_file(const std::string& input) {
  const std::string ext = std::filesystem::path(input).extension().string();
  return ext == ".json" || ext == ".JSON";
}

void print_diagnostics(const Diagnostics& diagnostics, std::ostream& out) {
  for (const auto& d : diagnostics.items) {
    out << to_string(d.severity) << ": " << d.kind << ": " << d.message;
    if (d.count > 1) out << " (" << d.count << " instances)";
    out << "\n";
    for (const auto& w : d.where) {
      out << "    at";
      if (!w.source.empty()) out << " " << w.source;
      if (w.face >= 0) out << " face " << w.face;
      if (w.other_face >= 0) out << " and face " << w.other_face;
      if (!w.patch.empty()) out << " [" << w.patch << "]";
      if (w.has_point) out << " (" << w.point.x << " " << w.point.y << " " << w.point.z << ")";
      if (!w.detail.empty()) out << ": " << w.detail;
      out << "\n";
    }
    if (d.count > d.where.size() && !d.where.empty())
      out << "    ... and " << (d.count - d.where.size()) << " more\n";
  }
}

int run_mesh(const MeshArgs& args) {
  MeshJob job;
  if (is_case_file(args.input)) {
    job.config = load_case_file(args.input);
  } else {
    job.config.inputs = {args.input};
    job.config.case_dir = std::filesystem::path(args.input).parent_path();
  }
  if (args.threads >= 0) job.config.threads = args.threads;
  if (args.snap_tolerance >= 0) job.config.assembly.snap_tolerance = args.snap_tolerance;
  validate(job.config);
  job.output_dir = args.output;
  job.write_vtk = args.vtk;
  if (args.wind_case) job.config.wind.enabled = true;
  job.format = args.binary ? FoamFormat::binary : FoamFormat::ascii;
  job.stop_after = args.stop_after == "refine"  ? StopAfter::refine
                   : args.stop_after == "seeds" ? StopAfter::seeds
                                                : StopAfter::mesh;

  std::unique_ptr<ProgressSink> progress;
  if (args.quiet)
    progress = std::make_unique<NullProgress>();
  else
    progress = std::make_unique<ConsoleProgress>(stdout, ::isatty(::fileno(stdout)) == 1);
  job.progress = progress.get();
  // Ctrl-C stops at the next check and leaves OUTDIR as it was.
  g_interrupted.store(false);
  job.cancel = &g_interrupted;
  auto previous = std::signal(SIGINT, on_interrupt);

  MeshOutcome outcome;
  try {
    outcome = run_mesh_job(job);
  } catch (const Cancelled&) {
    std::signal(SIGINT, previous);
    std::cerr << "error: interrupted; nothing was written to " << args.output << "\n";
    return kExitInternal;
  } catch (const OutputError& e) {
    std::signal(SIGINT, previous);
    std::cerr << "error: output: " << e.what() << "\nNothing was written; choose another -o.\n";
    return kExitUsage;
  }
  std::signal(SIGINT, previous);

  if (!outcome.input_valid) {
    std::cerr << "error: the input surface is not a valid domain (closed, 2-manifold, without "
                 "self-intersections); nothing was written:\n";
    print_diagnostics(outcome.diagnostics, std::cerr);
    return kExitInvalidInput;
  }
  if (!args.quiet) {
    Diagnostics warnings = outcome.diagnostics;
    print_diagnostics(warnings, std::cout);
    const auto& r = outcome.report;
    if (r.contains("mesh") && !r["mesh"].is_null())
      std::cout << "mesh: " << r["mesh"]["cells"] << " cells, " << r["mesh"]["faces"] << " faces, "
                << r["mesh"]["points"] << " points\n";
    std::cout << "refinement " << (outcome.converged ? "converged" : "did NOT converge")
              << "; wrote " << outcome.files.size() << " files to " << args.output
              << " (see report.json)\n";
  }
  return kExitOk;
}

}  // namespace

void add_mesh_command(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<MeshArgs>();
  CLI::App* cmd = app.add_subcommand(
      "mesh", "Mesh a surface or case file: OpenFOAM polyMesh, optional VTK, report.json");
  cmd->add_option("input", args->input, "Surface file (OBJ/STL/OFF), folder, or case file (.json)")
      ->required();
  cmd->add_option("-o,--output", args->output, "Output folder (an OpenFOAM case)")->required();
  cmd->add_flag("--vtk", args->vtk, "Also write mesh.vtu (VTK polyhedra with quality arrays)");
  cmd->add_flag(
      "--wind-case", args->wind_case,
      "Also write a simpleFoam wind case (0/, constant/, system/; see the case file's \"wind\")");
  cmd->add_flag("--binary", args->binary, "Binary polyMesh (and base64 VTK) instead of ASCII");
  cmd->add_option("--stop-after", args->stop_after, "Stop after a stage and write what it produced")
      ->check(CLI::IsMember({"refine", "seeds"}));
  cmd->add_option("--threads", args->threads, "Threads (0 = all cores; default: case file)")
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--snap-tolerance", args->snap_tolerance,
                  "Geometric tolerance of assembly in input units (m; default: case file, else "
                  "0.1; 0 = off)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("-q,--quiet", args->quiet, "Print nothing but errors");
  cmd->callback([args, &runner] { runner = [args] { return run_mesh(*args); }; });
}

}  // namespace urbanvoro::cli
