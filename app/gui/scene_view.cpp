#include "app/gui/scene_view.h"

#include <algorithm>
#include <cmath>

namespace urbanvoro::gui {

static render::Rgba8 slice_colour(const AppState& s, double value) {
  const SliceView& sl = s.slice;
  if (sl.measure_log) value = std::log10(std::max(value, 1e-300));
  return render::sequential_colour((value - sl.measure_lo) / (sl.measure_hi - sl.measure_lo));
}

void SceneView::upload_slice(const Controller& controller) {
  const AppState& s = controller.state();
  slice_fill_.clear();
  slice_lines_.clear();
  const BuiltMesh* built = s.mesh.built.get();
  if (!s.scene || !s.slice.enabled) return;
  std::vector<Vec3> points, ends;
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::vector<render::Rgba8> colours, line_colours;
  // The plane's outline in the domain's box, with or without a mesh.
  const std::vector<Vec3> outline = controller.slice_outline();
  for (std::size_t k = 0; k < outline.size(); ++k) {
    ends.push_back(outline[k]);
    ends.push_back(outline[(k + 1) % outline.size()]);
    line_colours.push_back(render::kSlicePlane);
  }
  if (!built) {
    slice_lines_.upload(ends, line_colours, s.scene->shift);
    return;
  }
  const PolyMesh& m = built->mesh;
  // Polygons as triangle fans (cells are convex, so are their sections and faces).
  auto add_polygon = [&](auto&& point_at, std::uint32_t n, render::Rgba8 colour) {
    const auto base = static_cast<std::uint32_t>(points.size());
    for (std::uint32_t k = 0; k < n; ++k) {
      points.push_back(point_at(k));
      ends.push_back(point_at(k));
      ends.push_back(point_at((k + 1) % n));
      line_colours.push_back(render::kSliceOutline);
    }
    for (std::uint32_t k = 1; k + 1 < n; ++k) {
      tris.push_back({base, base + k, base + k + 1});
      colours.push_back(colour);
    }
  };
  if (s.slice.mode == SliceMode::polygons) {
    const MeshSlice& sl = s.slice.polygons;
    for (std::size_t i = 0; i < sl.size(); ++i) {
      const std::uint32_t b = sl.offsets[i];
      add_polygon([&](std::uint32_t k) { return sl.points[b + k]; }, sl.offsets[i + 1] - b,
                  slice_colour(s, controller.cell_measure(sl.cell[i])));
    }
  } else {
    // Only the faces between a shown cell and a hidden one (or the boundary) can be seen.
    std::vector<std::uint8_t> shown(m.cell_count, 0);
    for (auto c : s.slice.cells_behind) shown[c] = 1;
    for (std::size_t f = 0; f < m.face_count(); ++f) {
      const auto o = static_cast<std::size_t>(m.owner[f]);
      const bool internal = f < m.internal_face_count();
      const auto nb = internal ? static_cast<std::size_t>(m.neighbour[f]) : o;
      if (internal && shown[o] == shown[nb]) continue;
      if (!internal && !shown[o]) continue;
      const std::size_t cell = shown[o] ? o : nb;
      const std::uint32_t b = m.face_offsets[f];
      add_polygon([&](std::uint32_t k) { return m.points[m.face_points[b + k]]; },
                  m.face_offsets[f + 1] - b, slice_colour(s, controller.cell_measure(cell)));
    }
  }
  slice_fill_.upload(points, tris, colours, s.scene->shift);
  slice_lines_.upload(ends, line_colours, s.scene->shift);
}

void SceneView::sync(const Controller& controller) {
  const AppState& s = controller.state();
  if (s.slice.version != slice_version_ || s.scene_version != scene_version_) {
    slice_version_ = s.slice.version;
    upload_slice(controller);
  }
  if (s.scene_version == scene_version_ && s.style_version == style_version_ &&
      s.refinement.version == snapshot_version_)
    return;
  const bool geometry_changed =
      s.scene_version != scene_version_ || s.refinement.version != snapshot_version_;
  scene_version_ = s.scene_version;
  style_version_ = s.style_version;
  snapshot_version_ = s.refinement.version;
  surface_.clear();
  highlight_.clear();
  if (!s.scene) return;
  const RefinementSnapshot* snap = s.refinement.shown();
  const auto colours = controller.triangle_colours();
  const auto& patch = snap ? snap->surface.triangle_patch : s.scene->surface.triangle_patch;
  std::vector<std::uint8_t> visible(patch.size(), 1);
  for (std::size_t t = 0; t < patch.size(); ++t)
    visible[t] = s.patch_visible.size() > patch[t] ? s.patch_visible[patch[t]] : 1;
  if (snap) {
    surface_.upload(snap->surface.vertices, snap->surface.triangles, colours, s.scene->shift,
                    visible);
    if (geometry_changed) upload_snapshot(s, *snap);
  } else {
    const TriangleSoup& soup = s.scene->surface;
    surface_.upload(soup.points, soup.triangles, colours, s.scene->shift, visible);
    spheres_.clear();
    corners_.clear();
    seeds_.clear();
    edges_.clear();
    if (!s.scene->highlight_faces.empty()) {
      std::vector<std::uint8_t> mark(soup.triangles.size(), 0);
      for (auto f : s.scene->highlight_faces)
        if (f < mark.size()) mark[f] = 1;
      highlight_.upload(soup.points, soup.triangles,
                        std::vector<render::Rgba8>(soup.triangles.size(), render::kUncovered),
                        s.scene->shift, mark);
    }
  }
}

void SceneView::upload_snapshot(const AppState& s, const RefinementSnapshot& snap) {
  const RefinedSurface& surf = snap.surface;
  const Vec3 shift = s.scene->shift;
  // Spheres coloured by the condition that limited each radius (thesis §4.2.1).
  std::vector<render::Rgba8> colours(surf.vertices.size(), render::kConditionPalette[0]);
  for (std::size_t v = 0; v < snap.condition.size() && v < colours.size(); ++v)
    colours[v] = render::kConditionPalette[static_cast<std::size_t>(snap.condition[v]) %
                                           render::kConditionPalette.size()];
  // Area-weighted vertex normals (outward), so spheres on cut-away walls hide with them.
  std::vector<Vec3> normals(surf.vertices.size());
  for (const auto& t : surf.triangles) {
    const Vec3 n =
        cross(surf.vertices[t[1]] - surf.vertices[t[0]], surf.vertices[t[2]] - surf.vertices[t[0]]);
    for (auto v : t) normals[v] += n;
  }
  for (auto& n : normals) n = normalized(n);
  spheres_.upload(surf.vertices, surf.radius, colours, shift, normals);

  const double marker = s.scene->bbox.diagonal() * 0.004;
  std::vector<Vec3> corner_points;
  for (auto v : snap.protected_vertices) corner_points.push_back(surf.vertices[v]);
  corners_.upload(corner_points, std::vector<double>(corner_points.size(), marker),
                  std::vector<render::Rgba8>(corner_points.size(), render::kCorner), shift);

  std::vector<Vec3> ends;
  ends.reserve(snap.protected_edges.size() * 2);
  for (const auto& [a, b] : snap.protected_edges) {
    ends.push_back(surf.vertices[a]);
    ends.push_back(surf.vertices[b]);
  }
  edges_.upload(
      ends, std::vector<render::Rgba8>(snap.protected_edges.size(), render::kProtectedEdge), shift);

  std::vector<Vec3> seed_points;
  std::vector<render::Rgba8> seed_colours;
  seed_points.reserve(snap.seed_pairs.size() * 2);
  for (const auto& p : snap.seed_pairs) {
    seed_points.push_back(p.inside);
    seed_colours.push_back(render::kSeedInside);
    seed_points.push_back(p.outside);
    seed_colours.push_back(render::kSeedOutside);
  }
  seeds_.upload(seed_points, std::vector<double>(seed_points.size(), marker * 0.6), seed_colours,
                shift);

  std::vector<std::uint8_t> mark(surf.triangles.size(), 0);
  for (auto t : snap.uncovered_triangles)
    if (t < mark.size()) mark[t] = 1;
  highlight_.upload(surf.vertices, surf.triangles,
                    std::vector<render::Rgba8>(surf.triangles.size(), render::kUncovered), shift,
                    mark);
}

render::View SceneView::make_view(const AppState& state, int width, int height,
                                  int left_margin) const {
  render::View v;
  if (left_margin > 0 && left_margin < width / 2) {
    v.x = left_margin;
    width -= left_margin;
  }
  v.width = width;
  v.height = height;
  v.view = state.camera.view();
  v.proj = state.camera.projection(static_cast<float>(width) / static_cast<float>(height));
  return v;
}

void SceneView::draw(const AppState& state, int width, int height, int left_margin) const {
  const render::View v = make_view(state, width, height, left_margin);
  renderer_.begin_frame(v);
  const Layers& l = state.layers;
  const bool snap = state.refinement.shown() != nullptr;
  // Opaque first, then the transparent layers (surface and spheres) over them.
  render::SurfaceStyle surface;
  surface.wireframe = l.wireframe;
  surface.cull_outward = l.cut_away;
  surface.alpha = l.surface_alpha;
  if (l.surface && surface.alpha >= 1.0f) renderer_.draw(surface_, v, surface);
  if (!snap || l.uncovered) {
    render::SurfaceStyle over = surface;
    over.overlay = true;
    over.alpha = 1.0f;
    over.wireframe = true;
    renderer_.draw(highlight_, v, over);
  }
  if (snap && l.protected_edges) {
    renderer_.draw(edges_, v, 2.5f);
    renderer_.draw(corners_, v, render::SphereStyle{});
  }
  if (snap && l.seeds) renderer_.draw(seeds_, v, render::SphereStyle{});
  if (state.slice.enabled) {
    render::SurfaceStyle fill;  // flat cells, outlined by their true edges (not the fans')
    renderer_.draw(slice_fill_, v, fill);
    renderer_.draw(slice_lines_, v, 1.0f);
  }
  if (l.surface && surface.alpha < 1.0f) renderer_.draw(surface_, v, surface);
  if (snap && l.spheres) {
    render::SphereStyle spheres;
    spheres.alpha = l.sphere_alpha;
    spheres.cull_outward = l.cut_away;
    renderer_.draw(spheres_, v, spheres);
  }
}

}  // namespace urbanvoro::gui
