// The case file's "assembly" section (issue 5): every key, its default, and
// mistakes named by their JSON path.
#include <gtest/gtest.h>

#include "core/config/case_file.h"
#include "core/pipeline/assembly_stage.h"
#include "core/util/errors.h"

namespace urbanvoro {
namespace {

TEST(AssembleConfig, DefaultsEveryKeyAndRoundTrip) {
  const CaseConfig d = parse_case_text(R"({"input": "a"})", "");
  EXPECT_EQ(d.assembly.mode, AssemblyMode::automatic);
  EXPECT_FALSE(d.assembly.skip_bad_buildings);
  EXPECT_DOUBLE_EQ(d.assembly.collapse_edges_relative, 1e-4);
  EXPECT_EQ(d.assembly.close_holes_max_edges, 64);
  EXPECT_DOUBLE_EQ(d.assembly.snap_tolerance, 0.1);
  EXPECT_DOUBLE_EQ(d.assembly.touch_offset, 1e-3);
  EXPECT_DOUBLE_EQ(d.assembly.building_merge_tolerance, 0.01);
  // `urbanvoro assemble` takes its defaults from AssembleOptions, `mesh` and
  // the GUI from the case file: by default both must assemble the same domain.
  const AssembleOptions lib, from_case = assemble_options(d);
  EXPECT_EQ(from_case.skip_bad_buildings, lib.skip_bad_buildings);
  EXPECT_EQ(from_case.collapse_edges_relative, lib.collapse_edges_relative);
  EXPECT_EQ(from_case.close_holes_max_edges, lib.close_holes_max_edges);
  EXPECT_EQ(from_case.snap_tolerance, lib.snap_tolerance);
  EXPECT_EQ(from_case.touch_offset, lib.touch_offset);
  EXPECT_EQ(from_case.building_merge_tolerance, lib.building_merge_tolerance);
  EXPECT_EQ(from_case.sharp_angle_deg, lib.sharp_angle_deg);
  EXPECT_EQ(from_case.building_prefix, lib.building_prefix);
  const CaseConfig c = parse_case_text(R"({"input": "a", "assembly": {"mode": "off",
      "skip_bad_buildings": true, "collapse_edges_relative": 0, "close_holes_max_edges": 8,
      "snap_tolerance": 0.25, "touch_offset": 0.002, "building_merge_tolerance": 0}})",
                                       "");
  EXPECT_EQ(c.assembly.mode, AssemblyMode::off);
  EXPECT_TRUE(c.assembly.skip_bad_buildings);
  EXPECT_DOUBLE_EQ(c.assembly.collapse_edges_relative, 0);
  EXPECT_EQ(c.assembly.close_holes_max_edges, 8);
  EXPECT_DOUBLE_EQ(c.assembly.snap_tolerance, 0.25);
  EXPECT_DOUBLE_EQ(c.assembly.touch_offset, 0.002);
  EXPECT_DOUBLE_EQ(c.assembly.building_merge_tolerance, 0);
  // What `mesh` and the GUI pass to assemble() (core/pipeline/assembly_stage.h).
  const AssembleOptions o = assemble_options(c);
  EXPECT_DOUBLE_EQ(o.touch_offset, 0.002);
  EXPECT_DOUBLE_EQ(o.building_merge_tolerance, 0);
  EXPECT_DOUBLE_EQ(o.snap_tolerance, 0.25);
  EXPECT_EQ(o.close_holes_max_edges, 8);
  EXPECT_EQ(to_json(c)["assembly"]["mode"], "off");
  const CaseConfig again = parse_case_text(to_json(c).dump(), "");
  EXPECT_EQ(to_json(again), to_json(c));
  EXPECT_EQ(parse_case_text(R"({"input": "a", "assembly": {"mode": "on"}})", "").assembly.mode,
            AssemblyMode::on);
}

TEST(AssembleConfig, MistakesNameTheirPath) {
  struct Case {
    const char* member;
    const char* path;
    const char* expect;
  };
  const Case cases[] = {
      {R"("assembly": {"mode": "of"})", "/assembly/mode", "did you mean"},
      {R"("assembly": {"mode": true})", "/assembly/mode", "must be one of"},
      {R"("assembly": {"skip_bad_buildings": 1})", "/assembly/skip_bad_buildings", "true or false"},
      {R"("assembly": {"collapse_edges_relative": 0.5})", "/assembly/collapse_edges_relative",
       "collapse_edges_relative"},
      {R"("assembly": {"close_holes_max_edges": -1})", "/assembly/close_holes_max_edges",
       "close_holes_max_edges"},
      {R"("assembly": {"snap_tolerance": -0.1})", "/assembly/snap_tolerance", "snap_tolerance"},
      {R"("assembly": {"snap_tolerance": "10cm"})", "/assembly/snap_tolerance", "snap_tolerance"},
      {R"("assembly": {"touch_offset": 0.5})", "/assembly/touch_offset", "touch_offset"},
      {R"("assembly": {"touch_offset": -1e-3})", "/assembly/touch_offset", "touch_offset"},
      {R"("assembly": {"building_merge_tolerance": 2})", "/assembly/building_merge_tolerance",
       "building_merge_tolerance"},
      {R"("assembly": {"colapse": 1})", "/assembly/colapse", ""},
      {R"("assembly": "off")", "/assembly", ""},
  };
  for (const auto& c : cases) {
    const std::string text = std::string(R"({"input": "a", )") + c.member + "}";
    try {
      parse_case_text(text, "");
      ADD_FAILURE() << "accepted " << text;
    } catch (const CaseError& e) {
      EXPECT_EQ(e.json_path(), c.path) << text << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
    }
  }
  CaseConfig bad = parse_case_text(R"({"input": "a"})", "");
  bad.assembly.collapse_edges_relative = -1;
  EXPECT_THROW(validate(bad), CaseError);
}

}  // namespace
}  // namespace urbanvoro
