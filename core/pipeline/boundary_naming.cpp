#include <sys/resource.h>

#include "core/pipeline/pipeline.h"

namespace urbanvoro {

double peak_memory_mb() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

BoundaryNaming boundary_naming(const CaseConfig& config, const std::string& patch) {
  const PatchParams& p = config.params_for(patch);
  BoundaryNaming n;
  n.name = p.boundary_name.empty() ? patch : p.boundary_name;
  if (!p.boundary_type.empty()) {
    n.type = p.boundary_type;
  } else {
    // City4CFD's names (issue 4, "Export"): solid surfaces are walls.
    const bool wall = patch == "Terrain" || patch.rfind("Buildings", 0) == 0 || patch == "Water" ||
                      patch == "Vegetation";
    n.type = wall ? "wall" : "patch";
  }
  return n;
}

}  // namespace urbanvoro
