// `urbanvoro check INPUT…|CASE.json [--json]` (issue 2): read, validate, and
// say what the surface is and everything that is wrong with it, with file:line.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "app/cli/commands.h"
#include "core/config/case_file.h"
#include "core/domain/domain.h"
#include "core/io/read.h"
#include "core/refine/refiner.h"
#include "core/util/errors.h"

namespace urbanvoro::cli {
namespace {

struct CheckArgs {
  std::vector<std::string> inputs;
  bool json = false;
  double merge_tolerance = -1;  // < 0: from the case file, else 0
  std::string stl_axes;         // empty: from the case file, else z_up
  std::size_t max_locations = 10;
  bool skip_self_intersections = false;
  bool no_repair = false;
};

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string point(const Vec3& p) {
  return "(" + num(p.x) + ", " + num(p.y) + ", " + num(p.z) + ")";
}

nlohmann::json json_point(const Vec3& p) {
  return nlohmann::json::array({p.x, p.y, p.z});
}

nlohmann::json json_diagnostic(const Diagnostic& d) {
  nlohmann::json j;
  j["severity"] = to_string(d.severity);
  j["kind"] = d.kind;
  j["message"] = d.message;
  j["count"] = d.count;
  j["locations"] = nlohmann::json::array();
  for (const auto& l : d.where) {
    nlohmann::json w = nlohmann::json::object();
    if (!l.source.empty()) w["source"] = l.source;
    if (l.face >= 0) w["face"] = l.face;
    if (l.other_face >= 0) w["other_face"] = l.other_face;
    if (!l.patch.empty()) w["patch"] = l.patch;
    if (l.has_point) w["point"] = json_point(l.point);
    if (!l.detail.empty()) w["detail"] = l.detail;
    j["locations"].push_back(std::move(w));
  }
  return j;
}

/// A failure before validation (unreadable input, bad case file) in the same
/// shape as a validation report, so scripts reading --json see one format.
int report_failure(const CheckArgs& args, const std::string& kind, const std::string& message,
                   const std::string& source, int code) {
  if (args.json) {
    nlohmann::json j;
    j["inputs"] = args.inputs;
    j["valid"] = false;
    Diagnostic d;
    d.kind = kind;
    d.message = message;
    d.count = 1;
    if (!source.empty()) {
      DiagnosticLocation l;
      l.source = source;
      d.where.push_back(l);
    }
    j["diagnostics"] = nlohmann::json::array({json_diagnostic(d)});
    j["errors"] = 1;
    j["warnings"] = 0;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cerr << "error: " << message << "\n";
  }
  return code;
}

std::string location_line(const DiagnosticLocation& l) {
  std::string s;
  auto add = [&](const std::string& part) {
    if (part.empty()) return;
    s += (s.empty() ? "" : "  ") + part;
  };
  add(l.source);
  if (l.face >= 0) add("face " + std::to_string(l.face));
  if (!l.patch.empty()) add("patch " + l.patch);
  if (l.has_point) add("at " + point(l.point));
  add(l.detail);
  return s;
}

void print_human(const std::vector<std::string>& inputs, const TriangleSoup& read,
                 const ValidationResult& r, const std::optional<Refiner::InputFeatures>& features) {
  const Domain& d = r.domain;
  std::ostream& o = std::cout;
  o << "input:      ";
  for (std::size_t i = 0; i < inputs.size(); ++i) o << (i ? ", " : "") << inputs[i];
  o << "\n";
  o << "vertices:   " << read.points.size() << " read";
  if (d.surface.points.size() != read.points.size())
    o << ", " << d.surface.points.size() << " after merging";
  o << "\n";
  o << "triangles:  " << read.triangles.size() << " read";
  if (d.surface.triangles.size() != read.triangles.size())
    o << ", " << d.surface.triangles.size() << " after repairs";
  o << "\n";
  o << "patches:    " << d.patches.size() << "\n";
  std::size_t width = 4;
  for (const auto& p : d.patches) width = std::max(width, p.name.size());
  for (const auto& p : d.patches) {
    o << "  " << p.name << std::string(width - p.name.size() + 2, ' ') << p.faces << " faces, area "
      << num(p.area) << "\n";
  }
  o << "shells:     " << d.shell_count << "\n";
  if (d.shell_count > 1 && d.shell_count <= 20)
    for (std::size_t s = 0; s < d.shells.size(); ++s)
      o << "  shell " << s << ": " << d.shells[s].faces << " faces, volume "
        << num(d.shells[s].volume) << ", inside " << d.shells[s].nesting_depth
        << " other shell(s)\n";
  if (!d.bbox.empty())
    o << "bounding box: " << point(d.bbox.min + d.surface.origin) << " to "
      << point(d.bbox.max + d.surface.origin) << "\n";
  if (d.surface.origin != Vec3{})
    o << "local origin: " << point(d.surface.origin)
      << " (coordinates above are the file's; geometry is computed relative to this origin)\n";
  if (r.valid()) {
    o << "enclosed volume: " << num(d.enclosed_volume) << "\n";
  } else {
    o << "enclosed volume: not defined (the surface is invalid)\n";
  }
  o << "surface area: " << num(d.area) << "\n";
  if (features)
    o << "protected:  " << features->protected_edges << " edges, " << features->corners
      << " corners, " << features->smooth_regions
      << " smooth regions (sharp-angle thresholds and patch boundaries, thesis 4.1.1)\n";

  std::size_t errors = 0, warnings = 0;
  for (const auto& diag : r.diagnostics.items) {
    errors += diag.severity == Severity::error;
    warnings += diag.severity == Severity::warning;
  }
  if (!r.diagnostics.items.empty()) o << "\n";
  for (const auto& diag : r.diagnostics.items) {
    o << to_string(diag.severity) << " [" << diag.kind << "]: " << diag.message << "\n";
    for (const auto& l : diag.where) o << "    " << location_line(l) << "\n";
    const std::size_t listed = diag.where.size();
    if (diag.count > listed && listed > 0) o << "    ... and " << diag.count - listed << " more\n";
  }
  o << "\n";
  if (r.valid())
    o << "result: VALID (" << warnings << " warning" << (warnings == 1 ? "" : "s") << ")\n";
  else
    o << "result: INVALID (" << errors << " error" << (errors == 1 ? "" : "s") << ", " << warnings
      << " warning" << (warnings == 1 ? "" : "s") << "): nothing can be meshed until the errors "
      << "are fixed\n";
}

void print_json(const std::vector<std::string>& inputs, const TriangleSoup& read,
                const ValidationResult& r, const std::optional<Refiner::InputFeatures>& features) {
  const Domain& d = r.domain;
  nlohmann::json j;
  j["inputs"] = inputs;
  j["valid"] = r.valid();
  j["vertices"] = read.points.size();
  j["triangles"] = read.triangles.size();
  j["surface"] = {{"vertices", d.surface.points.size()}, {"triangles", d.surface.triangles.size()}};
  j["origin"] = json_point(d.surface.origin);
  j["patches"] = nlohmann::json::array();
  for (const auto& p : d.patches)
    j["patches"].push_back({{"name", p.name}, {"faces", p.faces}, {"area", p.area}});
  j["shell_count"] = d.shell_count;
  j["shells"] = nlohmann::json::array();
  for (const auto& s : d.shells)
    j["shells"].push_back(
        {{"faces", s.faces}, {"volume", s.volume}, {"nesting_depth", s.nesting_depth}});
  if (!d.bbox.empty())
    j["bounding_box"] = {{"min", json_point(d.bbox.min + d.surface.origin)},
                         {"max", json_point(d.bbox.max + d.surface.origin)}};
  j["enclosed_volume"] = r.valid() ? nlohmann::json(d.enclosed_volume) : nlohmann::json(nullptr);
  j["area"] = d.area;
  if (features)
    j["protected"] = {{"edges", features->protected_edges},
                      {"corners", features->corners},
                      {"smooth_regions", features->smooth_regions}};
  j["diagnostics"] = nlohmann::json::array();
  std::size_t errors = 0, warnings = 0;
  for (const auto& diag : r.diagnostics.items) {
    errors += diag.severity == Severity::error;
    warnings += diag.severity == Severity::warning;
    j["diagnostics"].push_back(json_diagnostic(diag));
  }
  j["errors"] = errors;
  j["warnings"] = warnings;
  std::cout << j.dump(2) << "\n";
}

bool is_case_file(const std::string& path) {
  const auto ext = std::filesystem::path(path).extension().string();
  return ext == ".json" || ext == ".JSON";
}

int run_check(const CheckArgs& args) {
  std::vector<std::filesystem::path> inputs;
  ReadOptions options;
  CaseConfig config;  // per-patch sharp-angle thresholds decide the protected edges
  if (args.inputs.size() == 1 && is_case_file(args.inputs[0])) {
    try {
      config = load_case_file(args.inputs[0]);
      inputs = config.inputs;
      options = read_options(config);
    } catch (const CaseError& e) {
      // load_case_file's messages usually name the file already.
      std::string what = e.what();
      if (what.find(args.inputs[0]) == std::string::npos)
        what = "case file " + args.inputs[0] + ": " + what;
      return report_failure(args, "case_file", what, args.inputs[0], kExitUsage);
    }
  } else {
    for (const auto& in : args.inputs) {
      if (is_case_file(in))
        return report_failure(args, "usage",
                              "a case file (" + in + ") must be the only argument of check", "",
                              kExitUsage);
      inputs.emplace_back(in);
    }
  }
  if (args.merge_tolerance >= 0) options.merge_tolerance = args.merge_tolerance;
  if (args.stl_axes == "y_up") options.stl_axes = StlAxes::y_up;
  if (args.stl_axes == "z_up") options.stl_axes = StlAxes::z_up;

  TriangleSoup soup;
  try {
    soup = read_surface(inputs, options);
  } catch (const InputError& e) {
    return report_failure(args, "read_error", e.what(),
                          e.line() > 0 ? e.file() + ":" + std::to_string(e.line()) : e.file(),
                          kExitInvalidInput);
  }
  ValidationOptions vo;
  vo.max_locations = args.max_locations;
  vo.check_self_intersections = !args.skip_self_intersections;
  vo.repair_degenerate = !args.no_repair;
  std::vector<std::string> names;
  for (const auto& p : inputs) names.push_back(p.string());
  // validate() takes its soup by value; keep the as-read counts for the summary.
  TriangleSoup counts;
  counts.points.resize(soup.points.size());
  counts.triangles.resize(soup.triangles.size());
  const ValidationResult result = validate(std::move(soup), vo);
  // The protected features are those the refinement will use (same detection).
  std::optional<Refiner::InputFeatures> features;
  if (result.valid()) features = Refiner(result.domain, config).input_features();
  if (args.json)
    print_json(names, counts, result, features);
  else
    print_human(names, counts, result, features);
  return result.valid() ? kExitOk : kExitInvalidInput;
}

}  // namespace

void add_check_command(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<CheckArgs>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Read and validate a domain surface: closed, 2-manifold, without self-intersections, "
      "consistently oriented. Exit status 0 valid, 3 invalid input, 2 usage or case-file error, "
      "1 internal error");
  cmd->add_option("INPUT", args->inputs,
                  "surface file(s) (.obj, .stl, .off, optionally .gz) or folders of them, or one "
                  "case file (.json)")
      ->required();
  cmd->add_flag("--json", args->json, "print the report as JSON on stdout");
  cmd->add_option("--merge-tolerance", args->merge_tolerance,
                  "merge vertices of different files closer than this (input units)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--stl-axes", args->stl_axes, "up axis of STL input")
      ->check(CLI::IsMember({"z_up", "y_up"}));
  cmd->add_option("--max-locations", args->max_locations,
                  "locations to list per problem (default 10)")
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("--no-self-intersections", args->skip_self_intersections,
                "skip the face-pair intersection test (the slowest check)");
  cmd->add_flag("--no-repair", args->no_repair,
                "report zero-area triangles as errors instead of removing them");
  cmd->callback([&runner, args] { runner = [args] { return run_check(*args); }; });
}

}  // namespace urbanvoro::cli
