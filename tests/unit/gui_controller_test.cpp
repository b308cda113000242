// The GUI's state and controller without a window (DESIGN.md testing tier 2):
// what a user sees change when they open files, toggle layers and move the camera.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <glm/glm.hpp>
#include <thread>

#include "app/gui/controller.h"
#include "core/config/case_file.h"
#include "core/io/read.h"
#include "core/pipeline/assembly_stage.h"

namespace urbanvoro::gui {
namespace {

// A two-patch soup: a unit square "Terrain" (2 triangles) and a triangle "Buildings".
TriangleSoup small_soup() {
  TriangleSoup s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1}};
  s.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 1, 4}};
  const auto terrain = s.patch_index("Terrain");
  const auto buildings = s.patch_index("Buildings");
  s.triangle_patch = {terrain, terrain, buildings};
  s.triangle_source.resize(3);
  return s;
}

// Stands in for read_surface + validate: "good*" loads, anything else fails as a
// reader would, with a message naming the file.
LoadResult fake_loader(const std::string& path) {
  LoadResult r;
  if (path.rfind("good", 0) == 0)
    r.scene = make_scene(path, small_soup(), true);
  else
    r.error = path + ":3: not a mesh file";
  return r;
}

TEST(GuiController, OpeningAFileMakesItTheSceneAndFramesIt) {
  AppState st;
  Controller c(st, fake_loader);
  ASSERT_TRUE(c.open("good.obj"));
  ASSERT_TRUE(st.scene);
  EXPECT_EQ(st.scene->surface.triangles.size(), 3u);
  ASSERT_EQ(st.scene->patches.size(), 2u);
  EXPECT_EQ(st.scene->patches[0].name, "Terrain");
  EXPECT_EQ(st.scene->patches[0].faces, 2u);
  EXPECT_DOUBLE_EQ(st.scene->patches[0].area, 1.0);
  EXPECT_EQ(st.scene->patches[1].faces, 1u);
  EXPECT_EQ(st.scene_version, 1u);
  EXPECT_FALSE(st.show_diagnostics);
  EXPECT_NE(st.status.find("3 triangles"), std::string::npos) << st.status;
  // Every corner of the bounding box projects inside the view, wide or tall.
  for (float aspect : {4.0f / 3.0f, 0.6f}) {
    const glm::mat4 vp = st.camera.projection(aspect) * st.camera.view();
    for (int i = 0; i < 8; ++i) {
      const Vec3 corner{i & 1 ? 1.0 : 0.0, i & 2 ? 1.0 : 0.0, i & 4 ? 1.0 : 0.0};
      const Vec3 p = corner - st.scene->shift;
      const glm::vec4 clip = vp * glm::vec4(p.x, p.y, p.z, 1.0f);
      ASSERT_GT(clip.w, 0);
      EXPECT_LE(std::abs(clip.x / clip.w), 1.0f);
      EXPECT_LE(std::abs(clip.y / clip.w), 1.0f);
      EXPECT_LE(std::abs(clip.z / clip.w), 1.0f);  // between the near and far planes
    }
  }
}

TEST(GuiController, ABadFileShowsDiagnosticsAndKeepsThePreviousScene) {
  AppState st;
  Controller c(st, fake_loader);
  ASSERT_TRUE(c.open("good.obj"));
  const auto before = st.scene;
  EXPECT_FALSE(c.open("broken.obj"));
  EXPECT_EQ(st.scene, before);
  EXPECT_EQ(st.scene_version, 1u);  // nothing re-uploaded
  EXPECT_TRUE(st.show_diagnostics);
  EXPECT_FALSE(st.last_load.ok);
  EXPECT_EQ(st.last_load.error, "broken.obj:3: not a mesh file");
  EXPECT_NE(st.status.find("previous scene stays loaded"), std::string::npos) << st.status;
  EXPECT_EQ(st.recent_files.size(), 1u);  // failures are not remembered
}

TEST(GuiController, AnEmptyPathIsRefusedWithAHint) {
  AppState st;
  Controller c(st, fake_loader);
  EXPECT_FALSE(c.open_path_field());
  EXPECT_NE(st.last_load.error.find("type a path"), std::string::npos);
}

TEST(GuiController, OpeningRunsOffTheUiThreadAndPollAdoptsTheScene) {
  // A loader that blocks until released stands in for a large city being
  // read and assembled: open_async returns at once and the UI keeps polling.
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  AppState st;
  Controller c(st, [released](const std::string& path) {
    released.wait();
    return fake_loader(path);
  });
  ASSERT_TRUE(c.open_async("good_city.obj"));
  EXPECT_TRUE(c.opening());
  EXPECT_NE(st.status.find("opening good_city.obj"), std::string::npos) << st.status;
  c.poll();
  EXPECT_FALSE(st.scene);  // still reading
  // A second open while one runs is refused and says why.
  EXPECT_FALSE(c.open_async("good_other.obj"));
  EXPECT_NE(st.status.find("still opening good_city.obj"), std::string::npos) << st.status;
  release.set_value();
  for (int i = 0; i < 2000 && c.opening(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    c.poll();
  }
  ASSERT_FALSE(c.opening());
  ASSERT_TRUE(st.scene);
  EXPECT_EQ(st.scene->source, "good_city.obj");
  EXPECT_TRUE(st.last_load.ok);
  EXPECT_EQ(st.recent_files.front(), "good_city.obj");
}

TEST(GuiController, AFailedAsynchronousOpenKeepsThePreviousScene) {
  AppState st;
  Controller c(st, fake_loader);
  ASSERT_TRUE(c.open("good.obj"));
  const auto before = st.scene;
  ASSERT_TRUE(c.open_async("broken.obj"));
  for (int i = 0; i < 2000 && c.opening(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    c.poll();
  }
  EXPECT_EQ(st.scene, before);
  EXPECT_EQ(st.last_load.error, "broken.obj:3: not a mesh file");
  EXPECT_TRUE(st.show_diagnostics);
}

TEST(GuiController, RecentFilesAreMostRecentFirstWithoutDuplicates) {
  AppState st;
  Controller c(st, fake_loader);
  for (int i = 0; i < 12; ++i) c.open("good" + std::to_string(i) + ".obj");
  c.open("good3.obj");
  ASSERT_EQ(st.recent_files.size(), AppState::kMaxRecent);
  EXPECT_EQ(st.recent_files[0], "good3.obj");
  EXPECT_EQ(st.recent_files[1], "good11.obj");
  EXPECT_EQ(std::count(st.recent_files.begin(), st.recent_files.end(), "good3.obj"), 1);
}

TEST(GuiController, LayersToggleByNameAndUnknownNamesAreRefused) {
  AppState st;
  Controller c(st, fake_loader);
  EXPECT_TRUE(st.layers.wireframe);
  EXPECT_TRUE(c.set_layer("wireframe", false));
  EXPECT_FALSE(st.layers.wireframe);
  EXPECT_TRUE(c.set_layer("cut_away", false));
  EXPECT_FALSE(st.layers.cut_away);
  EXPECT_FALSE(c.set_layer("wirefram", true));
  c.set_surface_alpha(7.0f);
  EXPECT_FLOAT_EQ(st.layers.surface_alpha, 1.0f);
  c.set_surface_alpha(0.0f);
  EXPECT_FLOAT_EQ(st.layers.surface_alpha, 0.05f);
}

TEST(GuiController, PatchColoursFollowThePaletteAndVisibilityBumpsTheStyle) {
  AppState st;
  Controller c(st, fake_loader);
  c.open("good.obj");
  auto colours = c.triangle_colours();
  ASSERT_EQ(colours.size(), 3u);
  EXPECT_EQ(colours[0], render::patch_colour(0));
  EXPECT_EQ(colours[1], render::patch_colour(0));
  EXPECT_EQ(colours[2], render::patch_colour(1));
  EXPECT_NE(render::patch_colour(0), render::patch_colour(1));
  const auto v = st.style_version;
  EXPECT_TRUE(c.set_patch_visible("Buildings", false));
  EXPECT_EQ(st.patch_visible[1], 0);
  EXPECT_GT(st.style_version, v);
  EXPECT_FALSE(c.set_patch_visible("Roof", false));
}

TEST(GuiController, AreaColouringSpansTheColourMap) {
  AppState st;
  Controller c(st, fake_loader);
  c.open("good.obj");
  c.set_colouring(SurfaceColouring::triangle_area);
  const auto colours = c.triangle_colours();
  // Terrain triangles have area 0.5, the building's 0.5*sqrt(1.25)≈0.56: the
  // smaller take the low end of the map, the larger the high end.
  EXPECT_EQ(colours[0], render::sequential_colour(0.0));
  EXPECT_EQ(colours[2], render::sequential_colour(1.0));
}

TEST(GuiController, PickFindsTheTriangleUnderTheCursorAndHonoursTheCutAway) {
  AppState st;
  Controller c(st, fake_loader);
  c.open("good.obj");
  c.set_view_angles(0.0f, 89.0f);  // looking down on the unit square
  // The square's outward normal (+z) faces the eye: cut away, as drawn.
  EXPECT_FALSE(c.pick(320, 240, 640, 480));
  EXPECT_FALSE(st.pick.hit);
  c.set_layer("cut_away", false);
  ASSERT_TRUE(c.pick(320, 240, 640, 480));
  EXPECT_FALSE(st.pick.sphere);
  EXPECT_EQ(st.pick.patch, "Terrain");
  EXPECT_LT(st.pick.triangle, 2u);
  EXPECT_NEAR(st.pick.point.x, 0.5, 0.02);
  EXPECT_NEAR(st.pick.point.y, 0.5, 0.02);
  EXPECT_NEAR(st.pick.point.z, 0.0, 1e-9);
  EXPECT_NE(st.pick.describe().find("Terrain"), std::string::npos);
  EXPECT_FALSE(c.pick(2, 2, 640, 480));  // the corner of the view shows background
  c.set_patch_visible("Terrain", false);
  EXPECT_FALSE(c.pick(320, 240, 640, 480));  // hidden patches cannot be picked
}

TEST(GuiCamera, OrbitClampsPitchAndZoomStaysPositive) {
  OrbitCamera cam;
  BoundingBox box;
  box.add({-1, -1, -1});
  box.add({1, 1, 1});
  cam.fit(box);
  cam.orbit(0, 500);
  EXPECT_FLOAT_EQ(cam.pitch_deg, 89.0f);
  const float d = cam.distance;
  cam.zoom(0.5f);
  EXPECT_FLOAT_EQ(cam.distance, d * 0.5f);
  cam.zoom(-1.0f);
  EXPECT_FLOAT_EQ(cam.distance, d * 0.5f);
}

TEST(GuiCamera, PanMovesTheTargetAcrossTheView) {
  OrbitCamera cam;
  BoundingBox box;
  box.add({-1, -1, -1});
  box.add({1, 1, 1});
  cam.fit(box);
  const glm::vec3 before = cam.target;
  cam.pan(100, 0, 500);
  const glm::vec3 moved = cam.target - before;
  const glm::vec3 forward = glm::normalize(cam.target - cam.eye());
  EXPECT_GT(glm::length(moved), 0.1f);
  EXPECT_NEAR(glm::dot(moved, forward), 0.0f, 1e-4f);  // within the view plane
}

TEST(GuiLoad, ReadsASampleThroughTheRealReader) {
  AppState st;
  Controller c(st);  // read_surface (+ validate once it is in the core)
  ASSERT_TRUE(c.open(URBANVORO_DATA_DIR "/city4cfd/single_building.obj")) << st.status;
  ASSERT_EQ(st.scene->patches.size(), 7u);
  EXPECT_EQ(st.scene->patches[0].name, "Terrain");
  EXPECT_EQ(st.scene->patches[1].name, "Buildings");
  EXPECT_EQ(st.scene->surface.triangles.size(), 316u);
}

TEST(GuiLoad, AMissingFileIsReportedWithItsName) {
  AppState st;
  Controller c(st);
  EXPECT_FALSE(c.open("/nonexistent/city.obj"));
  EXPECT_NE(st.last_load.error.find("/nonexistent/city.obj"), std::string::npos)
      << st.last_load.error;
  EXPECT_FALSE(st.scene);
}

TEST(GuiLoad, OpensTheBundledCaseFileWithItsParameters) {
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(URBANVORO_SOURCE_DIR "/assets/samples/two_buildings/case.json")) << st.status;
  const Scene& s = *st.scene;
  EXPECT_TRUE(s.from_case_file);
  EXPECT_EQ(s.patches[1].name, "Buildings");
  EXPECT_DOUBLE_EQ(s.config.params_for("Buildings").max_triangle_area, 20.0);
  EXPECT_DOUBLE_EQ(s.config.params_for("Terrain").max_triangle_area, 60.0);
}

TEST(GuiLoad, ABadCaseFileNamesTheJsonPathAndKeepsTheScene) {
  const auto dir = std::filesystem::temp_directory_path() / "urbanvoro_gui_test_case";
  std::filesystem::create_directories(dir);
  const auto file = dir / "typo.json";
  std::ofstream(file) << R"({"input": ")" URBANVORO_DATA_DIR
                         R"(/city4cfd/single_building.obj", "lipshitz": 0.5})";
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(URBANVORO_DATA_DIR "/city4cfd/single_building.obj"));
  const auto before = st.scene;
  EXPECT_FALSE(c.open(file.string()));
  EXPECT_EQ(st.scene, before);
  EXPECT_NE(st.last_load.error.find("lipshitz"), std::string::npos) << st.last_load.error;
  EXPECT_TRUE(st.show_diagnostics);
  std::filesystem::remove_all(dir);
}

// Raw City4CFD output (building bottoms duplicating the terrain, shared walls)
// is what users open first; the GUI assembles it as `urbanvoro mesh` does.
const char* kDelftLod12 = URBANVORO_DATA_DIR "/real/delft_city4cfd/Delft_lod12.obj";

TEST(GuiLoad, RawCity4CfdOutputIsAssembledIntoTheSceneLikeMeshDoes) {
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(kDelftLod12)) << st.status;
  const Scene& s = *st.scene;
  EXPECT_TRUE(s.validated);
  ASSERT_TRUE(s.domain);
  const Diagnostic* note = st.last_load.diagnostics.find("assembled", Severity::info);
  ASSERT_NE(note, nullptr);
  EXPECT_NE(note->message.find("raw City4CFD output"), std::string::npos) << note->message;
  // The scene is the domain the CLI's assembly makes, patch for patch.
  CaseConfig config;
  config.inputs = {kDelftLod12};
  TriangleSoup input = read_surface(config.inputs, read_options(config));
  const std::vector<std::string> input_patches = input.patch_names;
  AssembleResult direct = assemble(std::move(input), assemble_options(config));
  ASSERT_TRUE(direct.valid());
  EXPECT_EQ(s.surface.triangles.size(), direct.validation.domain.surface.triangles.size());
  std::vector<std::string> names;
  for (const auto& p : s.patches) names.push_back(p.name);
  ASSERT_GE(input_patches.size(), 3u);
  for (const auto& want : input_patches)
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
}

TEST(GuiLoad, RawOutputWithAssemblyOffIsRejectedWithItsDiagnostics) {
  const auto dir = std::filesystem::temp_directory_path() / "urbanvoro_gui_test_raw";
  std::filesystem::create_directories(dir);
  const auto file = dir / "off.json";
  std::ofstream(file) << R"({"input": ")" << kDelftLod12 << R"(", "assembly": {"mode": "off"}})";
  AppState st;
  Controller c(st);
  EXPECT_FALSE(c.open(file.string()));
  EXPECT_FALSE(st.scene);
  ASSERT_TRUE(st.last_load.rejected);
  EXPECT_FALSE(st.last_load.rejected->highlight_faces.empty());
  EXPECT_NE(st.last_load.diagnostics.find("non_manifold_edge", Severity::error), nullptr);
  EXPECT_EQ(st.last_load.diagnostics.find("assembled"), nullptr);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace urbanvoro::gui
