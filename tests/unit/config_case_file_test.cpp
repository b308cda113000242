// The case file (issue 2, "Case file"): defaults, every class of mistake with
// its JSON path and what is allowed, glob patterns, path resolution, and
// default.json kept in step with the code.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>

#include "core/config/case_file.h"
#include "core/util/errors.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace urbanvoro;

namespace {

// The CaseError a text raises; fails the test when it raises none.
CaseError error_of(const std::string& text, const fs::path& dir = "/case") {
  try {
    parse_case_text(text, dir);
  } catch (const CaseError& e) {
    return e;
  }
  ADD_FAILURE() << "no CaseError for: " << text;
  return CaseError("", "none");
}

// A text with "input" plus one extra member.
std::string with(const std::string& member) {
  return "{\"input\": \"a.obj\", " + member + "}";
}

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "in: " << (haystack)

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct TempDir {
  fs::path path;
  TempDir() {
    path =
        fs::temp_directory_path() /
        ("urbanvoro_config_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

}  // namespace

TEST(ConfigCaseFile, OnlyInputGivesEveryDefault) {
  CaseConfig c = parse_case_text(R"({"input": "domain.obj"})", "/cases/x");
  CaseConfig expected;
  expected.inputs = {"/cases/x/domain.obj"};
  expected.case_dir = "/cases/x";
  EXPECT_EQ(to_json(c), to_json(expected));
  EXPECT_EQ(c.case_dir, fs::path("/cases/x"));
  EXPECT_DOUBLE_EQ(c.lipschitz, 0.5);
  EXPECT_EQ(c.interior.method, InteriorMethod::lattice);
  EXPECT_EQ(c.stl_axes, StlAxes::z_up);
  EXPECT_TRUE(c.patches.empty());
}

TEST(ConfigCaseFile, EveryKeyIsReadIntoItsField) {
  CaseConfig c = parse_case_text(R"({
    "input": ["a.obj", "stl_folder"],
    "merge_tolerance": 0.001, "stl_axes": "y_up",
    "patch_defaults": {"sharp_angle_deg": 40, "max_triangle_area": 9,
                       "boundary_type": "wall", "boundary_name": "ground"},
    "patches": {"Top": {"boundary_type": "symmetry"}},
    "refinement": {"lipschitz": 0.25, "deep_coverage_alpha": 0.2, "max_iterations": 5,
                   "max_shrink_iterations": 7, "smoothing_iterations": 3,
                   "stagnation_iterations": 3, "min_radius_relative": 1e-4},
    "interior": {"method": "graded", "spacing": 2.5, "density": 0.01,
                 "graded_iterations": 4, "growth": 2},
    "random_seed": 18446744073709551615, "threads": 2e0
  })",
                                 "/d");
  ASSERT_EQ(c.inputs.size(), 2u);
  EXPECT_EQ(c.inputs[1], fs::path("/d/stl_folder"));
  EXPECT_DOUBLE_EQ(c.merge_tolerance, 0.001);
  EXPECT_EQ(c.stl_axes, StlAxes::y_up);
  EXPECT_DOUBLE_EQ(c.patch_defaults.sharp_angle_deg, 40);
  EXPECT_DOUBLE_EQ(c.patch_defaults.max_triangle_area, 9);
  EXPECT_EQ(c.patch_defaults.boundary_type, "wall");
  EXPECT_EQ(c.patch_defaults.boundary_name, "ground");
  // A patch entry takes what it leaves out from patch_defaults.
  const PatchParams& top = c.params_for("Top");
  EXPECT_EQ(top.boundary_type, "symmetry");
  EXPECT_DOUBLE_EQ(top.sharp_angle_deg, 40);
  EXPECT_EQ(top.boundary_name, "ground");
  EXPECT_DOUBLE_EQ(c.lipschitz, 0.25);
  EXPECT_DOUBLE_EQ(c.deep_coverage_alpha, 0.2);
  EXPECT_EQ(c.limits.max_iterations, 5);
  EXPECT_EQ(c.limits.max_shrink_iterations, 7);
  EXPECT_EQ(c.limits.smoothing_iterations, 3);
  EXPECT_EQ(c.limits.stagnation_iterations, 3);
  EXPECT_DOUBLE_EQ(c.limits.min_radius_relative, 1e-4);
  EXPECT_EQ(c.interior.method, InteriorMethod::graded);
  EXPECT_DOUBLE_EQ(c.interior.spacing, 2.5);
  EXPECT_DOUBLE_EQ(c.interior.density, 0.01);
  EXPECT_EQ(c.interior.graded_iterations, 4);
  EXPECT_DOUBLE_EQ(c.interior.growth, 2);
  EXPECT_EQ(c.random_seed, 18446744073709551615ull);
  EXPECT_EQ(c.threads, 2);

  // to_json is the effective configuration: reading it back changes nothing.
  CaseConfig again = parse_case_text(to_json(c).dump(2), "/elsewhere");
  EXPECT_EQ(to_json(again), to_json(c));
}

TEST(ConfigCaseFile, RelativeInputsResolveAgainstTheCaseFolder) {
  CaseConfig c = parse_case_text(R"({"input": ["../geo/a.obj", "/abs/b.stl", "./c"]})", "/p/cases");
  ASSERT_EQ(c.inputs.size(), 3u);
  EXPECT_EQ(c.inputs[0], fs::path("/p/geo/a.obj"));
  EXPECT_EQ(c.inputs[1], fs::path("/abs/b.stl"));
  EXPECT_EQ(c.inputs[2], fs::path("/p/cases/c"));
  // Without a case folder, paths stay as written (relative to the caller).
  EXPECT_EQ(parse_case_text(R"({"input": "x/a.obj"})", "").inputs[0], fs::path("x/a.obj"));
}

TEST(ConfigCaseFile, LoadCaseFileResolvesAgainstItsFolderNotTheWorkingDirectory) {
  TempDir tmp;
  fs::create_directories(tmp.path / "cases" / "geo");
  write(tmp.path / "cases" / "geo" / "s.obj", "v 0 0 0\n");
  write(tmp.path / "cases" / "case.json", R"({"input": "geo/s.obj"})");
  CaseConfig c = load_case_file(tmp.path / "cases" / "case.json");
  ASSERT_EQ(c.inputs.size(), 1u);
  EXPECT_TRUE(fs::equivalent(c.inputs[0], tmp.path / "cases" / "geo" / "s.obj"));
  EXPECT_TRUE(c.inputs[0].is_absolute());
  EXPECT_EQ(c.case_file, tmp.path / "cases" / "case.json");

  // A missing input is the case file's mistake: it names /input and the path.
  write(tmp.path / "cases" / "bad.json", R"({"input": ["geo/s.obj", "geo/missing.obj"]})");
  try {
    load_case_file(tmp.path / "cases" / "bad.json");
    FAIL() << "missing input accepted";
  } catch (const CaseError& e) {
    EXPECT_EQ(e.json_path(), "/input/1");
    EXPECT_CONTAINS(e.what(), "missing.obj' does not exist");
    EXPECT_CONTAINS(e.what(), "bad.json");
  }
}

TEST(ConfigCaseFile, LoadCaseOrInputTellsCaseFilesFromSurfaces) {
  TempDir tmp;
  write(tmp.path / "s.obj", "v 0 0 0\n");
  write(tmp.path / "Case.JSON", R"({"input": "s.obj", "threads": 3})");
  CaseConfig from_case = load_case_or_input(tmp.path / "Case.JSON");
  EXPECT_EQ(from_case.threads, 3);
  EXPECT_EQ(from_case.inputs, std::vector<fs::path>{tmp.path / "s.obj"});
  CaseConfig from_surface = load_case_or_input(tmp.path / "s.obj");
  EXPECT_EQ(to_json(from_surface)["threads"], 0);  // every default
  EXPECT_EQ(from_surface.inputs, std::vector<fs::path>{tmp.path / "s.obj"});
  EXPECT_TRUE(from_surface.case_file.empty());
  EXPECT_THROW(load_case_or_input(tmp.path / "missing.json"), CaseError);
}

TEST(ConfigCaseFile, UnreadableCaseFileIsACaseError) {
  TempDir tmp;
  EXPECT_THROW(load_case_file(tmp.path / "nope.json"), CaseError);
  EXPECT_THROW(load_case_file(tmp.path), CaseError);  // a folder
  write(tmp.path / "empty.json", "");
  try {
    load_case_file(tmp.path / "empty.json");
    FAIL();
  } catch (const CaseError& e) {
    EXPECT_CONTAINS(e.what(), "empty.json:1:1");
  }
}

TEST(ConfigCaseFile, SyntaxErrorNamesLineAndColumn) {
  const std::string text = "{\n  \"input\": \"a.obj\",\n  \"threads\": 2,,\n}\n";
  CaseError e = error_of(text);
  EXPECT_EQ(e.line(), 3u);
  EXPECT_EQ(e.column(), 16u);
  EXPECT_CONTAINS(e.what(), "line 3, column 16");
  EXPECT_CONTAINS(e.what(), "invalid JSON");
  EXPECT_EQ(std::string(e.what()).find("json.exception"), std::string::npos) << e.what();

  // Through load_case_file the message has the compiler-style file:line:column.
  TempDir tmp;
  write(tmp.path / "case.json", text);
  try {
    load_case_file(tmp.path / "case.json");
    FAIL();
  } catch (const CaseError& le) {
    EXPECT_CONTAINS(le.what(), (tmp.path / "case.json").string() + ":3:16: invalid JSON");
  }

  // The commonest hand-editing mistakes get a hint.
  EXPECT_CONTAINS(error_of("{\"input\": \"a\"\n \"threads\": 1}").what(),
                  "is a ',' missing before it?");
  EXPECT_CONTAINS(error_of("{\"input\": \"a\",}").what(), "no ',' after the last item");
  EXPECT_CONTAINS(error_of("{\"input\": [\"a\",]}").what(), "no ',' after the last item");

  // Columns count characters, not UTF-8 bytes.
  EXPECT_EQ(error_of("{\"input\": \"ĝéö\" x}").column(), 17u);
  // Truncated file: the position is the end.
  EXPECT_EQ(error_of("{\n\"input\": \"a\"").line(), 2u);
}

TEST(ConfigCaseFile, NumberTooLargeIsACaseError) {
  CaseError e = error_of(with(R"("merge_tolerance": 1e400)"));
  EXPECT_CONTAINS(e.what(), "1e400");
}

TEST(ConfigCaseFile, UnknownKeysSuggestTheClosestValidKey) {
  CaseError e = error_of(with(R"("refinement": {"lipschitz_constant": 0.3})"));
  EXPECT_EQ(e.json_path(), "/refinement/lipschitz_constant");
  EXPECT_CONTAINS(e.what(), "unknown key 'lipschitz_constant'; did you mean 'lipschitz'?");
  EXPECT_CONTAINS(e.what(), "deep_coverage_alpha");  // the allowed keys are listed

  e = error_of(with(R"("treads": 2)"));
  EXPECT_EQ(e.json_path(), "/treads");
  EXPECT_CONTAINS(e.what(), "did you mean 'threads'?");

  e = error_of(with(R"("patches": {"Terrain": {"sharp_angle": 20}})"));
  EXPECT_EQ(e.json_path(), "/patches/Terrain/sharp_angle");
  EXPECT_CONTAINS(e.what(), "did you mean 'sharp_angle_deg'?");

  e = error_of(with(R"("interior": {"Method": "random"})"));
  EXPECT_CONTAINS(e.what(), "did you mean 'method'?");

  // Nothing close: no suggestion, but the list of what is allowed.
  e = error_of(with(R"("zzzz": 1)"));
  EXPECT_EQ(std::string(e.what()).find("did you mean"), std::string::npos) << e.what();
  EXPECT_CONTAINS(e.what(), "allowed in the top level: input, merge_tolerance");
}

TEST(ConfigCaseFile, KnownKeyInTheWrongSectionSaysWhereItBelongs) {
  CaseError e = error_of(with(R"("lipschitz": 0.3)"));
  EXPECT_EQ(e.json_path(), "/lipschitz");
  EXPECT_CONTAINS(e.what(), "belongs in \"refinement\" (/refinement/lipschitz)");

  e = error_of(with(R"("refinement": {"threads": 2})"));
  EXPECT_CONTAINS(e.what(), "belongs in the top level (/threads)");

  e = error_of(with(R"("sharp_angle_deg": 20)"));
  EXPECT_CONTAINS(e.what(), "/patch_defaults/sharp_angle_deg");

  // A patch parameter written directly under "patches".
  e = error_of(with(R"("patches": {"max_triangle_area": 5})"));
  EXPECT_EQ(e.json_path(), "/patches/max_triangle_area");
  EXPECT_CONTAINS(e.what(), "use /patch_defaults/max_triangle_area");
}

TEST(ConfigCaseFile, WrongTypesNameWhatIsExpected) {
  struct Case {
    const char* member;
    const char* path;
    const char* expect;
  };
  const Case cases[] = {
      {R"("threads": "4")", "/threads", "threads must be an integer in [0, 4096]"},
      {R"("threads": true)", "/threads", "got a boolean"},
      {R"("refinement": {"max_iterations": 2.5})", "/refinement/max_iterations",
       "must be an integer in [1, 1000000]"},
      {R"("refinement": {"lipschitz": "0.5"})", "/refinement/lipschitz",
       "lipschitz must be a number in [0, 1)"},
      {R"("refinement": [])", "/refinement", "must be an object"},
      {R"("patches": {"Terrain": 5})", "/patches/Terrain", "must be an object"},
      {R"("patches": [])", "/patches", "glob pattern"},
      {R"("patch_defaults": {"boundary_type": 3})", "/patch_defaults/boundary_type",
       "boundary_type must be a string"},
      {R"("interior": {"method": 1})", "/interior/method",
       R"(method must be one of "random" | "graded" | "lattice")"},
      {R"("stl_axes": null)", "/stl_axes", R"("z_up" | "y_up")"},
      {R"("random_seed": 1.5)", "/random_seed", "non-negative integer"},
  };
  for (const auto& c : cases) {
    CaseError e = error_of(with(c.member));
    EXPECT_EQ(e.json_path(), c.path) << c.member;
    EXPECT_CONTAINS(e.what(), c.expect);
  }
  CaseError e = error_of(R"({"input": 3})");
  EXPECT_EQ(e.json_path(), "/input");
  EXPECT_CONTAINS(e.what(), "input must be a file or folder path");
  e = error_of(R"({"input": ["a.obj", {}]})");
  EXPECT_EQ(e.json_path(), "/input/1");
  e = error_of(R"({"input": []})");
  EXPECT_CONTAINS(e.what(), "empty array");
  e = error_of(R"({"input": ""})");
  EXPECT_CONTAINS(e.what(), "empty");
}

TEST(ConfigCaseFile, OutOfRangeValuesStateTheAllowedRange) {
  struct Case {
    const char* member;
    const char* path;
    const char* expect;
  };
  const Case cases[] = {
      {R"("refinement": {"lipschitz": 1})", "/refinement/lipschitz", "lipschitz must be in [0, 1)"},
      {R"("refinement": {"lipschitz": -0.1})", "/refinement/lipschitz", "got -0.1"},
      {R"("refinement": {"deep_coverage_alpha": 0})", "/refinement/deep_coverage_alpha",
       "deep_coverage_alpha must be in (0, 1)"},
      {R"("refinement": {"deep_coverage_alpha": 1})", "/refinement/deep_coverage_alpha", "(0, 1)"},
      {R"("patches": {"Buildings": {"sharp_angle_deg": 180}})",
       "/patches/Buildings/sharp_angle_deg", "sharp_angle_deg must be in (0, 180)"},
      {R"("patch_defaults": {"sharp_angle_deg": 0})", "/patch_defaults/sharp_angle_deg",
       "(0, 180)"},
      {R"("patch_defaults": {"max_triangle_area": -1})", "/patch_defaults/max_triangle_area",
       "max_triangle_area must be >= 0"},
      {R"("merge_tolerance": -1e-9)", "/merge_tolerance", "merge_tolerance must be >= 0"},
      {R"("refinement": {"max_iterations": 0})", "/refinement/max_iterations",
       "max_iterations must be in [1, 1000000]"},
      {R"("refinement": {"max_iterations": 1e9})", "/refinement/max_iterations", "got 1000000000"},
      {R"("refinement": {"max_shrink_iterations": 99999999999999999999})",
       "/refinement/max_shrink_iterations", "[1, 1000000]"},
      {R"("refinement": {"stagnation_iterations": -3})", "/refinement/stagnation_iterations",
       "[1, 1000000]"},
      {R"("refinement": {"smoothing_iterations": -1})", "/refinement/smoothing_iterations",
       "[0, 1000]"},
      {R"("refinement": {"min_radius_relative": 0})", "/refinement/min_radius_relative", "(0, 1)"},
      {R"("interior": {"growth": 1})", "/interior/growth", "growth must be in (1, 10]"},
      {R"("interior": {"graded_iterations": 0})", "/interior/graded_iterations", "[1, 1000]"},
      {R"("interior": {"spacing": -2})", "/interior/spacing", ">= 0"},
      {R"("interior": {"density": -2})", "/interior/density", ">= 0"},
      {R"("threads": -1)", "/threads", "threads must be in [0, 4096]"},
      {R"("random_seed": -1)", "/random_seed", "[0, 18446744073709551615]"},
  };
  for (const auto& c : cases) {
    CaseError e = error_of(with(c.member));
    EXPECT_EQ(e.json_path(), c.path) << c.member;
    EXPECT_CONTAINS(e.what(), c.expect);
  }
}

TEST(ConfigCaseFile, ChoicesListTheAllowedValuesAndSuggest) {
  CaseError e = error_of(with(R"("interior": {"method": "grade"})"));
  EXPECT_EQ(e.json_path(), "/interior/method");
  EXPECT_CONTAINS(e.what(),
                  R"("random" | "graded" | "lattice"; got "grade"; did you mean "graded"?)");
  e = error_of(with(R"("stl_axes": "Y_UP")"));
  EXPECT_CONTAINS(e.what(), R"(did you mean "y_up"?)");
  e = error_of(with(R"("patches": {"Top": {"boundary_type": "wal"}})"));
  EXPECT_EQ(e.json_path(), "/patches/Top/boundary_type");
  EXPECT_CONTAINS(e.what(), R"(did you mean "wall"?)");
  e = error_of(with(R"("patch_defaults": {"boundary_name": "my patch"})"));
  EXPECT_EQ(e.json_path(), "/patch_defaults/boundary_name");
  EXPECT_CONTAINS(e.what(), "OpenFOAM word");
}

TEST(ConfigCaseFile, MissingInputAndNonObjectRoot) {
  CaseError e = error_of(R"({"threads": 1})");
  EXPECT_EQ(e.json_path(), "/input");
  EXPECT_CONTAINS(e.what(), "missing required key \"input\"");
  e = error_of("[1, 2]");
  EXPECT_CONTAINS(e.what(), "must be a JSON object");
  EXPECT_CONTAINS(e.what(), "got an array");
}

TEST(ConfigCaseFile, DuplicateKeysAreErrorsWithTheirPath) {
  CaseError e = error_of(
      R"({"input": ["a", "b"], "patches": {"Top": {}, "A/B": {"max_triangle_area": 1, "max_triangle_area": 2}}})");
  EXPECT_EQ(e.json_path(), "/patches/A~1B/max_triangle_area");  // RFC 6901 escaping
  EXPECT_CONTAINS(e.what(), "duplicate key");
  e = error_of(R"({"input": "a", "x": [1, {"k": 1, "k": 2}]})");
  EXPECT_EQ(e.json_path(), "/x/1/k");
}

TEST(ConfigCaseFile, CommentKeysAreIgnoredEverywhere) {
  CaseConfig c = parse_case_text(R"({
    "//": "top", "// input": "x", "//": "repeated comments are fine",
    "input": "a.obj",
    "patch_defaults": {"//": 1, "sharp_angle_deg": 45},
    "patches": {"//": "none", "// Top": [1], "Top": {"//": null}},
    "refinement": {"//": {}}, "interior": {"// method": "x"}
  })",
                                 "");
  EXPECT_EQ(c.patches.size(), 1u);
  EXPECT_DOUBLE_EQ(c.params_for("Top").sharp_angle_deg, 45);
  // JavaScript-style comments are accepted too.
  EXPECT_NO_THROW(parse_case_text("// a case\n{\"input\": \"a\" /* the surface */}", ""));
}

TEST(ConfigCaseFile, GlobMatch) {
  EXPECT_TRUE(glob_match("Buildings*", "Buildings"));
  EXPECT_TRUE(glob_match("Buildings*", "Buildings_12"));
  EXPECT_FALSE(glob_match("Buildings*", "buildings_1"));  // case-sensitive, like OpenFOAM
  EXPECT_TRUE(glob_match("Side_?", "Side_1"));
  EXPECT_FALSE(glob_match("Side_?", "Side_12"));
  EXPECT_TRUE(glob_match("*a*b*", "xxaxxbxx"));
  EXPECT_FALSE(glob_match("*a*b", "xxaxxbxxc"));
  EXPECT_TRUE(glob_match("*", ""));
  EXPECT_FALSE(glob_match("?", ""));
  EXPECT_TRUE(glob_match("Top", "Top"));
  EXPECT_FALSE(glob_match("Top", "Top2"));
  // Backtracking stays polynomial on adversarial patterns.
  EXPECT_FALSE(glob_match(std::string(50, '*') + "b", std::string(5000, 'a')));
}

TEST(ConfigCaseFile, ParamsForPrefersExactNamesThenTheMostSpecificPattern) {
  CaseConfig c = parse_case_text(R"({"input": "a",
    "patch_defaults": {"max_triangle_area": 100},
    "patches": {
      "Buildings*": {"max_triangle_area": 10},
      "Buildings_1*": {"max_triangle_area": 5},
      "Buildings_1": {"max_triangle_area": 1},
      "*": {"sharp_angle_deg": 60},
      "Side_?": {"boundary_type": "symmetry"}
    }})",
                                 "");
  EXPECT_DOUBLE_EQ(c.params_for("Buildings_1").max_triangle_area, 1);   // exact name
  EXPECT_DOUBLE_EQ(c.params_for("Buildings_12").max_triangle_area, 5);  // longer pattern
  EXPECT_DOUBLE_EQ(c.params_for("Buildings_2").max_triangle_area, 10);
  EXPECT_DOUBLE_EQ(c.params_for("Buildings").max_triangle_area, 10);
  EXPECT_EQ(c.params_for("Side_1").boundary_type, "symmetry");
  EXPECT_DOUBLE_EQ(c.params_for("Side_1").max_triangle_area, 100);  // from patch_defaults
  EXPECT_DOUBLE_EQ(c.params_for("Terrain").sharp_angle_deg, 60);    // "*"
  c.patches.erase("*");
  EXPECT_DOUBLE_EQ(c.params_for("Terrain").sharp_angle_deg, 30);  // patch_defaults
}

TEST(ConfigCaseFile, UnmatchedPatchKeysAreReportedWithASuggestion) {
  CaseConfig c = parse_case_text(
      R"({"input": "a", "patches": {"Buidings": {}, "Side_*": {}, "Terrain": {}, "Roof*": {}},
          "wind": {"patches": {"Watr": {"roughness_length": 0.001}, "Top": {}}}})",
      "");
  auto warnings =
      unmatched_patch_keys(c, {"Terrain", "Buildings", "Side_1", "Side_2", "Top", "Water"});
  ASSERT_EQ(warnings.size(), 3u);
  EXPECT_CONTAINS(warnings[2], "/wind/patches/Watr: matches no patch");
  EXPECT_CONTAINS(warnings[2], "did you mean 'Water'?");
  EXPECT_CONTAINS(warnings[0], "/patches/Buidings: matches no patch");
  EXPECT_CONTAINS(warnings[0], "did you mean 'Buildings'?");
  EXPECT_CONTAINS(warnings[1], "/patches/Roof*");
}

TEST(ConfigCaseFile, ValidateChecksConfigurationsBuiltInCode) {
  CaseConfig c;
  EXPECT_THROW(validate(c), CaseError);  // no input
  c.inputs = {"a.obj"};
  EXPECT_NO_THROW(validate(c));
  c.threads = -2;
  try {
    validate(c);
    FAIL();
  } catch (const CaseError& e) {
    EXPECT_EQ(e.json_path(), "/threads");
  }
  c.threads = 0;
  c.patches["Top"].sharp_angle_deg = 200;
  try {
    validate(c);
    FAIL();
  } catch (const CaseError& e) {
    EXPECT_EQ(e.json_path(), "/patches/Top/sharp_angle_deg");
  }
}

TEST(ConfigCaseFile, ReadOptionsFollowTheCase) {
  CaseConfig c = parse_case_text(with(R"("merge_tolerance": 0.5, "stl_axes": "y_up")"), "");
  ReadOptions o = read_options(c);
  EXPECT_DOUBLE_EQ(o.merge_tolerance, 0.5);
  EXPECT_EQ(o.stl_axes, StlAxes::y_up);
}

// --- assets/cases/default.json must say exactly what the code does ----------

namespace {
json default_json() {
  return json::parse(read_text(fs::path(URBANVORO_SOURCE_DIR) / "assets/cases/default.json"));
}
}  // namespace

TEST(ConfigDefaultJson, ParsesToExactlyTheDefaults) {
  const std::string text = read_text(fs::path(URBANVORO_SOURCE_DIR) / "assets/cases/default.json");
  ASSERT_FALSE(text.empty());
  CaseConfig parsed = parse_case_text(text, "");
  CaseConfig defaults;
  defaults.inputs = parsed.inputs;  // the placeholder input
  ASSERT_EQ(parsed.inputs.size(), 1u);
  EXPECT_EQ(to_json(parsed), to_json(defaults));
}

TEST(ConfigDefaultJson, DocumentsEveryKeyOfTheEffectiveConfiguration) {
  CaseConfig defaults;
  defaults.inputs = {"domain.obj"};
  json effective = to_json(defaults);
  const json documented = default_json();
  std::function<void(const json&, const json&, const std::string&)> walk =
      [&](const json& code, const json& doc, const std::string& path) {
        for (const auto& item : code.items()) {
          const std::string p = path + "/" + item.key();
          ASSERT_TRUE(doc.contains(item.key())) << p << " is missing from default.json";
          EXPECT_TRUE(doc.contains("// " + item.key()))
              << p << " has no \"// " << item.key() << "\" comment in default.json";
          if (item.value().is_object()) walk(item.value(), doc[item.key()], p);
        }
        // And nothing documented that the code does not have.
        for (const auto& item : doc.items()) {
          if (item.key().rfind("//", 0) == 0) continue;
          EXPECT_TRUE(code.contains(item.key()))
              << path << "/" << item.key() << " is in default.json but not in to_json";
        }
      };
  walk(effective, documented, "");
}

// --- the wind section (issue 8) ----------------------------------------------

TEST(ConfigWind, DefaultsAndEveryKey) {
  CaseConfig d = parse_case_text(R"({"input": "a"})", "");
  EXPECT_FALSE(d.wind.enabled);
  EXPECT_EQ(d.wind.flow_unit(), Vec3(1, 0, 0));
  EXPECT_EQ(d.wind.params_for("Terrain").role, WindRole::automatic);
  EXPECT_DOUBLE_EQ(d.wind.roughness_for("Terrain"), 0.1);

  CaseConfig c = parse_case_text(R"({"input": "a", "wind": {
      "enabled": true, "flow_direction": [0, -2], "reference_speed": 5,
      "reference_height": 20, "roughness_length": 0.5, "kinematic_viscosity": 1e-5,
      "iterations": 50, "processors": 2,
      "patches": {"Water": {"roughness_length": 0.0002}, "Side_*": {"role": "slip"},
                  "Top": {"role": "symmetry"}}}})",
                                 "");
  const WindParams& w = c.wind;
  EXPECT_TRUE(w.enabled);
  EXPECT_EQ(w.flow_unit(), Vec3(0, -1, 0));
  EXPECT_DOUBLE_EQ(w.reference_speed, 5);
  EXPECT_DOUBLE_EQ(w.reference_height, 20);
  EXPECT_DOUBLE_EQ(w.kinematic_viscosity, 1e-5);
  EXPECT_EQ(w.iterations, 50);
  EXPECT_EQ(w.processors, 2);
  EXPECT_DOUBLE_EQ(w.roughness_for("Water"), 0.0002);
  EXPECT_DOUBLE_EQ(w.roughness_for("Terrain"), 0.5);  // the section's value
  EXPECT_EQ(w.params_for("Water").role, WindRole::automatic);
  EXPECT_EQ(w.params_for("Side_2").role, WindRole::slip);
  EXPECT_EQ(w.params_for("Top").role, WindRole::symmetry);
  CaseConfig again = parse_case_text(to_json(c).dump(), "");
  EXPECT_EQ(to_json(again), to_json(c));
}

TEST(ConfigWind, MistakesNameTheirPath) {
  struct Case {
    const char* member;
    const char* path;
    const char* expect;
  };
  const Case cases[] = {
      {R"("wind": {"enabled": 1})", "/wind/enabled", "enabled must be true or false"},
      {R"("wind": {"flow_direction": [0, 0, 1]})", "/wind/flow_direction", "horizontal"},
      {R"("wind": {"flow_direction": [0, 0]})", "/wind/flow_direction", "not both 0"},
      {R"("wind": {"flow_direction": 90})", "/wind/flow_direction", "[x, y]"},
      {R"("wind": {"flow_direction": [1, "0"]})", "/wind/flow_direction/1", "numbers"},
      {R"("wind": {"reference_speed": 0})", "/wind/reference_speed", "(0, 100]"},
      {R"("wind": {"roughness_length": 20})", "/wind/roughness_length",
       "must be smaller than reference_height (10)"},
      {R"("wind": {"processors": 0})", "/wind/processors", "[1, 4096]"},
      {R"("wind": {"patches": {"Top": {"role": "inflow"}}})", "/wind/patches/Top/role",
       R"("auto" | "inlet" | "outlet" | "slip" | "symmetry" | "rough_wall" | "smooth_wall")"},
      {R"("wind": {"patches": {"Top": {"role": "smoth_wall"}}})", "/wind/patches/Top/role",
       R"(did you mean "smooth_wall"?)"},
      {R"("wind": {"patches": {"Water": {"roughness": 1}}})", "/wind/patches/Water/roughness",
       "did you mean 'roughness_length'?"},
      {R"("wind": {"speed": 3})", "/wind/speed", "did you mean 'reference_speed'?"},
      {R"("flow_direction": [1, 0])", "/flow_direction",
       "belongs in \"wind\" (/wind/flow_direction)"},
      // A near miss in the section wins over a same-named key elsewhere.
      {R"("refinement": {"iterations": 3})", "/refinement/iterations",
       "did you mean 'max_iterations'?"},
  };
  for (const auto& c : cases) {
    CaseError e = error_of(with(c.member));
    EXPECT_EQ(e.json_path(), c.path) << c.member;
    EXPECT_CONTAINS(e.what(), c.expect);
  }
}

// A deterministic cousin of tests/fuzz/fuzz_case.cpp that runs without
// clang: every truncation of default.json and byte substitutions throughout
// it either parse or raise CaseError -- never another exception or a crash.
TEST(ConfigDefaultJson, TruncationsAndByteFlipsAreRejectedCleanly) {
  const std::string text = read_text(fs::path(URBANVORO_SOURCE_DIR) / "assets/cases/default.json");
  std::size_t rejected = 0, accepted = 0;
  auto attempt = [&](const std::string& t) {
    try {
      CaseConfig c = parse_case_text(t, "/case");
      EXPECT_NO_THROW(validate(c));
      ++accepted;
    } catch (const CaseError& e) {
      EXPECT_GT(std::string(e.what()).size(), 0u);
      ++rejected;
    }
  };
  for (std::size_t n = 0; n < text.size(); n += 5) attempt(text.substr(0, n));
  const char replacements[] = {'"', '{', ']', ',', '-', '9', 'x', '\0', '\xff', '*'};
  for (std::size_t i = 0; i < text.size(); i += 7) {
    std::string t = text;
    t[i] = replacements[i % sizeof replacements];
    attempt(t);
  }
  EXPECT_GT(rejected, 0u);
  EXPECT_GT(accepted, 0u);  // e.g. flips inside comments
}

TEST(ConfigCaseFile, CheckScaleRefusesSizesThatCannotFitInMemory) {
  BoundingBox box;
  box.add(Vec3(0, 0, 0));
  box.add(Vec3(120, 80, 40));
  const std::map<std::string, double> areas = {{"Terrain", 9600}, {"Buildings", 5050}};

  CaseConfig ok = parse_case_text(
      with(R"("patch_defaults": {"max_triangle_area": 60}, "interior": {"spacing": 8})"), "");
  EXPECT_NO_THROW(check_scale(ok, box, areas));
  EXPECT_NO_THROW(check_scale(parse_case_text(with(R"("threads": 0)"), ""), box, areas));

  // 5050 / 1e-5 = 5e8 triangles on the buildings alone.
  CaseConfig fine =
      parse_case_text(with(R"("patches": {"Build*": {"max_triangle_area": 1e-5}})"), "");
  try {
    check_scale(fine, box, areas);
    FAIL() << "absurd sizing accepted";
  } catch (const CaseError& e) {
    EXPECT_EQ(e.json_path(), "/patches/Build*/max_triangle_area");
    EXPECT_CONTAINS(e.what(), "patch 'Buildings' alone 5.05e+08");
    EXPECT_CONTAINS(e.what(), "raise max_triangle_area");
  }
  CaseConfig fine_default =
      parse_case_text(with(R"("patch_defaults": {"max_triangle_area": 1e-5})"), "");
  try {
    check_scale(fine_default, box, areas);
    FAIL();
  } catch (const CaseError& e) {
    EXPECT_EQ(e.json_path(), "/patch_defaults/max_triangle_area");
  }

  // 384000 m^3 / 0.01^3 = 3.8e11 lattice sites; the smallest spacing that fits is about 0.157.
  try {
    check_scale(parse_case_text(with(R"("interior": {"spacing": 0.01})"), ""), box, areas);
    FAIL();
  } catch (const CaseError& e) {
    EXPECT_EQ(e.json_path(), "/interior/spacing");
    EXPECT_CONTAINS(e.what(), "3.84e+11 interior sites in the 120 x 80 x 40 domain");
    EXPECT_CONTAINS(e.what(), "use spacing >= 0.157");
  }
  try {
    check_scale(parse_case_text(with(R"("interior": {"method": "random", "density": 1000})"), ""),
                box, areas);
    FAIL();
  } catch (const CaseError& e) {
    EXPECT_EQ(e.json_path(), "/interior/density");
    EXPECT_CONTAINS(e.what(), "use density <= 260");
  }
}
