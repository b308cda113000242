// The GUI's background slicer (app/gui/slice_worker.h): whatever the UI asks
// for, the section it ends up with is the one of the last plane, newer
// sections are never replaced by older ones, and dropping or destroying it
// while it cuts neither hangs nor shows a dropped section.
#include <gtest/gtest.h>

#include <memory>

#include "app/gui/slice_worker.h"
#include "export_test_meshes.h"

namespace urbanvoro::gui {
namespace {

std::shared_ptr<const BuiltMesh> block_mesh(int n, bool with_index) {
  auto b = std::make_shared<BuiltMesh>();
  b->mesh = test::hex_block(n, n, n);
  if (with_index) b->slice_index = std::make_unique<SliceIndex>(b->mesh);
  return b;
}

TEST(GuiSliceWorker, TheSectionTakenAfterManyRequestsIsTheLastOnes) {
  const auto mesh = block_mesh(30, true);
  SliceWorker w;
  std::uint64_t last = 0;
  for (int i = 1; i <= 200; ++i) last = w.request(mesh, {{0, 0, 1}, 0.1 * i + 0.05});
  w.wait_idle();
  EXPECT_FALSE(w.busy());
  const auto r = w.take();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->request, last);
  const MeshSlice expect = slice_mesh(mesh->mesh, {{0, 0, 1}, 20.05});
  EXPECT_EQ(r->polygons.cell, expect.cell);
  EXPECT_EQ(r->polygons.size(), 900u);  // one square per column of the 30^3 block
  EXPECT_FALSE(w.take());               // taken once
}

TEST(GuiSliceWorker, ADroppedRequestIsNeverShownAndALaterOneIs) {
  const auto mesh = block_mesh(40, false);  // the full scan: slower, likely still cutting
  SliceWorker w;
  w.request(mesh, {{1, 0, 0}, 10.5});
  w.drop_pending();
  w.wait_idle();
  EXPECT_FALSE(w.take());
  const std::uint64_t id = w.request(mesh, {{1, 0, 0}, 20.5});
  w.wait_idle();
  const auto r = w.take();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->request, id);
  EXPECT_EQ(r->polygons.size(), 1600u);
}

TEST(GuiSliceWorker, DestroyingItWhileItCutsNeitherHangsNorKeepsTheMesh) {
  const auto mesh = block_mesh(40, false);
  {
    SliceWorker w;
    for (int i = 0; i < 10; ++i) w.request(mesh, {{0, 1, 0}, 1.5 + i});
  }  // must not hang or crash; the mesh outlives it through the shared_ptr
  EXPECT_EQ(mesh.use_count(), 1);
}

}  // namespace
}  // namespace urbanvoro::gui
