#pragma once
// Shared by the reader fuzzers: an InputError is the only acceptable failure
// (bad input must get a clear message, issue 2); a soup that is returned must
// be internally consistent. Anything else aborts, which libFuzzer reports.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/io/triangle_soup.h"

namespace urbanvoro::fuzz {

inline void check_soup(const TriangleSoup& s) {
  auto fail = [](const char* what) {
    std::fprintf(stderr, "fuzz: inconsistent TriangleSoup: %s\n", what);
    std::abort();
  };
  if (s.triangles.empty()) fail("no triangles returned without an InputError");
  if (s.triangle_patch.size() != s.triangles.size()) fail("triangle_patch size");
  if (s.triangle_source.size() != s.triangles.size()) fail("triangle_source size");
  for (const Triangle& t : s.triangles)
    for (std::uint32_t v : t)
      if (v >= s.points.size()) fail("vertex index out of range");
  for (std::uint32_t p : s.triangle_patch)
    if (p >= s.patch_names.size()) fail("patch index out of range");
  for (const SourceLocation& l : s.triangle_source)
    if (l.file >= s.source_files.size()) fail("source file index out of range");
  for (const Vec3& p : s.points)
    if (!is_finite(p)) fail("non-finite point");
  for (std::size_t t = 0; t < s.triangles.size(); ++t)
    if (s.describe_source(t).empty()) fail("empty source description");
}

}  // namespace urbanvoro::fuzz
