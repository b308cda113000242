// The controller driving the real Refiner on its worker thread, on the
// bundled samples: what a user sees when stepping, running, scrubbing the
// timeline, editing a patch's maximum area and opening an invalid input.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "app/gui/controller.h"

namespace urbanvoro::gui {
namespace {

const std::string kSample = URBANVORO_SOURCE_DIR "/assets/samples/single_block/case.json";

// Polls like the main loop does (once per "frame") until the engine is idle.
void wait_idle(Controller& c) {
  const auto t0 = std::chrono::steady_clock::now();
  c.poll();
  while (c.refining()) {
    ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(90)) << "engine hangs";
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    c.poll();
  }
}

std::size_t triangles_on(const RefinementSnapshot& s, const std::string& patch) {
  std::size_t n = 0;
  for (auto p : s.surface.triangle_patch) n += s.surface.patch_names[p] == patch;
  return n;
}

TEST(GuiRefine, StepPublishesOneIterationAndTheViewFollowsIt) {
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(kSample)) << st.status;
  ASSERT_TRUE(st.scene->validated);
  EXPECT_EQ(st.refinement.shown(), nullptr);
  ASSERT_TRUE(c.refine_step(1));
  wait_idle(c);
  ASSERT_EQ(st.refinement.history.size(), 1u);
  ASSERT_NE(st.refinement.shown(), nullptr);
  EXPECT_EQ(st.refinement.shown()->report.iteration, 1);
  // The view draws the refined triangulation now, one colour per triangle.
  EXPECT_EQ(c.triangle_colours().size(), st.refinement.shown()->surface.triangles.size());
  EXPECT_EQ(st.refinement.shown()->surface.radius.size(),
            st.refinement.shown()->surface.vertices.size());
}

TEST(GuiRefine, RunConvergesAndTheTimelineScrubsBack) {
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(kSample));
  ASSERT_TRUE(c.refine_run());
  wait_idle(c);
  const auto& h = st.refinement.history;
  ASSERT_GE(h.size(), 2u);
  EXPECT_TRUE(st.refinement.finished);
  EXPECT_TRUE(h.back()->converged) << st.status;
  EXPECT_EQ(h.back()->uncovered_triangles.size(), 0u);
  EXPECT_GT(h.front()->uncovered_triangles.size(), 0u);
  for (std::size_t i = 1; i < h.size(); ++i)
    EXPECT_EQ(h[i]->report.iteration, h[i - 1]->report.iteration + 1);
  EXPECT_EQ(st.refinement.selected, static_cast<int>(h.size()) - 1);
  c.select_iteration(0);
  EXPECT_EQ(st.refinement.shown(), h.front().get());
  EXPECT_FALSE(st.refinement.follow_latest);
  c.select_iteration(-1);
  EXPECT_EQ(c.triangle_colours().size(), st.scene->surface.triangles.size());
  c.refine_reset();
  EXPECT_TRUE(st.refinement.history.empty());
}

TEST(GuiRefine, ASmallerMaximumAreaOnAPatchReRunsWithMoreTrianglesThere) {
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(kSample));
  ASSERT_TRUE(c.refine_run());
  wait_idle(c);
  ASSERT_FALSE(st.refinement.history.empty());
  const std::size_t before = triangles_on(*st.refinement.history.back(), "Buildings");
  EXPECT_EQ(c.set_parameter("patch.Buildings.max_triangle_area", 2.5), "");
  EXPECT_DOUBLE_EQ(st.config.params_for("Buildings").max_triangle_area, 2.5);
  wait_idle(c);  // the edit restarted the engine from the input
  ASSERT_FALSE(st.refinement.history.empty());
  EXPECT_EQ(st.refinement.history.front()->report.iteration, 1);
  EXPECT_TRUE(st.refinement.history.back()->converged);
  const std::size_t after = triangles_on(*st.refinement.history.back(), "Buildings");
  EXPECT_GT(after, before * 2) << "before " << before << ", after " << after;
}

TEST(GuiRefine, PickingASphereShowsItsVertexRadiusAndLimitingCondition) {
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(kSample));
  ASSERT_TRUE(c.refine_run());
  wait_idle(c);
  ASSERT_TRUE(st.layers.spheres);
  // The first pixel from the centre outwards whose ray meets a sphere before
  // a triangle (which one does depends on the refined surface).
  bool found = false;
  for (int k = 0; k <= 200 && !found; k += 10)
    for (int dx : {0, k, -k})
      for (int dy : {0, k, -k})
        if (!found && c.pick(320.0f + dx, 240.0f + dy, 640, 480) && st.pick.sphere) found = true;
  ASSERT_TRUE(found) << "no pixel within 200 of the centre picks a sphere";
  const PickInfo& p = st.pick;
  EXPECT_TRUE(p.sphere);
  ASSERT_GE(p.vertex, 0);
  const RefinementSnapshot& snap = *st.refinement.shown();
  EXPECT_DOUBLE_EQ(p.radius, snap.surface.radius[static_cast<std::size_t>(p.vertex)]);
  EXPECT_EQ(p.condition, to_string(snap.condition[static_cast<std::size_t>(p.vertex)]));
  // The hit lies on that sphere.
  const Vec3 centre =
      snap.surface.vertices[static_cast<std::size_t>(p.vertex)] + snap.surface.origin;
  EXPECT_NEAR(distance(p.point, centre), p.radius, 1e-6 * (1 + p.radius));
  c.set_layer("spheres", false);
  ASSERT_TRUE(c.pick(320, 240, 640, 480));
  EXPECT_FALSE(st.pick.sphere);
  EXPECT_FALSE(st.pick.condition.empty());  // the nearest corner's condition
}

TEST(GuiRefine, AbsurdParametersAreRefusedWithTheReason) {
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(kSample));
  const double L = st.config.lipschitz;
  const std::string err = c.set_parameter("lipschitz", 1.5);
  EXPECT_NE(err.find("lipschitz"), std::string::npos) << err;
  EXPECT_DOUBLE_EQ(st.config.lipschitz, L);
  EXPECT_NE(c.set_parameter("patch.Roof.max_triangle_area", 1).find("no patch named 'Roof'"),
            std::string::npos);
  EXPECT_NE(c.set_parameter("patch.Buildings.max_triangle_area", -3), "");
  EXPECT_NE(c.set_parameter("lipshitz", 0.5).find("unknown parameter"), std::string::npos);
}

TEST(GuiRefine, CancelInterruptsTheRunningStepAndSteppingGoesOnFromTheLastIteration) {
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(kSample));
  // Fine triangles everywhere, so the run is still going when cancelled.
  ASSERT_EQ(c.set_parameter("patch.*.max_triangle_area", 0.5), "");
  ASSERT_EQ(c.set_parameter("patch.Buildings.max_triangle_area", 0.5), "");
  c.refine_run();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const auto t0 = std::chrono::steady_clock::now();
  c.refine_cancel();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(200));
  EXPECT_FALSE(c.refining());
  // The step in progress unwinds within its loops; a step that finished just
  // before the cancel still arrives (it was complete), nothing after it.
  wait_idle(c);
  const auto kept = st.refinement.history.size();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  c.poll();
  EXPECT_EQ(st.refinement.history.size(), kept);
  ASSERT_FALSE(st.refinement.finished) << "the run ended before the cancel";
  // Nothing was lost: the next step is the next iteration, not a restart.
  ASSERT_TRUE(c.refine_step(1));
  wait_idle(c);
  ASSERT_EQ(st.refinement.history.size(), kept + 1);
  EXPECT_EQ(st.refinement.history.back()->report.iteration, static_cast<int>(kept) + 1);
}

TEST(GuiRefine, AnInvalidInputIsExplainedShownHighlightedAndNotRefined) {
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(kSample));
  const auto good = st.scene;
  EXPECT_FALSE(c.open(URBANVORO_DATA_DIR "/bad/open_cube.off"));
  EXPECT_EQ(st.scene, good);
  EXPECT_TRUE(st.show_diagnostics);
  EXPECT_TRUE(st.last_load.diagnostics.has_errors());
  bool open_boundary = false;
  for (const auto& d : st.last_load.diagnostics.items)
    open_boundary |= d.kind.find("open") != std::string::npos;
  EXPECT_TRUE(open_boundary);
  ASSERT_TRUE(c.show_rejected());
  EXPECT_FALSE(st.scene->validated);
  EXPECT_FALSE(st.scene->highlight_faces.empty());
  EXPECT_FALSE(c.refine_step(1));
  EXPECT_NE(st.status.find("cannot be refined"), std::string::npos) << st.status;
}

}  // namespace
}  // namespace urbanvoro::gui

namespace urbanvoro::gui {
namespace {

TEST(GuiExport, WritesAPolyMeshThroughTheCliPipeline) {
  const auto dir = std::filesystem::temp_directory_path() / "urbanvoro_gui_export_test";
  std::filesystem::remove_all(dir);
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(kSample));
  ASSERT_TRUE(c.export_mesh(dir.string(), false));
  EXPECT_FALSE(c.export_mesh(dir.string(), false));  // one export at a time
  const auto t0 = std::chrono::steady_clock::now();
  c.poll();
  while (c.exporting()) {
    ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(120));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    c.poll();
  }
  ASSERT_TRUE(st.exporting.ok) << st.exporting.error;
  for (const char* f : {"owner", "neighbour", "faces", "points", "boundary"})
    EXPECT_TRUE(std::filesystem::exists(dir / "constant" / "polyMesh" / f)) << f;
  EXPECT_TRUE(std::filesystem::exists(dir / "report.json"));
  std::filesystem::remove_all(dir);
}

TEST(GuiExport, AnUnwritableFolderIsReportedNotThrown) {
  AppState st;
  Controller c(st);
  ASSERT_TRUE(c.open(kSample));
  ASSERT_TRUE(c.export_mesh("/proc/urbanvoro_cannot_write_here", false));
  c.poll();
  while (c.exporting()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    c.poll();
  }
  EXPECT_FALSE(st.exporting.ok);
  EXPECT_FALSE(st.exporting.error.empty());
  EXPECT_NE(st.status.find("export failed"), std::string::npos) << st.status;
}

}  // namespace
}  // namespace urbanvoro::gui
