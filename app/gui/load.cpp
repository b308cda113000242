// The real loader (kept in its own file so controller tests that inject a
// loader do not need the readers linked).
#include <exception>

#include "app/gui/controller.h"
#include "core/io/read.h"
#include "core/util/errors.h"

namespace urbanvoro::gui {

LoadResult load_scene(const std::string& path) {
  LoadResult r;
  try {
    TriangleSoup soup = read_surface({path});
    r.scene = make_scene(path, std::move(soup), false);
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
