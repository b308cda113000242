// `urbanvoro check` as a user runs it: exit status (0 valid, 3 invalid input,
// 2 usage or case-file error), messages that name file:line, --json output.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace {

namespace fs = std::filesystem;
const fs::path kData = URBANVORO_DATA_DIR;
const fs::path kBin = fs::path(URBANVORO_BIN_DIR) / "urbanvoro";

struct CliRun {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class DomainCheckCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(kBin)) << kBin
                                  << " is not built (cmake --build build --target urbanvoro)";
    dir_ = fs::temp_directory_path() /
           ("urbanvoro_check_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliRun run(const std::string& args) {
    const fs::path out = dir_ / "stdout", err = dir_ / "stderr";
    const std::string cmd = "'" + kBin.string() + "' " + args + " > '" + out.string() + "' 2> '" +
                            err.string() + "' < /dev/null";
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  static std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

  fs::path dir_;
};

TEST_F(DomainCheckCli, ValidCubeExitsZeroWithSummary) {
  const CliRun r = run("check " + q(kData / "plc/cube.off"));
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("triangles:  12"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("enclosed volume: 8"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("result: VALID"), std::string::npos) << r.out;
}

TEST_F(DomainCheckCli, ReportsTheProtectedFeaturesRefinementWillUse) {
  // The cube's 12 sharp edges and 8 corners; its face diagonals are not sharp.
  CliRun r = run("check --json " + q(kData / "plc/cube.off"));
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["protected"]["edges"].get<int>(), 12);
  EXPECT_EQ(j["protected"]["corners"].get<int>(), 8);
  EXPECT_EQ(j["protected"]["smooth_regions"].get<int>(), 6);
  // The human summary of a case file: the sample's box, building and coplanar
  // Water outline edges (patch boundaries are protected where the surface is
  // flat too). Fixed geometry, so a different count means detection changed.
  r = run("check " + q(fs::path(URBANVORO_SOURCE_DIR) / "assets/samples/two_buildings/case.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("protected:  106 edges, 28 corners"), std::string::npos) << r.out;
}

TEST_F(DomainCheckCli, City4cfdSampleListsItsPatches) {
  const CliRun r = run("check " + q(kData / "city4cfd/single_building.obj"));
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  for (const char* patch : {"Terrain", "Buildings", "Top", "Side_1", "Back", "Side_2", "Front"})
    EXPECT_NE(r.out.find(std::string("  ") + patch + " "), std::string::npos) << patch << r.out;
  EXPECT_NE(r.out.find("bounding box: (-60, -60, 0) to (140, 60, 80)"), std::string::npos) << r.out;
}

TEST_F(DomainCheckCli, OpenCubeExitsThreeAndNamesFileAndLine) {
  const CliRun r = run("check " + q(kData / "bad/open_cube.off"));
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("[open_boundary]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("open_cube.off:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("result: INVALID"), std::string::npos) << r.out;
}

TEST_F(DomainCheckCli, JsonReportHasTheSameContent) {
  CliRun r = run("check --json " + q(kData / "bad/open_cube.off"));
  EXPECT_EQ(r.code, 3) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["valid"].get<bool>());
  EXPECT_EQ(j["triangles"], 10);
  ASSERT_FALSE(j["diagnostics"].empty());
  EXPECT_EQ(j["diagnostics"][0]["kind"], "open_boundary");
  EXPECT_EQ(j["diagnostics"][0]["severity"], "error");
  const std::string src = j["diagnostics"][0]["locations"][0]["source"];
  EXPECT_NE(src.find("open_cube.off:"), std::string::npos) << src;

  r = run("check " + q(kData / "city4cfd/single_building.obj") + " --json");
  EXPECT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["valid"].get<bool>());
  EXPECT_EQ(j["patches"].size(), 7u);
  EXPECT_EQ(j["shell_count"], 1);
  EXPECT_GT(j["enclosed_volume"].get<double>(), 0);
  EXPECT_EQ(j["bounding_box"]["max"][2], 80);
}

TEST_F(DomainCheckCli, SeattleSelfIntersectionsAreListedAsFacePairs) {
  const CliRun r = run("check --json " + q(kData / "real/seattle_domain.obj"));
  EXPECT_EQ(r.code, 3) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  bool found = false;
  for (const auto& d : j["diagnostics"])
    if (d["kind"] == "self_intersection") {
      found = true;
      EXPECT_EQ(d["count"], 7);
      for (const auto& l : d["locations"]) {
        EXPECT_TRUE(l.contains("face"));
        EXPECT_TRUE(l.contains("other_face"));
        EXPECT_NE(l["source"].get<std::string>().find("seattle_domain.obj:"), std::string::npos);
      }
    }
  EXPECT_TRUE(found) << r.out;
}

TEST_F(DomainCheckCli, BrokenFileExitsThreeNamingTheLine) {
  const fs::path bad = write("broken.obj", "v 0 0 0\nv 1 0 0\nv 0 1 oops\nf 1 2 3\n");
  const CliRun r = run("check " + q(bad));
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("broken.obj:3"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;

  const CliRun j = run("check --json " + q(bad));
  EXPECT_EQ(j.code, 3);
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  EXPECT_FALSE(doc["valid"].get<bool>());
  EXPECT_EQ(doc["diagnostics"][0]["kind"], "read_error");
}

TEST_F(DomainCheckCli, MissingFileExitsThree) {
  const CliRun r = run("check " + q(dir_ / "no_such_file.obj"));
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("no_such_file.obj"), std::string::npos) << r.err;
}

TEST_F(DomainCheckCli, UsageErrorsExitTwo) {
  EXPECT_EQ(run("check").code, 2);
  EXPECT_EQ(run("check --frobnicate " + q(kData / "plc/cube.off")).code, 2);
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("check --max-locations 0 " + q(kData / "plc/cube.off")).code, 2);
}

TEST_F(DomainCheckCli, CaseFileInputIsRead) {
  const fs::path c =
      write("case.json", "{\"input\": \"" + (kData / "plc/cube.off").string() + "\"}\n");
  const CliRun r = run("check " + q(c));
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("cube.off"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("result: VALID"), std::string::npos) << r.out;
}

TEST_F(DomainCheckCli, BadCaseFileExitsTwoNamingTheKey) {
  const fs::path c = write("typo.json", "{\"input\": \"" + (kData / "plc/cube.off").string() +
                                            "\", \"merge_tolerence\": 0.1}\n");
  const CliRun r = run("check " + q(c));
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("merge_tolerence"), std::string::npos) << r.err;
  const fs::path broken = write("broken.json", "{\"input\": \n");
  EXPECT_EQ(run("check " + q(broken)).code, 2);
  EXPECT_EQ(run("check " + q(dir_ / "missing.json")).code, 2);
}

}  // namespace
