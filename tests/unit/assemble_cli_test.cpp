// `urbanvoro assemble` as a user runs it: exit status, what is written (and
// that nothing is written when the result would be invalid), the report.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/assemble/assemble.h"
#include "core/io/read.h"
#include "domain_shapes.h"

namespace urbanvoro {
namespace {

namespace fs = std::filesystem;

int run(const std::string& args, std::string* out = nullptr) {
  // One log per process: ctest runs the tests of this file in parallel.
  const fs::path log =
      fs::temp_directory_path() / ("assemble_cli_test." + std::to_string(::getpid()) + ".log");
  const std::string cmd =
      std::string(URBANVORO_BIN_DIR) + "/urbanvoro " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  if (out) {
    std::ifstream f(log);
    std::stringstream ss;
    ss << f.rdbuf();
    *out = ss.str();
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Raw City4CFD-like input: domain box (Terrain, sides, Top) and a building
/// whose bottom duplicates terrain triangles; optionally one roof triangle
/// missing.
fs::path write_input(const std::string& name, bool open_roof) {
  TriangleSoup s = test::city_box(false);
  test::add_box(s, {1, 1, 0}, {2, 2, 1}, "Buildings");
  if (open_roof) {
    s.triangles.pop_back();  // the last face of add_box is on the z = 1 side
    s.triangle_patch.pop_back();
    s.triangle_source.pop_back();
  }
  const fs::path p = fs::temp_directory_path() / name;
  write_domain_obj(s, p.string());
  return p;
}

TEST(AssembleCli, WritesAValidDomainAndReport) {
  const fs::path in = write_input("assemble_cli_in.obj", false);
  const fs::path out = fs::temp_directory_path() / "assemble_cli_out.obj";
  const fs::path rep = fs::temp_directory_path() / "assemble_cli_report.json";
  fs::remove(out);
  std::string log;
  ASSERT_EQ(
      run("assemble " + in.string() + " -o " + out.string() + " --report " + rep.string(), &log), 0)
      << log;
  EXPECT_NE(log.find("valid domain"), std::string::npos) << log;
  ASSERT_TRUE(fs::exists(out));
  EXPECT_EQ(run("check " + out.string()), 0);
  std::ifstream f(rep);
  const auto j = nlohmann::json::parse(f);
  EXPECT_TRUE(j["valid"].get<bool>());
  EXPECT_TRUE(j["written"].get<bool>());
  EXPECT_EQ(j["coincident_pairs_removed"].get<int>(), 2);
  EXPECT_NEAR(j["volume_after"].get<double>(), 47, 1e-9);
  EXPECT_TRUE(j["volume_before"].is_null());
  // The geometric tolerance is reported (nothing here is closer than 0.1).
  EXPECT_DOUBLE_EQ(j["snap"]["tolerance"].get<double>(), 0.1);
  EXPECT_EQ(j["snap"]["vertices_merged"].get<int>(), 0);
  fs::remove(in);
  fs::remove(out);
  fs::remove(rep);
}

TEST(AssembleCli, OpenBuildingExits3AndWritesNothing) {
  const fs::path in = write_input("assemble_cli_open.obj", true);
  const fs::path out = fs::temp_directory_path() / "assemble_cli_open_out.obj";
  fs::remove(out);
  std::string log;
  // Gap closing off (by default the missing roof triangle is closed).
  const std::string no_closing = " --close-holes-max-edges 0";
  EXPECT_EQ(run("assemble " + in.string() + " -o " + out.string() + no_closing, &log), 3) << log;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(log.find("building 0 at (1.50, 1.50, 0.50)"), std::string::npos) << log;
  EXPECT_NE(log.find("not a valid closed solid by itself"), std::string::npos) << log;
  EXPECT_NE(log.find("--skip-bad-buildings"), std::string::npos) << log;
  // Left out on request: valid, the building named in the output.
  EXPECT_EQ(
      run("assemble " + in.string() + " -o " + out.string() + no_closing + " --skip-bad-buildings",
          &log),
      0)
      << log;
  EXPECT_NE(log.find("left out building 0"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(out));
  // --force writes the invalid result but still exits 3.
  fs::remove(out);
  EXPECT_EQ(run("assemble " + in.string() + " -o " + out.string() + no_closing + " --force", &log),
            3)
      << log;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_EQ(run("check " + out.string()), 3);
  // With gap closing (the default) the roof is closed and `check` accepts it.
  fs::remove(out);
  EXPECT_EQ(run("assemble " + in.string() + " -o " + out.string(), &log), 0) << log;
  EXPECT_NE(log.find("closed 1 gaps (1 plane) with 1 new faces"), std::string::npos) << log;
  EXPECT_EQ(run("check " + out.string()), 0);
  fs::remove(in);
  fs::remove(out);
}

TEST(AssembleCli, UsageErrorsExit2) {
  EXPECT_EQ(run("assemble"), 2);
  const fs::path in = write_input("assemble_cli_usage.obj", false);
  EXPECT_EQ(run("assemble " + in.string()), 2);  // no -o
  std::string log;
  // A negative tolerance is a usage error; one as large as the domain (4 × 4 × 3)
  // names the option and the largest value that makes sense.
  EXPECT_EQ(run("assemble " + in.string() + " -o /tmp/x.obj --snap-tolerance -1", &log), 2) << log;
  EXPECT_EQ(run("assemble " + in.string() + " -o /tmp/x.obj --snap-tolerance 5", &log), 2) << log;
  EXPECT_NE(log.find("snap_tolerance"), std::string::npos) << log;
  EXPECT_NE(log.find("below 0.75"), std::string::npos) << log;
  fs::remove(in);
  EXPECT_EQ(run("assemble /nonexistent/x.obj -o /tmp/x.obj", &log), 3) << log;
  EXPECT_NE(log.find("/nonexistent/x.obj"), std::string::npos) << log;
}

}  // namespace
}  // namespace urbanvoro
