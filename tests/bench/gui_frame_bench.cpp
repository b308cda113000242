// Frame time of the GUI's 3D view (issue 6 acceptance: "frame time measured in
// a benchmark with the largest sample and all layers on; the same scene with
// spheres off is the baseline"). Renders offscreen at 1280x800 in a hidden
// window (under Xvfb this is Mesa llvmpipe: the figures are relative).
//   xvfb-run -a -s "-screen 0 1280x1024x24" build/bench/gui_frame_bench
#include <benchmark/benchmark.h>
#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <chrono>
#include <cstdio>
#include <random>
#include <thread>

#include "app/gui/controller.h"
#include "app/gui/scene_view.h"

namespace urbanvoro::gui {
namespace {

constexpr int kW = 1280, kH = 800;

struct Gl {
  GLFWwindow* window = nullptr;
  Gl() {
    if (!glfwInit()) return;
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    window = glfwCreateWindow(64, 64, "bench", nullptr, nullptr);
    if (window) glfwMakeContextCurrent(window);
  }
};
Gl& gl() {
  static Gl g;
  return g;
}

// The largest bundled sample, refined to convergence by the real Refiner.
struct RefinedSample {
  AppState state;
  Controller controller{state};
  bool ok = false;
  RefinedSample() {
    if (!controller.open(URBANVORO_SOURCE_DIR "/assets/samples/two_buildings/case.json")) return;
    controller.refine_run();
    controller.poll();
    while (controller.refining()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      controller.poll();
    }
    ok = state.refinement.shown() != nullptr;
    // Its Voronoi mesh, for the slice layers.
    if (ok && controller.build_mesh()) {
      controller.poll();
      while (controller.building_mesh()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        controller.poll();
      }
    }
    controller.set_slice_enabled(false);
  }
};

void frame(benchmark::State& bs, bool spheres) {
  if (!gl().window) return bs.SkipWithError("no display: run under xvfb-run");
  static RefinedSample sample;
  if (!sample.ok) return bs.SkipWithError("could not refine the sample");
  sample.state.layers.spheres = spheres;
  sample.state.layers.seeds = true;
  sample.state.layers.protected_edges = true;
  sample.state.layers.uncovered = true;
  SceneView view;
  render::OffscreenTarget target(kW, kH);
  view.sync(sample.controller);
  target.bind();
  for (auto _ : bs) {
    view.draw(sample.state, kW, kH);
    glFinish();  // the frame is done on the GPU, not just queued
  }
  const auto* snap = sample.state.refinement.shown();
  bs.counters["triangles"] = static_cast<double>(snap->surface.triangles.size());
  bs.counters["spheres"] = spheres ? static_cast<double>(snap->surface.vertices.size()) : 0.0;
}

void BM_FrameSampleAllLayers(benchmark::State& s) {
  frame(s, true);
}
void BM_FrameSampleSpheresOff(benchmark::State& s) {
  frame(s, false);
}
BENCHMARK(BM_FrameSampleAllLayers)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrameSampleSpheresOff)->Unit(benchmark::kMillisecond);

// The sample with the slice layer on (spheres off, as when one looks at the
// mesh): cut polygons at z = 8 m, or the cells behind x = 60 m.
void slice_frame(benchmark::State& bs, SliceMode mode) {
  if (!gl().window) return bs.SkipWithError("no display: run under xvfb-run");
  static RefinedSample sample;
  if (!sample.ok || !sample.state.mesh.built) return bs.SkipWithError("no Voronoi mesh");
  Controller& c = sample.controller;
  sample.state.layers.spheres = false;
  c.set_slice_mode(mode);
  c.set_slice_axis(mode == SliceMode::polygons ? 2 : 0);
  c.set_slice_offset(mode == SliceMode::polygons ? 8.0 : 60.0);
  c.set_slice_enabled(true);
  SceneView view;
  render::OffscreenTarget target(kW, kH);
  view.sync(c);
  target.bind();
  for (auto _ : bs) {
    view.draw(sample.state, kW, kH);
    glFinish();
  }
  bs.counters["cells"] = static_cast<double>(sample.state.mesh.built->mesh.cell_count);
  bs.counters["polygons"] =
      static_cast<double>(mode == SliceMode::polygons ? sample.state.slice.polygons.size()
                                                      : sample.state.slice.cells_behind.size());
}
void BM_FrameSampleSlicePolygons(benchmark::State& s) {
  slice_frame(s, SliceMode::polygons);
}
void BM_FrameSampleSliceCells(benchmark::State& s) {
  slice_frame(s, SliceMode::cells);
}
BENCHMARK(BM_FrameSampleSlicePolygons)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrameSampleSliceCells)->Unit(benchmark::kMillisecond);

// Impostor scaling: N spheres (the renderer's cost alone) filling the view,
// half transparent as the GUI draws them by default.
void BM_SphereImpostors(benchmark::State& bs) {
  if (!gl().window) return bs.SkipWithError("no display: run under xvfb-run");
  const auto n = static_cast<std::size_t>(bs.range(0));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> c(n);
  for (auto& p : c) p = {u(rng) * 100, u(rng) * 100, u(rng) * 20};
  const double r = 100.0 / std::sqrt(static_cast<double>(n));
  render::Renderer renderer;
  render::SphereLayer layer;
  layer.upload(c, std::vector<double>(n, r),
               std::vector<render::Rgba8>(n, render::kConditionPalette[3]), {0, 0, 0});
  OrbitCamera cam;
  BoundingBox box;
  box.add({-100, -100, -20});
  box.add({100, 100, 20});
  cam.fit(box);
  render::View v;
  v.width = kW;
  v.height = kH;
  v.view = cam.view();
  v.proj = cam.projection(static_cast<float>(kW) / kH);
  render::OffscreenTarget target(kW, kH);
  target.bind();
  render::SphereStyle style;
  style.alpha = 0.35f;
  for (auto _ : bs) {
    renderer.begin_frame(v);
    renderer.draw(layer, v, style);
    glFinish();
  }
  bs.counters["spheres"] = static_cast<double>(n);
}
BENCHMARK(BM_SphereImpostors)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace urbanvoro::gui

BENCHMARK_MAIN();
