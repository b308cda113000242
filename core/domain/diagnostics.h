#pragma once
// Every problem with an input is reported with its kind, how many there are
// and the first few locations (issue 2, "Validating a PLC").
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/vec3.h"

namespace urbanvoro {

enum class Severity { info, warning, error };

/// One place a problem occurs. Any field may be unset (-1 / empty / has_point=false).
struct DiagnosticLocation {
  std::string source;            // "file.obj:123"
  std::int64_t face = -1;        // triangle index in the soup as read
  std::int64_t other_face = -1;  // second face of a pair (self-intersection, duplicate)
  std::string patch;
  bool has_point = false;
  Vec3 point;          // in user coordinates (origin added back)
  std::string detail;  // what is special here ("hole of 4 edges between Terrain, Side_1")
};

struct Diagnostic {
  Severity severity = Severity::error;
  std::string kind;       // stable machine name: "open_boundary", "non_manifold_edge", ...
  std::string message;    // human sentence: what is wrong and what to do
  std::size_t count = 0;  // how many instances in total
  std::vector<DiagnosticLocation> where;  // the first few
};

struct Diagnostics {
  std::vector<Diagnostic> items;
  /// The first diagnostic of `kind` (optionally of that severity), or null.
  const Diagnostic* find(const std::string& kind) const {
    for (const auto& d : items)
      if (d.kind == kind) return &d;
    return nullptr;
  }
  const Diagnostic* find(const std::string& kind, Severity severity) const {
    for (const auto& d : items)
      if (d.kind == kind && d.severity == severity) return &d;
    return nullptr;
  }
  bool has_errors() const {
    for (const auto& d : items)
      if (d.severity == Severity::error) return true;
    return false;
  }
};

const char* to_string(Severity s);

}  // namespace urbanvoro
