// The real loader (kept in its own file so controller tests that inject a
// loader do not need the readers linked).
#include <algorithm>
#include <exception>

#include "app/gui/controller.h"
#include "core/config/case_file.h"
#include "core/domain/domain.h"
#include "core/io/read.h"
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
    // The same check as `urbanvoro check`: only a valid Domain becomes the scene.
    ValidationResult v = validate(soup);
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
      r.error = path + ": the surface is invalid (" + std::to_string(errors) +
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
