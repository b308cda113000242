#pragma once
// `urbanvoro-gui --script FILE`: replays commands without a person (issue 6).
// One command per line, words separated by blanks, '#' starts a comment;
// paths are resolved against the script's folder when relative.
//
//   open PATH                      read + validate an input (failure keeps the previous scene)
//   layer NAME on|off              surface, wireframe, cut_away, spheres, protected_edges,
//                                  uncovered, seeds
//   colour patch|area|radius|condition  surface colouring (condition: what limited the radius)
//   step [N]                       N refinement iterations (waits for them)
//   run                            refine until converged or stopped by a limit (waits)
//   reset                          forget the iterations, back to the input surface
//   set KEY VALUE                  a parameter (see Controller::set_parameter); re-runs
//   iteration INDEX|last|input     which iteration the view shows (timeline)
//   sphere_alpha A                 sphere opacity
//   show_invalid                   show the input the last open rejected, faces highlighted
//   export DIR [vtk] [wind]        mesh with the current parameters into DIR, as `urbanvoro
//                                  mesh` does (waits; a failure ends the script with status 1);
//                                  wind: also the simpleFoam wind case (--wind-case)
//   mesh                           build the Voronoi mesh of the shown iteration (waits; a
//                                  failure ends the script with status 1)
//   slice on|off                   the cross-section layer
//   slice x|y|z OFFSET             an axis-aligned plane (user coordinates); turns it on
//   slice normal NX NY NZ OFFSET   a free plane NX x + NY y + NZ z = OFFSET (normal normalised)
//   slice_mode polygons|cells      cut polygons, or whole cells behind the plane
//   cell_colour non_orthogonality|skewness|volume   what slices are coloured by
//   cell_threshold VALUE           cells mode: only cells whose measure is >= VALUE
//   slice_drag DX DY               drag the plane along its normal as a mouse drag would
//   slice_dump FILE.csv            the cut polygons (polygon, cell, area, x, y, z per corner)
//   view save NAME | view restore NAME   camera views in CASE.views.json next to the case
//   view frame                     frame the pick, else the slice, else the scene
//   pick X Y                       what is under pixel (X, Y) of a screenshot of the current
//                                  size (printed, and shown in the Pick panel)
//   patch NAME on|off              show / hide one patch
//   alpha A                        surface opacity in [0.05, 1]
//   camera fit | camera orbit YAW PITCH | camera zoom FACTOR
//   size WxH                       size of later screenshots (default 1280x800)
//   screenshot PNG [ui]            render one frame into PNG (with the panels when "ui")
//   quit                           stop (also implied at the end of the script)
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/gui/controller.h"

namespace urbanvoro::gui {

/// A malformed script; the message names file:line and the expected form.
class ScriptError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ScriptCommand {
  std::size_t line = 0;
  std::string verb;
  std::vector<std::string> args;
};

/// Parses and checks every line (verbs and argument counts) before anything
/// runs, so a typo on line 40 does not waste the 39 lines before it.
std::vector<ScriptCommand> parse_script(const std::string& text, const std::string& filename);

/// Parses "WxH" (e.g. "640x480"); throws std::invalid_argument with the accepted form.
void parse_size(const std::string& text, int& width, int& height);

/// Writes the slice polygons of `state` as CSV (see `slice_dump`); returns
/// an empty string or what went wrong.
std::string write_slice_csv(const AppState& state, const std::string& path);

/// What a script needs from the window side (rendering), so the runner itself
/// stays free of GL and can be tested.
class ScriptHost {
 public:
  virtual ~ScriptHost() = default;
  virtual void screenshot(const std::string& png, int width, int height, bool with_ui) = 0;
};

/// Executes parsed commands one at a time (the main loop calls step() once per
/// frame so the window stays live while a script runs).
class ScriptRunner {
 public:
  ScriptRunner(std::vector<ScriptCommand> commands, std::filesystem::path base_dir,
               Controller& controller, ScriptHost& host);
  /// Runs the next command; false when the script has finished (or quit).
  /// Throws ScriptError for an argument that is only wrong at run time.
  bool step();
  bool done() const { return next_ >= commands_.size(); }
  /// Number of `open` commands that failed (the exit status reports them).
  std::size_t failed_opens() const { return failed_opens_; }
  /// What each `pick` hit, in order (the program prints them).
  const std::vector<std::string>& picks() const { return picks_; }
  /// `export` commands run so far (the program checks their outcome).
  int exports() const { return exports_; }
  /// `mesh` commands run so far (the program checks their outcome).
  int meshes() const { return meshes_; }
  /// The refinement engine stopped with an error during the script.
  bool refinement_failed() const { return refinement_failed_; }

 private:
  std::string resolve(const std::string& path) const;
  [[noreturn]] void fail(const ScriptCommand& c, const std::string& what) const;
  std::vector<ScriptCommand> commands_;
  std::filesystem::path base_dir_;
  Controller& controller_;
  ScriptHost& host_;
  std::size_t next_ = 0;
  std::size_t failed_opens_ = 0;
  bool waiting_ = false;  // for the engine after step / run / set
  bool refinement_failed_ = false;
  std::vector<std::string> picks_;
  int exports_ = 0;
  int meshes_ = 0;
  int width_ = 1280, height_ = 800;
};

}  // namespace urbanvoro::gui
