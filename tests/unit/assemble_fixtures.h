#pragma once
// Building blocks of the assembly tests (tests/unit/assemble_*_test.cpp).
#include <string>

#include "core/assemble/assemble.h"
#include "domain_shapes.h"

namespace urbanvoro::test {

/// The report's notes, one per line, for failure messages.
inline std::string notes(const AssembleReport& r) {
  std::string s;
  for (const auto& n : r.notes) s += n + "\n";
  return s;
}

/// A prism building on the terrain (z = 0) over the quadrilateral a b c d
/// (counter-clockwise seen from above), roof at `h`: a closed solid of its
/// own, its bottom on no terrain triangle (the Boolean step cuts it out).
inline void prism(TriangleSoup& s, Vec3 a, Vec3 b, Vec3 c, Vec3 d, double h) {
  const Vec3 up{0, 0, h};
  const Vec3 q[4] = {a, b, c, d};
  std::uint32_t lo[4], hi[4];
  for (int k = 0; k < 4; ++k) {
    lo[k] = add_point(s, q[k]);
    hi[k] = add_point(s, q[k] + up);
  }
  add_triangle(s, lo[0], lo[2], lo[1], "Buildings");  // bottom, facing down
  add_triangle(s, lo[0], lo[3], lo[2], "Buildings");
  add_triangle(s, hi[0], hi[1], hi[2], "Buildings");  // roof, facing up
  add_triangle(s, hi[0], hi[2], hi[3], "Buildings");
  for (int k = 0; k < 4; ++k) {
    const int l = (k + 1) % 4;
    add_triangle(s, lo[k], lo[l], hi[l], "Buildings");
    add_triangle(s, lo[k], hi[l], hi[k], "Buildings");
  }
}

}  // namespace urbanvoro::test
