// Outputs appear whole or not at all: failure paths leave nothing behind and
// a previous result survives until the new one is complete.
#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>

#include "core/util/atomic_file.h"
#include "export_test_meshes.h"

namespace fs = std::filesystem;
using namespace urbanvoro;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}
}  // namespace

TEST(ExportAtomicFile, WritesAndReplacesWithoutLeavingTemporaries) {
  const fs::path dir = test::fresh_dir("atomic_write");
  write_file_atomic(dir / "a.txt", "first");
  EXPECT_EQ(slurp(dir / "a.txt"), "first");
  write_file_atomic(dir / "a.txt", "second, longer");
  EXPECT_EQ(slurp(dir / "a.txt"), "second, longer");
  EXPECT_EQ(entries(dir), 1u);
  EXPECT_EQ(fs::status(dir / "a.txt").permissions() & fs::perms::others_read,
            fs::perms::others_read);
  fs::remove_all(dir);
}

TEST(ExportAtomicFile, UnwritableFolderGivesAClearError) {
  const fs::path dir = test::fresh_dir("atomic_unwritable");
  write_file_atomic(dir / "plain_file", "x");
  // A folder that cannot exist (its parent is a file): fails for root too.
  const fs::path target = dir / "plain_file" / "points";
  try {
    write_file_atomic(target, "data");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(target.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("Not a directory"), std::string::npos) << msg;
  }
  EXPECT_EQ(entries(dir), 1u);
  fs::remove_all(dir);
}

TEST(ExportAtomicFile, AbandonedWriterRemovesItsTemporary) {
  const fs::path dir = test::fresh_dir("atomic_abandon");
  write_file_atomic(dir / "points", "old");
  {
    AtomicFileWriter w(dir / "points");
    w << "half of a new file";
    // no commit: as when an exception unwinds the writer
  }
  EXPECT_EQ(slurp(dir / "points"), "old");
  EXPECT_EQ(entries(dir), 1u);
  fs::remove_all(dir);
}

TEST(ExportStagingDirectory, CommitReplacesSameNamesAndKeepsOthers) {
  const fs::path root = test::fresh_dir("staging_commit");
  const fs::path out = root / "case";
  fs::create_directories(out / "constant" / "polyMesh");
  write_file_atomic(out / "report.json", "old report");
  write_file_atomic(out / "notes.txt", "user notes");
  write_file_atomic(out / "constant" / "polyMesh" / "cellZones", "stale zones");
  write_file_atomic(out / "constant" / "transportProperties", "user physics");
  {
    StagingDirectory stage(out);
    EXPECT_EQ(stage.path().parent_path(), root);
    write_file_atomic(stage.file("report.json"), "new report");
    write_file_atomic(stage.file("constant/polyMesh/points"), "new points");
    EXPECT_EQ(slurp(out / "report.json"), "old report");  // nothing visible before commit
    stage.commit();
  }
  EXPECT_EQ(slurp(out / "report.json"), "new report");
  EXPECT_EQ(slurp(out / "notes.txt"), "user notes");
  EXPECT_EQ(slurp(out / "constant" / "transportProperties"), "user physics");
  EXPECT_EQ(slurp(out / "constant" / "polyMesh" / "points"), "new points");
  // polyMesh is replaced as a whole: an old mesh's zones would not fit.
  EXPECT_FALSE(fs::exists(out / "constant" / "polyMesh" / "cellZones"));
  EXPECT_EQ(entries(root), 1u);  // no staging or ".old" folder left
  fs::remove_all(root);
}

TEST(ExportStagingDirectory, ExceptionLeavesPreviousResultUntouched) {
  const fs::path root = test::fresh_dir("staging_throw");
  const fs::path out = root / "case";
  fs::create_directories(out);
  write_file_atomic(out / "report.json", "old report");
  try {
    StagingDirectory stage(out);
    write_file_atomic(stage.file("report.json"), "new report");
    write_file_atomic(stage.file("constant/polyMesh/points"), "half a mesh");
    throw std::runtime_error("disk full");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(slurp(out / "report.json"), "old report");
  EXPECT_FALSE(fs::exists(out / "constant"));
  EXPECT_EQ(entries(root), 1u);
  fs::remove_all(root);
}

TEST(ExportStagingDirectory, NewTargetAppearsOnlyOnCommit) {
  const fs::path root = test::fresh_dir("staging_new");
  const fs::path out = root / "nested" / "case";
  {
    StagingDirectory stage(out);
    write_file_atomic(stage.file("a"), "1");
    EXPECT_FALSE(fs::exists(out));
    stage.commit();
  }
  EXPECT_EQ(slurp(out / "a"), "1");
  EXPECT_EQ(entries(out.parent_path()), 1u);
  fs::remove_all(root);
}

TEST(ExportStagingDirectory, TargetThatIsAFileOrUnderAFileIsRefused) {
  const fs::path root = test::fresh_dir("staging_file");
  write_file_atomic(root / "f", "x");
  EXPECT_THROW(StagingDirectory{root / "f"}, std::runtime_error);
  try {
    StagingDirectory stage(root / "f" / "case");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((root / "f").string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(entries(root), 1u);
  fs::remove_all(root);
}
