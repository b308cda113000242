#pragma once
// Colours shared by the renderer, the legend and the screenshot tests. No GL.
#include <array>
#include <cstddef>
#include <cstdint>

namespace urbanvoro::render {

using Rgba8 = std::array<std::uint8_t, 4>;

/// Categorical colours for patches (after ColorBrewer "Set1"/"Dark2", chosen
/// to stay apart from each other and from the grey background under shading).
inline constexpr std::array<Rgba8, 10> kPatchPalette = {{
    {{166, 206, 57, 255}},   // green
    {{228, 26, 28, 255}},    // red
    {{55, 126, 184, 255}},   // blue
    {{255, 127, 0, 255}},    // orange
    {{152, 78, 163, 255}},   // purple
    {{255, 217, 47, 255}},   // yellow
    {{27, 158, 119, 255}},   // teal
    {{247, 129, 191, 255}},  // pink
    {{166, 86, 40, 255}},    // brown
    {{102, 194, 255, 255}},  // sky
}};

inline constexpr Rgba8 patch_colour(std::size_t patch) {
  return kPatchPalette[patch % kPatchPalette.size()];
}

/// Clear colour of the 3D view (flat, so tests can tell surface from background).
inline constexpr Rgba8 kBackground = {{40, 44, 52, 255}};
/// Uncovered triangles (thesis §4.2.3): drawn over the surface in this colour.
inline constexpr Rgba8 kUncovered = {{255, 0, 255, 255}};
/// Protected (sharp) edges and corners (thesis §4.1.1).
inline constexpr Rgba8 kProtectedEdge = {{20, 20, 20, 255}};
inline constexpr Rgba8 kCorner = {{255, 255, 255, 255}};
/// Seed pairs (thesis §5.1.3): inside the fluid / beyond the surface.
inline constexpr Rgba8 kSeedInside = {{0, 200, 255, 255}};
inline constexpr Rgba8 kSeedOutside = {{255, 150, 0, 255}};

/// Outlines of slice polygons and cell faces (issue 6, Voronoi cross-sections).
inline constexpr Rgba8 kSliceOutline = {{15, 15, 15, 255}};
/// The slice plane's outline in the domain's bounding box.
inline constexpr Rgba8 kSlicePlane = {{255, 255, 255, 255}};

/// Sphere colours by the condition that limited the radius, in the order of
/// urbanvoro::LimitingCondition: sizing, C1, C2, C3, C4, shrunk, floor.
inline constexpr std::array<Rgba8, 7> kConditionPalette = {{
    {{150, 160, 175, 255}},  // sizing: the patch's size parameter (the normal case)
    {{228, 26, 28, 255}},    // C1: would cover a non-co-smooth surface point
    {{255, 127, 0, 255}},    // C2: would overlap a non-co-smooth sphere
    {{255, 217, 47, 255}},   // C3: Lipschitz envelope of the neighbours
    {{152, 78, 163, 255}},   // C4: would deeply cover another vertex
    {{0, 190, 255, 255}},    // shrunk: reduced so no seed is covered
    {{255, 0, 255, 255}},    // floor: cannot shrink further (non-converging)
}};

/// A perceptual-ish sequential colour map (viridis, 5 stops) for quantities.
inline Rgba8 sequential_colour(double t) {
  constexpr std::array<std::array<double, 3>, 5> stops = {
      {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}}};
  if (!(t > 0)) t = 0;  // also NaN
  if (t > 1) t = 1;
  const double x = t * (stops.size() - 1);
  std::size_t i = static_cast<std::size_t>(x);
  if (i >= stops.size() - 1) i = stops.size() - 2;
  const double f = x - static_cast<double>(i);
  Rgba8 c{};
  for (int k = 0; k < 3; ++k)
    c[k] = static_cast<std::uint8_t>(stops[i][k] + f * (stops[i + 1][k] - stops[i][k]) + 0.5);
  c[3] = 255;
  return c;
}

}  // namespace urbanvoro::render
