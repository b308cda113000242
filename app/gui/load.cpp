// The real loader (kept in its own file so controller tests that inject a
// loader do not need the readers linked).
#include <algorithm>
#include <exception>
#include <optional>

#include "app/gui/controller.h"
#include "core/config/case_file.h"
#include "core/domain/domain.h"
#include "core/io/read.h"
#include "core/pipeline/assembly_stage.h"
#include "core/util/errors.h"

namespace urbanvoro::gui {

LoadResult load_scene(const std::string& path) {
  LoadResult r;
  try {
    // A case file names its inputs and their parameters; anything else is a surface.
    const bool is_case = std::filesystem::path(path).extension() == ".json";
    CaseConfig config;
    if (is_case) {
      config = load_case_file(path);
    } else {
      config.inputs = {path};
    }
    TriangleSoup soup = read_surface(config.inputs, read_options(config));
    std::vector<std::string> unmatched = unmatched_patch_keys(config, soup.patch_names);
    // Raw City4CFD output is assembled first, exactly as `urbanvoro mesh`
    // does (core/pipeline/assembly_stage.h); the scene is then the assembled
    // domain. Otherwise the same check as `urbanvoro check`: only a valid
    // Domain becomes the scene.
    const AssemblyDecision assembly = decide_assembly(soup, config.assembly);
    std::optional<Diagnostic> assembled_note, assembly_error;
    ValidationResult v;
    if (assembly.run) {
      AssembleResult a = assemble(std::move(soup), assemble_options(config));
      soup = std::move(a.assembled);
      if (a.valid()) {
        Diagnostic d;
        d.severity = Severity::info;
        d.kind = "assembled";
        d.message = "assembled into a valid domain (" + assembly.reason +
                    "): " + std::to_string(a.report.triangles_in) + " -> " +
                    std::to_string(a.report.triangles_out) + " triangles";
        for (const auto& n : a.report.notes) d.message += "; " + n;
        d.count = 1;
        assembled_note = std::move(d);
      } else {
        assembly_error = assembly_failure_diagnostic(a);
      }
      v = std::move(a.validation);
    } else {
      v = validate(soup);
    }
    if (assembled_note) v.diagnostics.items.insert(v.diagnostics.items.begin(), *assembled_note);
    if (assembly_error) v.diagnostics.items.insert(v.diagnostics.items.begin(), *assembly_error);
    const bool valid = v.valid();
    r.diagnostics = std::move(v.diagnostics);
    if (!valid) {
      std::size_t errors = 0;
      std::vector<std::uint32_t> faces;
      for (const auto& d : r.diagnostics.items) {
        if (d.severity != Severity::error) continue;
        errors += d.count;
        for (const auto& w : d.where) {
          if (w.face >= 0) faces.push_back(static_cast<std::uint32_t>(w.face));
          if (w.other_face >= 0) faces.push_back(static_cast<std::uint32_t>(w.other_face));
        }
      }
      std::sort(faces.begin(), faces.end());
      faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
      r.error = path +
                (assembly_error ? ": raw City4CFD output that could not be assembled ("
                                : ": the surface is invalid (") +
                std::to_string(errors) +
                " problem(s), see Diagnostics); nothing can be meshed until it is repaired";
      r.rejected = make_scene(path, std::move(soup), false);
      r.rejected->config = std::move(config);
      r.rejected->highlight_faces = std::move(faces);
      r.rejected->diagnostics = r.diagnostics;
      return r;
    }
    auto domain = std::make_shared<Domain>(std::move(v.domain));
    r.scene = make_scene(path, domain->surface, true);
    r.scene->domain = std::move(domain);
    r.scene->config = std::move(config);
    r.scene->from_case_file = is_case;
    for (auto& w : unmatched) {
      Diagnostic d;
      d.severity = Severity::warning;
      d.kind = "unmatched_patch_key";
      d.message = std::move(w);
      d.count = 1;
      r.diagnostics.items.push_back(std::move(d));
    }
    r.scene->diagnostics = r.diagnostics;
  } catch (const CaseError& e) {
    r.error = "case file " + path + ": " + e.what();
  } catch (const InputError& e) {
    r.error = e.what();
  } catch (const std::bad_alloc&) {
    r.error = "out of memory while reading " + path;
  } catch (const std::exception& e) {
    r.error = std::string("internal error while reading ") + path + ": " + e.what();
  }
  return r;
}

}  // namespace urbanvoro::gui
