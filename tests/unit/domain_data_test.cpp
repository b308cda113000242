// Validation of the shared test geometry (../shared/data, see its SOURCES.md):
// what `urbanvoro check` must accept and what it must explain.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/domain/domain.h"
#include "core/io/read.h"

namespace urbanvoro {
namespace {

const std::filesystem::path kData = URBANVORO_DATA_DIR;

ValidationResult check(const std::filesystem::path& relative) {
  return validate(read_surface({kData / relative}));
}

std::string dump(const ValidationResult& r) {
  std::string s;
  for (const auto& d : r.diagnostics.items)
    s += std::string(to_string(d.severity)) + " " + d.kind + " (" + std::to_string(d.count) +
         "): " + d.message + "\n";
  return s;
}

TEST(DomainData, OpenCubeHasOneHoleNamingTheFile) {
  for (const char* name : {"bad/open_cube.off", "bad/hedra_open.off"}) {
    SCOPED_TRACE(name);
    const ValidationResult r = check(name);
    EXPECT_FALSE(r.valid());
    const Diagnostic* d = r.diagnostics.find("open_boundary");
    ASSERT_NE(d, nullptr) << dump(r);
    EXPECT_EQ(d->count, 1u);
    ASSERT_FALSE(d->where.empty());
    // "…/open_cube.off:LINE" — a 1-based line of the file.
    const std::string& src = d->where[0].source;
    EXPECT_NE(src.find(std::filesystem::path(name).filename().string() + ":"), std::string::npos)
        << src;
  }
}

TEST(DomainData, OpenCubeHoleIsTheMissingSquare) {
  const ValidationResult r = check("bad/open_cube.off");
  const Diagnostic* d = r.diagnostics.find("open_boundary");
  ASSERT_NE(d, nullptr);
  EXPECT_NE(d->where[0].detail.find("4 edges"), std::string::npos) << d->where[0].detail;
}

TEST(DomainData, CgalMeshesAreValidClosedSurfaces) {
  for (const char* name :
       {"plc/cube.off", "plc/cube-meshed.off", "plc/sphere966.off", "plc/fandisk.off",
        "plc/joint.off", "plc/part.off", "plc/u.off", "plc/cross.off", "plc/oblong.off"}) {
    SCOPED_TRACE(name);
    const ValidationResult r = check(name);
    EXPECT_TRUE(r.valid()) << dump(r);
    EXPECT_GT(r.domain.enclosed_volume, 0);
    EXPECT_EQ(r.domain.shell_count, 1u);
  }
}

TEST(DomainData, CubeVolumeIsItsBoundingBox) {
  for (const char* name : {"plc/cube.off", "plc/cube-meshed.off"}) {
    SCOPED_TRACE(name);
    const ValidationResult r = check(name);
    ASSERT_TRUE(r.valid()) << dump(r);
    const Vec3 e = r.domain.bbox.extent();
    EXPECT_NEAR(r.domain.enclosed_volume, e.x * e.y * e.z, 1e-9 * e.x * e.y * e.z);
    EXPECT_NEAR(r.domain.area, 2 * (e.x * e.y + e.y * e.z + e.z * e.x), 1e-9);
  }
  // cube.off is the cube [-1, 1]³.
  EXPECT_NEAR(check("plc/cube.off").domain.enclosed_volume, 8.0, 1e-12);
}

TEST(DomainData, SphereVolumeIsCloseToTheBall) {
  const ValidationResult r = check("plc/sphere966.off");
  ASSERT_TRUE(r.valid());
  const double ball = 4.0 / 3.0 * M_PI * 1000.0;  // r = 10
  EXPECT_LT(r.domain.enclosed_volume, ball);      // inscribed polyhedron
  EXPECT_GT(r.domain.enclosed_volume, 0.98 * ball);
}

TEST(DomainData, City4cfdSamplesAreValidWithTheirPatches) {
  for (const char* name : {"city4cfd/single_building.obj", "city4cfd/block_3x3_water.obj",
                           "city4cfd/box_building_water.obj"}) {
    SCOPED_TRACE(name);
    const ValidationResult r = check(name);
    EXPECT_TRUE(r.valid()) << dump(r);
    EXPECT_GT(r.domain.enclosed_volume, 0);
    bool has_terrain = false;
    for (const auto& p : r.domain.patches) has_terrain |= p.name == "Terrain" && p.faces > 0;
    EXPECT_TRUE(has_terrain);
  }
}

TEST(DomainData, SingleBuildingVolumeIsBoxMinusBuilding) {
  const TriangleSoup soup = read_surface({kData / "city4cfd/single_building.obj"});
  const ValidationResult r = validate(soup);
  ASSERT_TRUE(r.valid()) << dump(r);
  // The building: the bounding box of the Buildings patch (walls and roof),
  // standing on the flat terrain.
  BoundingBox building;
  const std::uint32_t b = static_cast<std::uint32_t>(
      std::find(soup.patch_names.begin(), soup.patch_names.end(), "Buildings") -
      soup.patch_names.begin());
  ASSERT_LT(b, soup.patch_names.size());
  for (std::size_t t = 0; t < soup.triangles.size(); ++t)
    if (soup.triangle_patch[t] == b)
      for (auto v : soup.triangles[t]) building.add(soup.points[v]);
  const Vec3 be = building.extent(), de = r.domain.bbox.extent();
  ASSERT_GT(be.x * be.y * be.z, 0);
  EXPECT_NEAR(r.domain.enclosed_volume, de.x * de.y * de.z - be.x * be.y * be.z, 1e-6);
  // The normals point out of the fluid: the roof's normal points down, into the building.
  const TriangleSoup& s = r.domain.surface;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    if (s.triangle_patch[t] != b) continue;
    const auto& tr = s.triangles[t];
    const Vec3 n = cross(s.points[tr[1]] - s.points[tr[0]], s.points[tr[2]] - s.points[tr[0]]);
    if (std::abs(n.z) > 0.99 * length(n)) {
      EXPECT_LT(n.z, 0) << "roof triangle " << t;
    }
  }
}

TEST(DomainData, SeattleDomainHasSevenSelfIntersectingPairs) {
  const ValidationResult r = check("real/seattle_domain.obj");
  EXPECT_FALSE(r.valid());
  const Diagnostic* d = r.diagnostics.find("self_intersection");
  ASSERT_NE(d, nullptr) << dump(r);
  EXPECT_EQ(d->count, 7u);
  ASSERT_EQ(d->where.size(), 7u);
  for (const auto& l : d->where) {
    EXPECT_NE(l.source.find("seattle_domain.obj:"), std::string::npos);
    EXPECT_GE(l.other_face, 0);
    EXPECT_NE(l.face, l.other_face);
  }
  EXPECT_EQ(r.domain.shell_count, 7u);
  // Nothing else is wrong with it.
  EXPECT_EQ(r.diagnostics.find("open_boundary"), nullptr);
  EXPECT_EQ(r.diagnostics.find("non_manifold_edge"), nullptr);
}

TEST(DomainData, DelftCity4cfdOutputIsRejectedWithItsRealProblems) {
  // City4CFD 0.5 output (issue 5): building bottoms duplicate the terrain
  // triangles under them, adjacent buildings share wall lines.
  const ValidationResult r = check("real/delft_city4cfd/Delft_lod12.obj");
  EXPECT_FALSE(r.valid());
  const Diagnostic* coincident = r.diagnostics.find("coincident_faces");
  ASSERT_NE(coincident, nullptr) << dump(r);
  EXPECT_EQ(coincident->count, 1670u);
  const Diagnostic* nm = r.diagnostics.find("non_manifold_edge");
  ASSERT_NE(nm, nullptr) << dump(r);
  EXPECT_EQ(nm->count, 3179u);
  EXPECT_NE(r.diagnostics.find("self_intersection"), nullptr);
  EXPECT_EQ(r.diagnostics.find("duplicate_face"), nullptr);
  EXPECT_EQ(r.diagnostics.find("open_boundary"), nullptr);
  ASSERT_FALSE(coincident->where.empty());
  EXPECT_NE(coincident->where[0].source.find("Delft_lod12.obj:"), std::string::npos);
}

}  // namespace
}  // namespace urbanvoro
