#pragma once
// The assembly report as JSON: `urbanvoro assemble --report` and the
// "assembly" section of `mesh`'s report.json (issue 5) share it.
#include <nlohmann/json.hpp>

#include "core/assemble/assemble.h"

namespace urbanvoro {

/// What assembly changed (pairs removed, buildings merged, intersections
/// resolved, gaps closed, edges collapsed), the fluid volume before and
/// after, the problems per building and the validation of the result.
nlohmann::json assembly_report_json(const AssembleResult& result);

}  // namespace urbanvoro
