// OpenFOAM polyMesh writer: what OpenFOAM itself accepts (checkMesh), what
// reads back, and what it refuses to write.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>

#include "core/export/polymesh_writer.h"
#include "export_test_meshes.h"

namespace fs = std::filesystem;
using namespace urbanvoro;

namespace {

void expect_same_mesh(const PolyMesh& written, const PolyMesh& read) {
  ASSERT_EQ(read.points.size(), written.points.size());
  for (std::size_t i = 0; i < read.points.size(); ++i)
    EXPECT_EQ(read.points[i], written.points[i] + written.origin) << "point " << i;
  EXPECT_EQ(read.face_offsets, written.face_offsets);
  EXPECT_EQ(read.face_points, written.face_points);
  EXPECT_EQ(read.owner, written.owner);
  EXPECT_EQ(read.neighbour, written.neighbour);
  EXPECT_EQ(read.cell_count, written.cell_count);
  ASSERT_EQ(read.patches.size(), written.patches.size());
  for (std::size_t p = 0; p < read.patches.size(); ++p) {
    EXPECT_EQ(read.patches[p].name, written.patches[p].name);
    EXPECT_EQ(read.patches[p].type, written.patches[p].type);
    EXPECT_EQ(read.patches[p].start, written.patches[p].start);
    EXPECT_EQ(read.patches[p].size, written.patches[p].size);
  }
}

void write_case(const PolyMesh& m, const fs::path& dir, FoamFormat format) {
  write_polymesh(m, dir, format);
  write_foam_system_files(dir);
}

}  // namespace

TEST(ExportPolyMesh, SingleHexPassesCheckMeshAndReadsBack) {
  const PolyMesh m = test::hex_block(1, 1, 1);
  ASSERT_TRUE(polymesh_problems(m).empty());
  const fs::path dir = test::fresh_dir("single_hex");
  write_case(m, dir, FoamFormat::ascii);
  int status = 0;
  const std::string log = test::run_check_mesh(dir, &status);
  EXPECT_EQ(status, 0) << log;
  EXPECT_NE(log.find("Mesh OK"), std::string::npos) << log;
  EXPECT_NE(log.find("cells:            1"), std::string::npos) << log;
  expect_same_mesh(m, read_polymesh(dir));
  fs::remove_all(dir);
}

TEST(ExportPolyMesh, HexBlockWithLargeOriginAsciiAndBinary) {
  // National-grid-sized coordinates (thesis data is in RD New): the written
  // user coordinates must read back bit for bit.
  const PolyMesh m = test::hex_block(2, 2, 2, {0.1, 0.3, 7.0 / 3.0}, {85123.456, 446789.012, -2.5});
  for (FoamFormat format : {FoamFormat::ascii, FoamFormat::binary}) {
    SCOPED_TRACE(format == FoamFormat::ascii ? "ascii" : "binary");
    const fs::path dir =
        test::fresh_dir(format == FoamFormat::ascii ? "block_ascii" : "block_binary");
    write_case(m, dir, format);
    int status = 0;
    const std::string log = test::run_check_mesh(dir, &status);
    EXPECT_EQ(status, 0) << log;
    EXPECT_NE(log.find("Mesh OK"), std::string::npos) << log;
    EXPECT_NE(log.find("cells:            8"), std::string::npos) << log;
    EXPECT_NE(log.find("internal faces:   12"), std::string::npos) << log;
    const PolyMesh back = read_polymesh(dir);
    expect_same_mesh(m, back);
    const auto vol = polymesh_cell_volumes(back);
    const double total = std::accumulate(vol.begin(), vol.end(), 0.0);
    // Adding the origin rounds each coordinate to the ulp of 4.5e5 (6e-11),
    // which moves the cell sizes by that much: 1e-9 relative, not exact.
    EXPECT_NEAR(total, 8 * 0.1 * 0.3 * 7.0 / 3.0, 1e-9 * 0.56);
    for (double v : vol) EXPECT_GT(v, 0);
    fs::remove_all(dir);
  }
}

TEST(ExportPolyMesh, OwnerNeighbourHeadersCarryTheCounts) {
  const PolyMesh m = test::hex_block(2, 2, 2);
  const fs::path dir = test::fresh_dir("note");
  write_polymesh(m, dir);
  for (const char* name : {"owner", "neighbour"}) {
    std::ifstream in(dir / "constant/polyMesh" / name);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("note        \"nPoints:27  nCells:8  nFaces:36  nInternalFaces:12\""),
              std::string::npos)
        << text.substr(0, 800);
  }
  fs::remove_all(dir);
}

namespace {
void expect_refused(const PolyMesh& m, const std::string& words) {
  const fs::path dir = test::fresh_dir("refused");
  try {
    write_polymesh(m, dir / "case");
    ADD_FAILURE() << "wrote an invalid mesh (expected: " << words << ")";
  } catch (const PolyMeshError& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "case")) << "a refused mesh left files behind";
  fs::remove_all(dir);
}
}  // namespace

TEST(ExportPolyMesh, RefusesOwnerNotBelowNeighbour) {
  PolyMesh m = test::hex_block(2, 1, 1);
  std::swap(m.owner[0], m.neighbour[0]);
  expect_refused(m, "not below neighbour");
}

TEST(ExportPolyMesh, RefusesWrongInternalOrder) {
  PolyMesh m = test::hex_block(2, 2, 1);
  // Swap two internal faces (their points with them) so the mesh stays closed.
  std::swap(m.neighbour[0], m.neighbour[1]);
  std::swap_ranges(m.face_points.begin(), m.face_points.begin() + 4, m.face_points.begin() + 4);
  expect_refused(m, "upper-triangular");
}

TEST(ExportPolyMesh, RefusesFlippedFace) {
  PolyMesh m = test::hex_block(2, 2, 2);
  const auto last = m.face_count() - 1;
  std::reverse(m.face_points.begin() + m.face_offsets[last], m.face_points.end());
  expect_refused(m, "oriented the wrong way");
}

TEST(ExportPolyMesh, RefusesNonFinitePoint) {
  PolyMesh m = test::hex_block(1, 1, 1);
  m.points[3].y = std::numeric_limits<double>::infinity();
  expect_refused(m, "point 3 is not finite");
}

TEST(ExportPolyMesh, RefusesPointIndexOutOfRange) {
  PolyMesh m = test::hex_block(1, 1, 1);
  m.face_points[5] = 99;
  expect_refused(m, "beyond the 8 points");
}

TEST(ExportPolyMesh, RefusesPatchesThatDoNotCoverTheBoundary) {
  PolyMesh m = test::hex_block(2, 2, 2);
  m.patches.back().size -= 1;
  expect_refused(m, "patches cover faces up to");
  PolyMesh n = test::hex_block(2, 2, 2);
  n.patches[1].name = "Top patch";
  expect_refused(n, "not a valid OpenFOAM word");
}

TEST(ExportPolyMesh, RefusesDegenerateFace) {
  PolyMesh m = test::hex_block(1, 1, 1);
  // A face that repeats a point (what merged circumcentres must never leave).
  m.face_points[1] = m.face_points[0];
  expect_refused(m, "repeats a point");
}
