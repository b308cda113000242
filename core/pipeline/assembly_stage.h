#pragma once
// The assembly stage (issue 5) as both front ends run it: `urbanvoro mesh`
// (core/pipeline) and the GUI's loader decide alike whether an input is raw
// City4CFD output, assemble it with the same options from the case file, and
// describe a failure with the same diagnostic, so a surface the CLI would
// mesh is never refused by the GUI, or the other way round.
#include <cstddef>
#include <string>

#include "core/assemble/assemble.h"
#include "core/config/case_config.h"
#include "core/domain/diagnostics.h"
#include "core/io/triangle_soup.h"

namespace urbanvoro {

struct AssemblyDecision {
  bool run = false;
  std::string mode;    // "off", "on", "auto" (the case file's "assembly": {"mode"})
  std::string reason;  // one sentence for the log and report.json
  std::size_t coincident_faces = 0;
};

/// Whether to assemble `soup`: always with mode "on", never with "off", and
/// with "auto" when it carries the signs of raw City4CFD output
/// (detect_raw_city4cfd: faces that coincide exactly with another).
AssemblyDecision decide_assembly(const TriangleSoup& soup, const AssemblyParams& params);

/// The assembly options a case file asks for.
AssembleOptions assemble_options(const CaseConfig& config);

/// What assembly could not repair, per building (the first 20 located), as
/// one error diagnostic of kind "assembly_failed" that says what to do.
Diagnostic assembly_failure_diagnostic(const AssembleResult& result);

}  // namespace urbanvoro
