// The real loader (kept in its own file so controller tests that inject a
// loader do not need the readers linked).
#include <exception>

#include "app/gui/controller.h"
#include "core/config/case_file.h"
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
    r.scene = make_scene(path, std::move(soup), false);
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
