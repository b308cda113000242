// `urbanvoro-gui --script`: parsing and replay against the controller, with a
// host that records screenshots instead of rendering them.
#include <gtest/gtest.h>

#include "app/gui/script.h"

namespace urbanvoro::gui {
namespace {

struct RecordingHost : ScriptHost {
  struct Shot {
    std::string png;
    int w, h;
    bool ui;
  };
  std::vector<Shot> shots;
  void screenshot(const std::string& png, int w, int h, bool ui) override {
    shots.push_back({png, w, h, ui});
  }
};

LoadResult fake_loader(const std::string& path) {
  LoadResult r;
  TriangleSoup s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  s.triangles = {{0, 1, 2}};
  s.triangle_patch = {s.patch_index("Terrain")};
  s.triangle_source.resize(1);
  if (path.find("bad") == std::string::npos)
    r.scene = make_scene(path, std::move(s), true);
  else
    r.error = path + ": empty file";
  return r;
}

TEST(GuiScript, ParsesCommandsAndSkipsCommentsAndBlankLines) {
  const auto cmds =
      parse_script("# a comment\n\nopen a.obj  # trailing\nlayer wireframe off\nquit\n", "s.txt");
  ASSERT_EQ(cmds.size(), 3u);
  EXPECT_EQ(cmds[0].line, 3u);
  EXPECT_EQ(cmds[0].verb, "open");
  EXPECT_EQ(cmds[0].args, std::vector<std::string>{"a.obj"});
  EXPECT_EQ(cmds[1].args.size(), 2u);
}

TEST(GuiScript, AnUnknownCommandNamesTheLineAndTheKnownCommands) {
  try {
    parse_script("open a.obj\nscreenshoot x.png\n", "s.txt");
    FAIL() << "no error";
  } catch (const ScriptError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("s.txt:2"), std::string::npos) << m;
    EXPECT_NE(m.find("screenshot"), std::string::npos) << m;
  }
}

TEST(GuiScript, AWrongArgumentCountShowsTheUsage) {
  try {
    parse_script("layer wireframe\n", "s.txt");
    FAIL() << "no error";
  } catch (const ScriptError& e) {
    EXPECT_NE(std::string(e.what()).find("layer NAME on|off"), std::string::npos) << e.what();
  }
}

TEST(GuiScript, ReplaysAgainstTheControllerAndResolvesPathsAgainstTheScript) {
  AppState st;
  Controller c(st, fake_loader);
  RecordingHost host;
  ScriptRunner run(parse_script("open city.obj\nlayer wireframe off\ncolour area\n"
                                "patch Terrain off\nsize 320x200\nscreenshot out.png ui\n"
                                "open bad.obj\nscreenshot /abs/b.png\n",
                                "s.txt"),
                   "/cases", c, host);
  while (run.step()) {
  }
  ASSERT_TRUE(st.scene);
  EXPECT_EQ(st.scene->source, "/cases/city.obj");
  EXPECT_FALSE(st.layers.wireframe);
  EXPECT_EQ(st.colouring, SurfaceColouring::triangle_area);
  EXPECT_EQ(st.patch_visible[0], 0);
  ASSERT_EQ(host.shots.size(), 2u);
  EXPECT_EQ(host.shots[0].png, "/cases/out.png");
  EXPECT_EQ(host.shots[0].w, 320);
  EXPECT_EQ(host.shots[0].h, 200);
  EXPECT_TRUE(host.shots[0].ui);
  EXPECT_EQ(host.shots[1].png, "/abs/b.png");
  EXPECT_FALSE(host.shots[1].ui);
  EXPECT_EQ(run.failed_opens(), 1u);
  EXPECT_EQ(st.scene->source, "/cases/city.obj");  // the bad file left the scene alone
}

TEST(GuiScript, QuitStopsTheReplay) {
  AppState st;
  Controller c(st, fake_loader);
  RecordingHost host;
  ScriptRunner run(parse_script("quit\nscreenshot x.png\n", "s"), "", c, host);
  EXPECT_FALSE(run.step());
  EXPECT_TRUE(run.done());
  EXPECT_TRUE(st.quit_requested);
  EXPECT_TRUE(host.shots.empty());
}

TEST(GuiScript, RunTimeArgumentErrorsNameTheLine) {
  AppState st;
  Controller c(st, fake_loader);
  RecordingHost host;
  ScriptRunner run(parse_script("open a.obj\nlayer spheres maybe\n", "s"), "", c, host);
  run.step();
  try {
    run.step();
    FAIL() << "no error";
  } catch (const ScriptError& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
}

// Runs `script` to its end; returns the first error (empty when none).
std::string replay_error(const std::string& script) {
  AppState st;
  Controller c(st, fake_loader);
  RecordingHost host;
  ScriptRunner run(parse_script(script, "s"), "", c, host);
  try {
    while (run.step()) {
    }
  } catch (const ScriptError& e) {
    return e.what();
  }
  return {};
}

TEST(GuiScript, SliceCommandsSetThePlaneAndRejectNonsenseWithTheLine) {
  AppState st;
  Controller c(st, fake_loader);
  RecordingHost host;
  ScriptRunner run(parse_script("open a.obj\nslice y 0.25\nslice_mode cells\n"
                                "cell_colour skewness\ncell_threshold 0.5\n"
                                "slice normal 0 3 4 2\nslice off\n",
                                "s"),
                   "", c, host);
  for (int i = 0; i < 3; ++i) run.step();
  EXPECT_TRUE(st.slice.enabled);
  EXPECT_EQ(st.slice.axis, 1);
  EXPECT_EQ(st.slice.offset, 0.25);
  EXPECT_EQ(st.slice.mode, SliceMode::cells);
  while (run.step()) {
  }
  EXPECT_EQ(st.slice.measure, CellMeasure::skewness);
  EXPECT_EQ(st.slice.threshold, 0.5);
  EXPECT_EQ(st.slice.axis, 3);
  EXPECT_NEAR(st.slice.normal.y, 0.6, 1e-12);
  EXPECT_NEAR(st.slice.normal.z, 0.8, 1e-12);
  EXPECT_FALSE(st.slice.enabled);

  EXPECT_NE(replay_error("open a.obj\nslice w 3\n").find("line 2"), std::string::npos);
  EXPECT_NE(replay_error("open a.obj\nslice normal 0 0 0 1\n").find("must not be zero"),
            std::string::npos);
  EXPECT_NE(replay_error("open a.obj\nslice z high\n").find("expected a number"),
            std::string::npos);
  EXPECT_NE(replay_error("open a.obj\ncell_colour beauty\n").find("skewness"), std::string::npos);
  // The mesh is built from an iteration: none yet.
  EXPECT_NE(replay_error("open a.obj\nmesh\n").find("refine first"), std::string::npos);
  EXPECT_NE(replay_error("open a.obj\nslice_dump x.csv\n").find("run `mesh` first"),
            std::string::npos);
  EXPECT_NE(replay_error("open a.obj\nexport out tvk\n").find("[vtk] [wind]"), std::string::npos);
  EXPECT_NE(replay_error("open a.obj\nview turn\n").find("view save NAME"), std::string::npos);
}

TEST(GuiScript, SizesAreCheckedStrictly) {
  int w = 0, h = 0;
  parse_size("640x480", w, h);
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 480);
  EXPECT_THROW(parse_size("640x", w, h), std::invalid_argument);
  EXPECT_THROW(parse_size("0x10", w, h), std::invalid_argument);
  EXPECT_THROW(parse_size("64x48px", w, h), std::invalid_argument);
  EXPECT_THROW(parse_size("99999x10", w, h), std::invalid_argument);
}

}  // namespace
}  // namespace urbanvoro::gui
