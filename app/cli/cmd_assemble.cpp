// `urbanvoro assemble INPUT… -o DOMAIN.obj [--report FILE]` (issue 5): turn
// City4CFD's raw output into a domain `check` accepts, or say per building
// why it cannot.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/cli/commands.h"
#include "core/assemble/assemble.h"
#include "core/assemble/assemble_json.h"
#include "core/io/read.h"
#include "core/util/errors.h"

namespace urbanvoro::cli {
namespace {

struct AssembleArgs {
  std::vector<std::string> inputs;
  std::string output;
  std::string report;
  bool skip_bad_buildings = false;
  bool force = false;
  double merge_tolerance = 0;
  std::string stl_axes = "z_up";
  std::string building_prefix = "building";
  std::size_t max_problems = 20;
  // The library's defaults (core/assemble/assemble.h), so they live in one place.
  double collapse_edges_relative = AssembleOptions{}.collapse_edges_relative;
  int close_holes_max_edges = AssembleOptions{}.close_holes_max_edges;
  double touch_offset = AssembleOptions{}.touch_offset;
  double building_merge_tolerance = AssembleOptions{}.building_merge_tolerance;
  double snap_tolerance = AssembleOptions{}.snap_tolerance;
};

std::string fmt(double v, const char* f = "%.6g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

nlohmann::json report_json(const AssembleArgs& args, const AssembleResult& r, double seconds,
                           bool written) {
  nlohmann::json j;
  j["inputs"] = args.inputs;
  j["output"] = args.output;
  j["written"] = written;
  j["seconds"] = seconds;
  j.update(assembly_report_json(r));
  return j;
}

int run_assemble(const AssembleArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::filesystem::path> inputs(args.inputs.begin(), args.inputs.end());
  ReadOptions ro;
  ro.merge_tolerance = args.merge_tolerance;
  ro.stl_axes = args.stl_axes == "y_up" ? StlAxes::y_up : StlAxes::z_up;
  TriangleSoup soup = read_surface(inputs, ro);  // InputError: exit 3 from main()

  AssembleOptions ao;
  ao.skip_bad_buildings = args.skip_bad_buildings;
  ao.building_prefix = args.building_prefix;
  ao.collapse_edges_relative = args.collapse_edges_relative;
  ao.close_holes_max_edges = args.close_holes_max_edges;
  ao.touch_offset = args.touch_offset;
  ao.building_merge_tolerance = args.building_merge_tolerance;
  ao.snap_tolerance = args.snap_tolerance;
  const AssembleResult r = assemble(std::move(soup), ao);
  const AssembleReport& rep = r.report;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::cout << "assemble: " << rep.triangles_in << " triangles in, " << rep.buildings_in
            << " buildings (connected sets of building faces)\n";
  for (const auto& n : rep.notes) std::cout << "  " << n << "\n";
  if (rep.volume_before_defined)
    std::cout << "  fluid volume as read: " << fmt(rep.volume_before) << "\n";
  else
    std::cout << "  fluid volume as read: undefined (the input is not a valid domain)\n";

  for (const auto& h : rep.holes)
    if (!h.closed)
      std::cout << "  gap in " << h.where << " at (" << fmt(h.location.x, "%.2f") << ", "
                << fmt(h.location.y, "%.2f") << ", " << fmt(h.location.z, "%.2f") << "), "
                << h.edges << " edges, perimeter " << fmt(h.perimeter, "%.3g")
                << ", not closed: " << h.what << "\n";
  bool written = false;
  if (r.valid()) {
    const auto& dom = r.validation.domain;
    std::cout << "  result: valid domain, " << rep.triangles_out << " triangles, "
              << rep.buildings_out << " building solids, fluid volume " << fmt(rep.volume_after)
              << "\n  patches:";
    for (const auto& p : dom.patches)
      if (p.faces > 0) std::cout << " " << p.name << " (" << p.faces << ")";
    std::cout << "\n";
    write_domain_obj(dom.surface, args.output, "urbanvoro assemble");
    written = true;
    std::cout << "  wrote " << args.output << " in " << fmt(seconds, "%.2f") << " s\n";
  } else {
    std::cout << "  result: NOT a valid domain after removing exact coincidences\n";
    for (const auto& d : r.validation.diagnostics.items)
      if (d.severity == Severity::error)
        std::cout << "  error: " << d.kind << ": " << d.message << "\n";
    std::size_t shown = 0;
    for (const auto& p : rep.problems) {
      if (shown++ == args.max_problems) {
        std::cout << "  … " << rep.problems.size() - args.max_problems
                  << " more buildings (see --report)\n";
        break;
      }
      std::cout << "  building " << p.building << " at (" << fmt(p.location.x, "%.2f") << ", "
                << fmt(p.location.y, "%.2f") << ", " << fmt(p.location.z, "%.2f") << "), "
                << p.faces << " faces: " << p.what << "\n";
    }
    if (!rep.problems.empty() && !args.skip_bad_buildings)
      std::cout << "  " << rep.problems.size()
                << " buildings cannot be joined yet; --skip-bad-buildings leaves them out\n";
    if (args.force) {
      write_domain_obj(r.assembled, args.output, "urbanvoro assemble --force: NOT a valid domain");
      written = true;
      std::cout << "  wrote " << args.output << " anyway (--force); `urbanvoro check` rejects it\n";
    } else {
      std::cout << "  nothing written (--force writes the partial result)\n";
    }
  }
  if (!args.report.empty()) {
    std::ofstream f(args.report);
    if (!f) throw InputError(args.report, 0, "cannot write the report file");
    f << report_json(args, r, seconds, written).dump(2) << "\n";
  }
  return r.valid() ? kExitOk : kExitInvalidInput;
}

}  // namespace

void add_assemble_command(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<AssembleArgs>();
  CLI::App* cmd = app.add_subcommand(
      "assemble",
      "Join City4CFD's raw output into a closed, 2-manifold domain that keeps every patch: "
      "removes coincident face pairs (building bottoms on the terrain, shared partition walls) "
      "without moving a point, orients the result out of the fluid and validates it. Exit status "
      "0 written, 3 cannot be made valid (reported per building), 2 usage");
  cmd->add_option("INPUT", args->inputs,
                  "surface file(s) (.obj, .stl, .off, optionally .gz) or folders of them")
      ->required();
  cmd->add_option("-o,--output", args->output, "domain OBJ to write (one g per patch)")->required();
  cmd->add_option("--report", args->report, "write a JSON report here");
  cmd->add_flag("--skip-bad-buildings", args->skip_bad_buildings,
                "leave out buildings that cannot be joined (each named in the output)");
  cmd->add_flag("--force", args->force,
                "write the assembled surface even when it is not a valid domain (exit status "
                "stays 3)");
  cmd->add_option("--merge-tolerance", args->merge_tolerance,
                  "merge vertices of different files closer than this (input units)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--stl-axes", args->stl_axes, "up axis of STL input")
      ->check(CLI::IsMember({"z_up", "y_up"}));
  cmd->add_option("--building-prefix", args->building_prefix,
                  "patches whose names start with this (any case) are buildings (default "
                  "'building')");
  cmd->add_option("--max-problems", args->max_problems, "buildings to list (default 20)");
  cmd->add_option("--collapse-edges-relative", args->collapse_edges_relative,
                  "collapse edges shorter than this fraction of the bounding-box diagonal where "
                  "no patch boundary, sharp edge or corner moves (default 1e-4; 0 = none)")
      ->check(CLI::Range(0.0, 0.01));
  cmd->add_option("--close-holes-max-edges", args->close_holes_max_edges,
                  "close planar gaps of at most this many edges (default 64; 0 = none)")
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--touch-offset", args->touch_offset,
                  "offset groups of touching buildings whose union or difference would not be a "
                  "2-manifold outward by this distance (input units) before the Boolean step, each "
                  "one reported (default 0.001; 0 = never)")
      ->check(CLI::Range(0.0, 0.1));
  cmd->add_option("--building-merge-tolerance", args->building_merge_tolerance,
                  "repair a building that is not a closed solid after its gaps are closed by "
                  "merging its points closer than this (input units; default 0.01; 0 = never)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--snap-tolerance", args->snap_tolerance,
                  "geometric tolerance in input units (m): vertices closer than this merge and a "
                  "vertex this close to an edge joins it, where the result stays valid (default "
                  "0.1; 0 = off)")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([&runner, args] { runner = [args] { return run_assemble(*args); }; });
}

}  // namespace urbanvoro::cli
