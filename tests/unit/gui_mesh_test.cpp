// The GUI's Voronoi stage and its cross-sections, camera views and the wind
// case export, driven through the Controller as the panels and scripts do
// (DESIGN.md testing tier 2), on the bundled single_block sample: a 60 x 40 x
// 30 m box with one 20 x 10 x 12 m building.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "app/gui/controller.h"

namespace urbanvoro::gui {
namespace {

namespace fs = std::filesystem;
const std::string kSample = URBANVORO_SOURCE_DIR "/assets/samples/single_block/case.json";

template <class Busy>
void wait_while(Controller& c, Busy busy) {
  const auto t0 = std::chrono::steady_clock::now();
  c.poll();
  while (busy()) {
    ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(120)) << "hangs";
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    c.poll();
  }
}

// Opens the sample in a fresh GUI state and exports it into `dir` (emptied
// first) as the Export panel does; returns the state after the export ended.
void export_sample(AppState& st, const fs::path& dir, bool wind) {
  fs::remove_all(dir);
  Controller c(st);
  ASSERT_TRUE(c.open(kSample));
  ASSERT_TRUE(c.export_mesh(dir.string(), false, wind));
  EXPECT_EQ(st.exporting.wind, wind);
  wait_while(c, [&] { return c.exporting(); });
  ASSERT_TRUE(st.exporting.ok) << st.exporting.error;
}

// One converged refinement and its mesh, shared by the tests (a few seconds).
class GuiMesh : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    state_ = new AppState;
    controller_ = new Controller(*state_);
    ASSERT_TRUE(controller_->open(kSample)) << state_->status;
    ASSERT_FALSE(controller_->build_mesh());  // nothing refined yet
    ASSERT_TRUE(controller_->refine_run());
    wait_while(*controller_, [] { return controller_->refining(); });
    ASSERT_TRUE(state_->refinement.history.back()->converged);
    ASSERT_TRUE(controller_->build_mesh());
    EXPECT_TRUE(controller_->building_mesh());
    wait_while(*controller_, [] { return controller_->building_mesh(); });
    ASSERT_TRUE(state_->mesh.built) << state_->mesh.error;
  }
  static void TearDownTestSuite() {
    delete controller_;
    delete state_;
  }
  static AppState* state_;
  static Controller* controller_;
};
AppState* GuiMesh::state_ = nullptr;
Controller* GuiMesh::controller_ = nullptr;

// Cut polygons on the plane z = `z` (user coordinates).
void show_horizontal_cut(Controller& c, double z) {
  c.set_slice_mode(SliceMode::polygons);
  c.set_slice_axis(2);
  c.set_slice_offset(z);
  c.set_slice_enabled(true);
}

double total_area(const MeshSlice& s) {
  double a = 0;
  for (std::size_t i = 0; i < s.size(); ++i) a += s.area(i);
  return a;
}

TEST_F(GuiMesh, TheMeshIsBuiltFromTheShownIterationWithItsQuality) {
  const BuiltMesh& b = *state_->mesh.built;
  EXPECT_EQ(b.iteration, state_->refinement.history.back()->report.iteration);
  EXPECT_TRUE(b.converged);
  EXPECT_GT(b.interior_sites, 0u);
  ASSERT_GT(b.mesh.cell_count, 100u);
  ASSERT_EQ(b.cell_volume.size(), b.mesh.cell_count);
  double volume = 0, worst = 0;
  for (std::size_t c = 0; c < b.mesh.cell_count; ++c) {
    EXPECT_GT(b.cell_volume[c], 0) << "cell " << c;
    volume += b.cell_volume[c];
    worst = std::max(worst, b.cell_non_orthogonality_deg[c]);
  }
  EXPECT_NEAR(volume, 60.0 * 40 * 30 - 20.0 * 10 * 12, 1e-6 * volume);  // the fluid volume
  EXPECT_DOUBLE_EQ(worst, b.max_non_orthogonality_deg);
}

// What a user inspects in the preview is what the export writes: the same
// stages (interior and vertex sites, the skewness repair), so the same cells,
// faces and quality figures as report.json of an export of that iteration.
TEST_F(GuiMesh, ThePreviewIsTheMeshThatExportWrites) {
  const fs::path dir = fs::temp_directory_path() / "urbanvoro_gui_preview_test";
  AppState st;
  ASSERT_NO_FATAL_FAILURE(export_sample(st, dir, false));
  std::ifstream in(dir / "report.json");
  const nlohmann::json r = nlohmann::json::parse(in);
  const BuiltMesh& b = *state_->mesh.built;
  EXPECT_EQ(r["refinement"]["iterations"].get<int>(), b.iteration);
  EXPECT_EQ(r["mesh"]["cells"].get<std::size_t>(), b.mesh.cell_count);
  EXPECT_EQ(r["mesh"]["points"].get<std::size_t>(), b.mesh.points.size());
  EXPECT_EQ(r["mesh"]["faces"].get<std::size_t>(), b.mesh.face_count());
  EXPECT_EQ(r["seeds"]["interior"].get<std::size_t>(), b.interior_sites);
  EXPECT_NEAR(r["quality"]["max_skewness"].get<double>(), b.max_skewness, 1e-9);
  EXPECT_NEAR(r["quality"]["max_non_orthogonality_deg"].get<double>(), b.max_non_orthogonality_deg,
              1e-9);
  fs::remove_all(dir);
}

TEST_F(GuiMesh, AHorizontalSliceThroughTheBuildingIsTheDomainMinusItsFootprint) {
  Controller& c = *controller_;
  c.set_slice_mode(SliceMode::polygons);
  c.set_slice_axis(2);
  c.set_slice_offset(6.0);  // user coordinates: z = 6 m, through the 12 m building
  c.set_slice_enabled(true);
  const MeshSlice& s = state_->slice.polygons;
  // The cells cut by the plane, counted independently: points strictly on
  // both sides (a cell touching it in a vertex or an edge is not cut).
  const PolyMesh& m = state_->mesh.built->mesh;
  const double z_local = 6.0 - m.origin.z;
  std::vector<std::uint8_t> below(m.cell_count, 0), above(m.cell_count, 0);
  for (std::size_t f = 0; f < m.face_count(); ++f)
    for (std::uint32_t k = m.face_offsets[f]; k < m.face_offsets[f + 1]; ++k) {
      const double z = m.points[m.face_points[k]].z;
      if (z == z_local) continue;
      (z > z_local ? above : below)[m.owner[f]] = 1;
      if (f < m.internal_face_count()) (z > z_local ? above : below)[m.neighbour[f]] = 1;
    }
  std::size_t cut = 0;
  for (std::size_t i = 0; i < m.cell_count; ++i) cut += below[i] && above[i];
  EXPECT_GT(cut, 20u);
  EXPECT_EQ(s.size(), cut);
  std::set<std::uint32_t> cells(s.cell.begin(), s.cell.end());
  EXPECT_EQ(cells.size(), s.size());  // Voronoi cells are convex: one polygon each
  // The boundary faces lie on the surface, so the section is the domain's.
  EXPECT_NEAR(total_area(s), 60.0 * 40 - 20.0 * 10, 1e-6 * 2200);
  for (const Vec3& p : s.points) EXPECT_NEAR(p.z, z_local, 1e-9);
  // Above the building: the whole box.
  c.set_slice_offset(20.0);
  EXPECT_NEAR(total_area(state_->slice.polygons), 60.0 * 40, 1e-6 * 2400);
  // Off: nothing drawn.
  c.set_slice_enabled(false);
  EXPECT_EQ(state_->slice.polygons.size(), 0u);
}

// On a large mesh the section is cut on a worker thread (dragging the plane
// froze the window beyond ~300 000 cells): the UI keeps drawing the previous
// section until the newest one is done, and what it then shows is exactly the
// section of the plane last set, however many positions were asked for.
TEST_F(GuiMesh, ALargeMeshIsSlicedOffTheUiThreadAndEndsOnTheLastPlane) {
  Controller& c = *controller_;
  show_horizontal_cut(c, 2.0);
  const std::vector<std::uint32_t> at2 = state_->slice.polygons.cell;
  ASSERT_FALSE(at2.empty());
  c.set_async_slice_cells(0);  // treat the sample as large
  c.set_slice_offset(6.0);
  EXPECT_TRUE(c.slicing());
  EXPECT_EQ(state_->slice.polygons.cell, at2);  // the section drawn stays until the new one is cut
  wait_while(c, [&] { return c.slicing(); });
  const PolyMesh& m = state_->mesh.built->mesh;
  const MeshSlice at6 = slice_mesh(m, {{0, 0, 1}, 6.0 - m.origin.z});
  ASSERT_GT(at6.size(), 20u);
  EXPECT_EQ(state_->slice.polygons.cell, at6.cell);
  // A drag: many positions in a row; until polled, the section at 6 m stays.
  for (int i = 0; i <= 100; ++i) c.set_slice_offset(1.0 + 0.2 * i);
  c.set_slice_offset(20.0);
  EXPECT_TRUE(c.slicing());
  EXPECT_EQ(state_->slice.polygons.cell, at6.cell);
  wait_while(c, [&] { return c.slicing(); });
  const MeshSlice at20 = slice_mesh(m, {{0, 0, 1}, 20.0 - m.origin.z});
  EXPECT_EQ(state_->slice.polygons.cell, at20.cell);
  EXPECT_EQ(state_->slice.polygons.offsets, at20.offsets);
  ASSERT_EQ(state_->slice.polygons.points.size(), at20.points.size());
  for (std::size_t k = 0; k < at20.points.size(); ++k)
    EXPECT_EQ(state_->slice.polygons.points[k], at20.points[k]);
  // Turning the slice off while a section is being cut drops it.
  c.set_slice_offset(6.0);
  c.set_slice_enabled(false);
  EXPECT_FALSE(c.slicing());
  c.wait_for_slice();
  c.poll();
  EXPECT_EQ(state_->slice.polygons.size(), 0u);
  // Back to the UI thread: the section is there at once.
  c.set_async_slice_cells(std::size_t(1) << 40);
  c.set_slice_enabled(true);
  EXPECT_FALSE(c.slicing());
  EXPECT_EQ(state_->slice.polygons.cell, at6.cell);
  c.set_slice_enabled(false);
}

TEST_F(GuiMesh, AFreePlaneIsNormalisedAndItsSectionCrossesTheBox) {
  Controller& c = *controller_;
  EXPECT_FALSE(c.set_slice_normal({0, 0, 0}));
  ASSERT_TRUE(c.set_slice_normal({2, 0, 2}));  // x + z = const, 45 degrees
  EXPECT_EQ(state_->slice.axis, 3);
  EXPECT_NEAR(length(state_->slice.normal), 1.0, 1e-12);
  c.set_slice_mode(SliceMode::polygons);
  // x + z = 70 (offset of the unit normal: 70 / sqrt 2) runs from (x 40, z 30) to
  // (x 60, z 10) and misses the building (x + z <= 52 there).
  c.set_slice_offset(70.0 / std::sqrt(2.0));
  c.set_slice_enabled(true);
  // A 40 m deep strip of the plane from (x=40, z=30) to (x=60, z=10): 40 * 20 sqrt 2.
  EXPECT_NEAR(total_area(state_->slice.polygons), 40.0 * 20.0 * std::sqrt(2.0), 1e-6 * 1131);
  c.set_slice_axis(2);
}

TEST_F(GuiMesh, CellsModeShowsTheCellsBehindThePlaneColouredByAMeasure) {
  Controller& c = *controller_;
  c.set_slice_axis(0);
  c.set_slice_offset(30.0);
  c.set_slice_mode(SliceMode::cells);
  c.set_slice_enabled(true);
  const BuiltMesh& b = *state_->mesh.built;
  std::size_t behind = 0;
  for (const Vec3& p : b.cell_centre) behind += p.x + b.mesh.origin.x < 30.0;
  EXPECT_EQ(state_->slice.cells_behind.size(), behind);
  EXPECT_GT(behind, 10u);
  EXPECT_LT(behind, b.mesh.cell_count);
  c.set_cell_measure(CellMeasure::skewness);
  EXPECT_DOUBLE_EQ(state_->slice.measure_hi, b.max_skewness);
  c.set_cell_measure(CellMeasure::volume);
  EXPECT_TRUE(state_->slice.measure_log);
  EXPECT_NEAR(state_->slice.measure_lo, std::log10(b.min_cell_volume), 1e-9);
  EXPECT_NEAR(state_->slice.measure_hi, std::log10(b.max_cell_volume), 1e-9);
  c.set_cell_measure(CellMeasure::non_orthogonality);
  EXPECT_DOUBLE_EQ(state_->slice.measure_hi, b.max_non_orthogonality_deg);
  // Only the worst cells: those at or above 30 degrees.
  c.set_cell_threshold(30);
  std::size_t bad = 0;
  for (std::size_t i = 0; i < b.mesh.cell_count; ++i)
    bad += b.cell_centre[i].x + b.mesh.origin.x < 30.0 && b.cell_non_orthogonality_deg[i] >= 30;
  EXPECT_EQ(state_->slice.cells_behind.size(), bad);
  EXPECT_LT(bad, behind);
  for (auto i : state_->slice.cells_behind) EXPECT_GE(b.cell_non_orthogonality_deg[i], 30);
  c.set_cell_threshold(0);
  EXPECT_EQ(state_->slice.cells_behind.size(), behind);
  c.set_slice_mode(SliceMode::polygons);
}

TEST_F(GuiMesh, DraggingMovesThePlaneAlongItsNormalOnScreen) {
  Controller& c = *controller_;
  c.fit();
  c.set_view_angles(-90, 0);  // looking along +y: x to the right on screen
  c.set_slice_axis(0);
  c.set_slice_offset(30.0);
  const double before = state_->slice.offset;
  c.drag_slice(40, 0, 800, 600);
  const double right = state_->slice.offset;
  EXPECT_GT(right, before + 1.0) << "a drag to the right moves an x-plane towards +x";
  c.drag_slice(-40, 0, 800, 600);
  EXPECT_NEAR(state_->slice.offset, before, 1e-3 * 60);
  c.drag_slice(0, 50, 800, 600);  // across the normal's direction on screen: no move
  EXPECT_NEAR(state_->slice.offset, before, 1e-3 * 60);
}

TEST_F(GuiMesh, FrameSelectionFramesThePickThenTheSlice) {
  Controller& c = *controller_;
  c.fit();
  const float whole = state_->camera.distance;
  c.set_slice_axis(2);
  c.set_slice_offset(6.0);
  c.set_slice_enabled(true);
  state_->pick = PickInfo{};
  c.frame_selection();  // no pick: the slice, as wide as the box
  EXPECT_LT(state_->camera.distance, whole * 1.01f);
  ASSERT_TRUE(c.pick(400, 300, 800, 600)) << "the view centre shows the domain";
  c.frame_selection();
  EXPECT_LT(state_->camera.distance, whole * 0.35f) << "one triangle fills the view";
  c.set_slice_enabled(false);
}

TEST_F(GuiMesh, PickingACutPolygonShowsItsCellAndMeasures) {
  Controller& c = *controller_;
  show_horizontal_cut(c, 6.0);
  c.fit();
  c.set_view_angles(-90, 89);  // from above: the Top is cut away, the slice is the first hit
  c.set_layer("spheres", false);
  // Left of the building (which rises above the plane in the middle).
  ASSERT_TRUE(c.pick(300, 300, 800, 600));
  const PickInfo& p = state_->pick;
  ASSERT_GE(p.cell, 0) << p.describe();
  EXPECT_NEAR(p.point.z, 6.0, 1e-6);
  const BuiltMesh& b = *state_->mesh.built;
  EXPECT_EQ(p.cell_volume, b.cell_volume[static_cast<std::size_t>(p.cell)]);
  EXPECT_EQ(p.cell_skewness, b.cell_skewness[static_cast<std::size_t>(p.cell)]);
  // The hit point lies in that cell's polygon, the one the slice has for it.
  const MeshSlice& s = state_->slice.polygons;
  const auto it = std::find(s.cell.begin(), s.cell.end(), static_cast<std::uint32_t>(p.cell));
  ASSERT_NE(it, s.cell.end());
  BoundingBox box;
  const auto i = static_cast<std::size_t>(it - s.cell.begin());
  for (std::uint32_t k = s.offsets[i]; k < s.offsets[i + 1]; ++k)
    box.add(s.points[k] + b.mesh.origin);
  EXPECT_TRUE(p.point.x >= box.min.x - 1e-9 && p.point.x <= box.max.x + 1e-9);
  EXPECT_TRUE(p.point.y >= box.min.y - 1e-9 && p.point.y <= box.max.y + 1e-9);
  EXPECT_NE(p.describe().find("Voronoi cell"), std::string::npos);
  c.set_slice_enabled(false);
  ASSERT_TRUE(c.pick(300, 300, 800, 600));
  EXPECT_EQ(state_->pick.cell, -1) << "without the slice the terrain is hit";
  EXPECT_EQ(state_->pick.patch, "Terrain");
  c.set_layer("spheres", true);
}

TEST(GuiMeshBuild, AnUnconvergedIterationIsExplainedAndAParameterEditDropsTheMesh) {
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(kSample));
  ASSERT_TRUE(c.refine_step(1));
  wait_while(c, [&] { return c.refining(); });
  ASSERT_FALSE(st.refinement.history.back()->converged);
  ASSERT_TRUE(c.build_mesh());
  wait_while(c, [&] { return c.building_mesh(); });
  if (!st.mesh.built) {  // the first iteration's seeds cannot enclose the interior
    EXPECT_NE(st.mesh.error.find("refine to convergence first"), std::string::npos)
        << st.mesh.error;
  }
  ASSERT_TRUE(c.refine_run());
  wait_while(c, [&] { return c.refining(); });
  ASSERT_TRUE(c.build_mesh());
  wait_while(c, [&] { return c.building_mesh(); });
  ASSERT_TRUE(st.mesh.built) << st.mesh.error;
  EXPECT_TRUE(st.mesh.error.empty());
  c.set_slice_enabled(true);
  EXPECT_GT(st.slice.polygons.size(), 0u);
  // New parameters: the iterations are re-run, so their old mesh is dropped.
  ASSERT_EQ(c.set_parameter("patch.Buildings.max_triangle_area", 5.0), "");
  EXPECT_FALSE(st.mesh.built);
  EXPECT_EQ(st.slice.polygons.size(), 0u);
  wait_while(c, [&] { return c.refining(); });
}

TEST(GuiSliceOutline, ThePlaneIsOutlinedInTheDomainBoxBeforeAnyMesh) {
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(kSample));
  c.set_slice_axis(2);
  c.set_slice_offset(6.0);
  std::vector<Vec3> o = c.slice_outline();
  ASSERT_EQ(o.size(), 4u);
  BoundingBox box;
  for (const Vec3& p : o) box.add(p + st.scene->surface.origin);
  EXPECT_NEAR(box.max.x - box.min.x, 60.0, 1e-9);
  EXPECT_NEAR(box.max.y - box.min.y, 40.0, 1e-9);
  EXPECT_NEAR(box.min.z, 6.0, 1e-9);
  EXPECT_NEAR(box.max.z, 6.0, 1e-9);
  ASSERT_TRUE(c.set_slice_normal({1, 1, 1}));
  c.set_slice_offset(std::sqrt(3.0) * 3.0);  // x + y + z = 9: the triangle cut off a corner
  EXPECT_EQ(c.slice_outline().size(), 3u);
  c.set_slice_offset(-5);  // beyond the box
  EXPECT_TRUE(c.slice_outline().empty());
}

TEST(GuiViews, ASavedViewIsRestoredFromTheFileNextToTheCase) {
  const fs::path dir = fs::temp_directory_path() / "urbanvoro_gui_views_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path sample = fs::path(kSample).parent_path();
  fs::copy_file(sample / "case.json", dir / "case.json");
  fs::copy_file(sample / "single_block.obj", dir / "single_block.obj");
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open((dir / "case.json").string()));
  EXPECT_TRUE(c.view_names().empty());
  c.set_view_angles(12, 34);
  c.zoom(0.5f);
  const OrbitCamera saved = st.camera;
  EXPECT_EQ(c.save_view("street"), "");
  EXPECT_TRUE(fs::exists(dir / "case.json.views.json"));
  c.fit();
  EXPECT_NE(st.camera.distance, saved.distance);
  // A new session reads it back.
  AppState st2;
  Controller c2(st2);
  ASSERT_TRUE(c2.open((dir / "case.json").string()));
  EXPECT_EQ(c2.view_names(), std::vector<std::string>{"street"});
  EXPECT_EQ(c2.restore_view("street"), "");
  EXPECT_NEAR(st2.camera.yaw_deg, saved.yaw_deg, 1e-4);
  EXPECT_NEAR(st2.camera.pitch_deg, saved.pitch_deg, 1e-4);
  EXPECT_NEAR(st2.camera.distance, saved.distance, 1e-3);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(st2.camera.target[k], saved.target[k], 1e-3);
  EXPECT_NE(c2.restore_view("nope").find("no view named 'nope'"), std::string::npos);
  // A broken file is named, not a crash.
  std::ofstream(dir / "case.json.views.json") << "{ not json";
  EXPECT_NE(c2.restore_view("street").find("case.json.views.json"), std::string::npos);
  EXPECT_NE(c2.save_view("x").find("not a views file"), std::string::npos);
  fs::remove_all(dir);
}

TEST(GuiColouring, LimitingConditionColoursEachTriangleByItsSmallestSphere) {
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(kSample));
  c.set_colouring(SurfaceColouring::limiting_condition);
  // Before refinement there are no spheres: patch colours.
  auto colours = c.triangle_colours();
  ASSERT_FALSE(colours.empty());
  EXPECT_EQ(colours[0], render::patch_colour(st.scene->surface.triangle_patch[0]));
  ASSERT_TRUE(c.refine_step(2));
  wait_while(c, [&] { return c.refining(); });
  const RefinementSnapshot& s = *st.refinement.shown();
  colours = c.triangle_colours();
  ASSERT_EQ(colours.size(), s.surface.triangles.size());
  std::set<int> seen;
  for (std::size_t t = 0; t < colours.size(); ++t) {
    std::uint32_t v = s.surface.triangles[t][0];
    for (auto w : s.surface.triangles[t])
      if (s.surface.radius[w] < s.surface.radius[v]) v = w;
    const int cond = static_cast<int>(s.condition[v]);
    seen.insert(cond);
    ASSERT_EQ(colours[t], render::kConditionPalette[cond]) << "triangle " << t;
  }
  EXPECT_GE(seen.size(), 2u) << "a refined urban surface has more than one limiting condition";
}

TEST(GuiExport, TheWindCaseIsWrittenNextToThePolyMeshWithTheReportSummary) {
  const fs::path dir = fs::temp_directory_path() / "urbanvoro_gui_wind_test";
  AppState st;
  ASSERT_NO_FATAL_FAILURE(export_sample(st, dir, true));
  for (const char* f : {"0/U", "0/p", "0/k", "0/epsilon", "0/nut", "constant/transportProperties",
                        "constant/turbulenceProperties", "system/controlDict", "system/fvSchemes",
                        "system/fvSolution", "system/decomposeParDict", "constant/polyMesh/owner"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  std::ifstream control(dir / "system/controlDict");
  std::string text((std::istreambuf_iterator<char>(control)), {});
  EXPECT_NE(text.find("simpleFoam"), std::string::npos);
  EXPECT_NE(st.exporting.summary.find("cells"), std::string::npos) << st.exporting.summary;
  EXPECT_NE(st.exporting.summary.find("non-orthogonality max"), std::string::npos);
  EXPECT_NE(st.exporting.summary.find("wind case"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace urbanvoro::gui
