// urbanvoro_render in a real GL context (Xvfb + Mesa llvmpipe; DESIGN.md
// testing tier 3): sphere impostors have the right silhouette under
// perspective and the right depth (gl_FragDepth), so they intersect the
// surface where the geometry says; lines and overlays land on top.
#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "render/renderer.h"

namespace urbanvoro::render {
namespace {

constexpr int kW = 200, kH = 200;

class GlTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ASSERT_TRUE(glfwInit()) << "no display: run under xvfb-run";
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    window_ = glfwCreateWindow(64, 64, "test", nullptr, nullptr);
    ASSERT_NE(window_, nullptr);
    glfwMakeContextCurrent(window_);
  }
  static void TearDownTestSuite() {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  // Camera on +z looking at the origin, 2 units away... (eye at z = 5).
  View view() const {
    View v;
    v.width = kW;
    v.height = kH;
    v.view = glm::lookAt(glm::vec3(0, 0, 5), glm::vec3(0), glm::vec3(0, 1, 0));
    v.proj = glm::perspective(glm::radians(40.0f), 1.0f, 1.0f, 20.0f);
    return v;
  }
  // Pixel column of the point (x, 0, z) under view().
  int column_of(const glm::vec3& p) const {
    const View v = view();
    const glm::vec4 c = v.proj * v.view * glm::vec4(p, 1);
    return static_cast<int>(std::floor((c.x / c.w * 0.5f + 0.5f) * kW));
  }
  static Rgba8 pixel(const std::vector<std::uint8_t>& px, int x, int y) {
    const std::size_t i = (static_cast<std::size_t>(y) * kW + x) * 4;
    return {px[i], px[i + 1], px[i + 2], 255};
  }
  static bool is_red(Rgba8 c) { return c[0] > 60 && c[1] < 30 && c[2] < 30; }
  static bool is_green(Rgba8 c) { return c[1] > 60 && c[0] < 30 && c[2] < 30; }
  static GLFWwindow* window_;
};
GLFWwindow* GlTest::window_ = nullptr;

TEST_F(GlTest, SphereSilhouetteMatchesTheGeometryUnderPerspective) {
  Renderer r;
  OffscreenTarget target(kW, kH);
  SphereLayer spheres;
  spheres.upload({{0, 0, 0}}, {1.0}, {{{255, 0, 0, 255}}}, {0, 0, 0});
  target.bind();
  r.begin_frame(view());
  r.draw(spheres, view(), SphereStyle{});
  const auto px = target.read_rgba();
  // The silhouette of a unit sphere seen from distance 5 has angular radius
  // asin(1/5); its edge lies at x = tan(asin(0.2)) * 5 in the z = 0 plane.
  const float edge_x = std::tan(std::asin(0.2f)) * 5.0f;
  const int edge = column_of({edge_x, 0, 0});
  const int y = kH / 2;
  EXPECT_TRUE(is_red(pixel(px, kW / 2, y)));
  EXPECT_TRUE(is_red(pixel(px, edge - 2, y))) << "silhouette cut short at column " << edge;
  EXPECT_EQ(pixel(px, edge + 2, y), kBackground) << "silhouette too wide at column " << edge;
}

TEST_F(GlTest, SphereDepthIsPerFragmentSoAPlaneCutsThroughIt) {
  // A plane at z = 0.8 in front of the sphere's centre but behind its cap
  // (z = 1): the cap pokes through, the visible rim (0.2 < z < 0.8; the eye
  // at z = 5 sees the sphere down to z = r²/d = 0.2) lies behind the plane. A
  // flat impostor without per-fragment depth would hide the plane entirely.
  Renderer r;
  OffscreenTarget target(kW, kH);
  SphereLayer spheres;
  spheres.upload({{0, 0, 0}}, {1.0}, {{{255, 0, 0, 255}}}, {0, 0, 0});
  SurfaceLayer plane;
  plane.upload({{-3, -3, 0.8}, {3, -3, 0.8}, {3, 3, 0.8}, {-3, 3, 0.8}}, {{0, 1, 2}, {0, 2, 3}},
               {{{0, 255, 0, 255}}, {{0, 255, 0, 255}}}, {0, 0, 0});
  target.bind();
  r.begin_frame(view());
  r.draw(plane, view(), SurfaceStyle{});
  r.draw(spheres, view(), SphereStyle{});
  const auto px = target.read_rgba();
  const int y = kH / 2;
  EXPECT_TRUE(is_red(pixel(px, kW / 2, y))) << "the cap should poke through the plane";
  // The sphere surface crosses z = 0.8 at x = 0.6: inside the crossing the
  // sphere is in front, outside (but within the silhouette) the plane.
  EXPECT_TRUE(is_red(pixel(px, column_of({0.436f, 0, 0.9f}), y)));
  const int rim = column_of({0.866f, 0, 0.5f});
  const int edge = column_of({std::tan(std::asin(0.2f)) * 5.0f, 0, 0});
  ASSERT_LT(rim, edge - 1);  // the probe lies inside the silhouette
  EXPECT_TRUE(is_green(pixel(px, rim, y))) << "the sphere's rim lies behind the plane";
}

TEST_F(GlTest, TransparentSpheresLetTheSurfaceShowThrough) {
  Renderer r;
  OffscreenTarget target(kW, kH);
  SphereLayer spheres;
  spheres.upload({{0, 0, 1}}, {1.0}, {{{255, 0, 0, 255}}}, {0, 0, 0});
  SurfaceLayer plane;
  plane.upload({{-3, -3, 0}, {3, -3, 0}, {3, 3, 0}, {-3, 3, 0}}, {{0, 1, 2}, {0, 2, 3}},
               {{{0, 255, 0, 255}}, {{0, 255, 0, 255}}}, {0, 0, 0});
  target.bind();
  r.begin_frame(view());
  r.draw(plane, view(), SurfaceStyle{});
  SphereStyle half;
  half.alpha = 0.5f;
  r.draw(spheres, view(), half);
  const auto c = pixel(target.read_rgba(), kW / 2, kH / 2);
  EXPECT_GT(c[0], 60);  // red from the sphere
  EXPECT_GT(c[1], 60);  // green from the plane behind it
}

TEST_F(GlTest, AnOverlayWinsOverTheCoplanarSurface) {
  // Uncovered triangles are drawn again over the surface in kUncovered.
  Renderer r;
  OffscreenTarget target(kW, kH);
  const std::vector<Vec3> pts = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  const std::vector<std::array<std::uint32_t, 3>> tris = {{0, 1, 2}, {0, 2, 3}};
  SurfaceLayer surface, overlay;
  surface.upload(pts, tris, {{{0, 255, 0, 255}}, {{0, 255, 0, 255}}}, {0, 0, 0});
  overlay.upload(pts, tris, {kUncovered, kUncovered}, {0, 0, 0}, {1, 0});
  target.bind();
  r.begin_frame(view());
  r.draw(surface, view(), SurfaceStyle{});
  SurfaceStyle over;
  over.overlay = true;
  r.draw(overlay, view(), over);
  const auto px = target.read_rgba();
  // Triangle 0 is (-1,-1),(1,-1),(1,1): below the diagonal; row 0 is the top.
  const auto lower_right = pixel(px, kW / 2 + 20, kH / 2 + 20);
  const auto upper_left = pixel(px, kW / 2 - 20, kH / 2 - 20);
  EXPECT_GT(lower_right[0], 100);
  EXPECT_GT(lower_right[2], 100);
  EXPECT_TRUE(is_green(upper_left));
}

TEST_F(GlTest, ScreenshotSizeIsCheckedAgainstTheDriverLimit) {
  EXPECT_THROW(OffscreenTarget(0, 10), GlError);
  EXPECT_THROW(OffscreenTarget(1 << 20, 10), GlError);
}

}  // namespace
}  // namespace urbanvoro::render
