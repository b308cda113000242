// The wind case (issue 8): patch roles from City4CFD names and geometry, the
// Sides split, the measured non-orthogonality, and the written files read
// back as OpenFOAM would read them.
#include "core/windcase/wind_case.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/config/case_file.h"
#include "core/domain/domain.h"
#include "core/io/read.h"
#include "core/util/errors.h"
#include "tests/unit/wind_box_mesh.h"
#include "tests/unit/wind_foam_dict.h"

namespace urbanvoro {
namespace {

namespace fs = std::filesystem;
using windtest::BoxSpec;
using windtest::make_box_mesh;
using windtest::read_foam_dict;

BoxSpec city_box() {
  BoxSpec s;
  s.b0 = {8, 4, 0};
  s.b1 = {10, 6, 3};  // a 20 m x 20 m x 30 m building
  return s;
}

std::map<std::string, WindPatchRole> roles_by_name(const PolyMesh& mesh, const WindParams& w) {
  std::map<std::string, WindPatchRole> out;
  for (auto& r : assign_wind_roles(wind_patch_infos(mesh), w)) out[r.name] = r;
  return out;
}

WindParams flow(double x, double y) {
  WindParams w;
  w.flow_direction = {x, y, 0};
  return w;
}

// Sum of the oriented face areas of every cell: zero when each cell is
// closed and its faces point out of it (owner) / into it (neighbour).
double max_cell_area_imbalance(const PolyMesh& m) {
  std::vector<Vec3> sum(m.cell_count);
  for (std::size_t f = 0; f < m.face_count(); ++f) {
    Vec3 a{};
    const auto b = m.face_offsets[f], e = m.face_offsets[f + 1];
    for (auto i = b; i < e; ++i) {
      const Vec3& p = m.points[m.face_points[i]];
      const Vec3& q = m.points[m.face_points[i + 1 < e ? i + 1 : b]];
      a += 0.5 * cross(p, q);
    }
    sum[m.owner[f]] += a;
    if (f < m.internal_face_count()) sum[m.neighbour[f]] -= a;
  }
  double worst = 0;
  for (const Vec3& s : sum) worst = std::max(worst, length(s));
  return worst;
}

TEST(WindRoles, FlowPlusXMakesFrontTheInletAndBackTheOutlet) {
  const PolyMesh mesh = make_box_mesh(city_box());
  const auto r = roles_by_name(mesh, WindParams{});  // default flow +x
  EXPECT_EQ(r.at("Front").role, WindRole::inlet);
  EXPECT_EQ(r.at("Back").role, WindRole::outlet);
  EXPECT_EQ(r.at("Side_1").role, WindRole::slip);
  EXPECT_EQ(r.at("Side_2").role, WindRole::slip);
  EXPECT_EQ(r.at("Top").role, WindRole::slip);
  EXPECT_EQ(r.at("Terrain").role, WindRole::rough_wall);
  EXPECT_DOUBLE_EQ(r.at("Terrain").roughness_length, 0.1);
  EXPECT_EQ(r.at("Buildings").role, WindRole::smooth_wall);
}

TEST(WindRoles, FlowMinusYMakesSide2TheInlet) {
  const PolyMesh mesh = make_box_mesh(city_box());
  const auto r = roles_by_name(mesh, flow(0, -3));  // any length
  EXPECT_EQ(r.at("Side_2").role, WindRole::inlet);  // y max: its normal +y opposes -y
  EXPECT_EQ(r.at("Side_1").role, WindRole::outlet);
  EXPECT_EQ(r.at("Front").role, WindRole::slip);
  EXPECT_EQ(r.at("Back").role, WindRole::slip);
}

TEST(WindRoles, ObliqueFlowEntersThroughBothUpwindSides) {
  const PolyMesh mesh = make_box_mesh(city_box());
  const auto r = roles_by_name(mesh, flow(1, 1));
  EXPECT_EQ(r.at("Front").role, WindRole::inlet);
  EXPECT_EQ(r.at("Side_1").role, WindRole::inlet);
  EXPECT_EQ(r.at("Back").role, WindRole::outlet);
  EXPECT_EQ(r.at("Side_2").role, WindRole::outlet);
  // 10° off +x: only the side that faces the wind is an inlet.
  const auto r10 = roles_by_name(mesh, flow(std::cos(0.1745), std::sin(0.1745)));
  EXPECT_EQ(r10.at("Front").role, WindRole::inlet);
  EXPECT_EQ(r10.at("Side_1").role, WindRole::slip);
  EXPECT_EQ(r10.at("Back").role, WindRole::outlet);
}

TEST(WindRoles, CaseFileRolesAndRoughnessByGlobWin) {
  const PolyMesh mesh = make_box_mesh(city_box());
  const CaseConfig cfg = parse_case_text(R"({
    "input": "x.obj",
    "wind": {"roughness_length": 0.05,
             "patches": {"Terrain*": {"roughness_length": 0.5},
                         "Side_1": {"role": "inlet"},
                         "Top": {"role": "slip"}}}})",
                                         "/tmp");
  const auto r = roles_by_name(mesh, cfg.wind);
  EXPECT_EQ(r.at("Side_1").role, WindRole::inlet);
  EXPECT_EQ(r.at("Side_1").reason, "case file");
  EXPECT_EQ(r.at("Front").role, WindRole::inlet);
  EXPECT_DOUBLE_EQ(r.at("Terrain").roughness_length, 0.5);
}

TEST(WindRoles, NoInletIsACaseErrorThatSaysWhatToDo) {
  const PolyMesh mesh = make_box_mesh(city_box());
  WindParams w;
  w.patches["Front"].role = WindRole::slip;
  w.patches["Side_*"].role = WindRole::slip;
  // Back is the only side left and lies downwind.
  try {
    assign_wind_roles(wind_patch_infos(mesh), w);
    FAIL() << "expected CaseError";
  } catch (const CaseError& e) {
    EXPECT_EQ(e.json_path(), "/wind/patches");
    EXPECT_NE(std::string(e.what()).find("no inlet"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("\"inlet\""), std::string::npos) << e.what();
  }
}

TEST(WindRoles, WallRoleOnAPlainPatchIsRefusedAndPrepareFixesTheType) {
  PolyMesh mesh = make_box_mesh(city_box());
  mesh.patches[0].type = "patch";  // Terrain
  try {
    assign_wind_roles(wind_patch_infos(mesh), WindParams{});
    FAIL() << "expected CaseError";
  } catch (const CaseError& e) {
    EXPECT_EQ(e.json_path(), "/wind/patches/Terrain");
  }
  const auto notes = prepare_wind_mesh(mesh, WindParams{});
  EXPECT_EQ(mesh.patches[0].type, "wall");
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("Terrain"), std::string::npos);
  EXPECT_NO_THROW(assign_wind_roles(wind_patch_infos(mesh), WindParams{}));
}

TEST(WindRoles, UnsplitSidesIsRefused) {
  BoxSpec s = city_box();
  s.single_sides = true;
  const PolyMesh mesh = make_box_mesh(s);
  EXPECT_THROW(assign_wind_roles(wind_patch_infos(mesh), WindParams{}), CaseError);
}

// The bundled urban sample (assets/samples/two_buildings), before meshing:
// its City4CFD patches and the case file's wind section give these roles.
TEST(WindRoles, BundledSampleGetsCity4CfdRoles) {
  const CaseConfig cfg =
      load_case_file(fs::path(URBANVORO_SOURCE_DIR) / "assets/samples/two_buildings/case.json");
  ReadOptions options;
  options.merge_tolerance = cfg.merge_tolerance;
  options.stl_axes = cfg.stl_axes;
  ValidationResult v = validate(read_surface(cfg.inputs, options));
  ASSERT_TRUE(v.valid());
  std::map<std::string, WindPatchRole> r;
  for (auto& role : preview_wind_roles(v.domain, cfg.wind)) r[role.name] = role;
  ASSERT_EQ(r.size(), 8u);
  EXPECT_EQ(r.at("Front").role, WindRole::inlet);  // flow +x in the case file
  EXPECT_EQ(r.at("Back").role, WindRole::outlet);
  EXPECT_EQ(r.at("Side_1").role, WindRole::slip);
  EXPECT_EQ(r.at("Side_2").role, WindRole::slip);
  EXPECT_EQ(r.at("Top").role, WindRole::slip);
  EXPECT_EQ(r.at("Terrain").role, WindRole::rough_wall);
  EXPECT_DOUBLE_EQ(r.at("Terrain").roughness_length, cfg.wind.roughness_length);
  EXPECT_EQ(r.at("Water").role, WindRole::rough_wall);
  EXPECT_DOUBLE_EQ(r.at("Water").roughness_length, 0.0002);  // the case file's Water entry
  EXPECT_EQ(r.at("Buildings").role, WindRole::smooth_wall);

  WindParams west = cfg.wind;
  west.flow_direction = {-1, 0, 0};
  for (auto& role : preview_wind_roles(v.domain, west)) r[role.name] = role;
  EXPECT_EQ(r.at("Back").role, WindRole::inlet);
  EXPECT_EQ(r.at("Front").role, WindRole::outlet);
}

TEST(WindSplit, SplitByNormalKeepsTheMeshValidAndGroupsFacesBySign) {
  BoxSpec s = city_box();
  s.single_sides = true;
  PolyMesh mesh = make_box_mesh(s);
  const PolyMesh before = mesh;
  std::size_t sides = 0;
  for (std::size_t i = 0; i < mesh.patches.size(); ++i)
    if (mesh.patches[i].name == "Sides") sides = i;
  const Vec3 dir = normalized(Vec3{1, 1, 0});
  split_patch_by_normal(mesh, sides, dir, "Sides_in", "Sides_out");

  ASSERT_EQ(mesh.patches.size(), before.patches.size() + 1);
  EXPECT_EQ(mesh.patches[sides].name, "Sides_in");
  EXPECT_EQ(mesh.patches[sides + 1].name, "Sides_out");
  EXPECT_EQ(mesh.patches[sides].type, "patch");
  const PolyMeshPatch& old = before.patches[sides];
  EXPECT_EQ(mesh.patches[sides].start, old.start);
  EXPECT_EQ(mesh.patches[sides + 1].start, old.start + mesh.patches[sides].size);
  // x-min and y-min sides face against (1,1,0): (ny + nx) * nz faces.
  EXPECT_EQ(mesh.patches[sides].size, static_cast<std::size_t>((s.ny + s.nx) * s.nz));
  EXPECT_EQ(mesh.patches[sides].size + mesh.patches[sides + 1].size, old.size);
  // Patches stay contiguous and cover the boundary in order.
  std::size_t next = mesh.internal_face_count();
  for (const auto& p : mesh.patches) {
    EXPECT_EQ(p.start, next) << p.name;
    next = p.start + p.size;
  }
  EXPECT_EQ(next, mesh.face_count());
  // Faces outside the patch are untouched; inside, the same faces reordered.
  EXPECT_EQ(mesh.neighbour, before.neighbour);
  for (std::size_t f = 0; f < old.start; ++f) EXPECT_EQ(mesh.owner[f], before.owner[f]);
  std::multiset<std::vector<std::uint32_t>> a, b;
  for (std::size_t f = old.start; f < old.start + old.size; ++f) {
    a.insert({mesh.face_points.begin() + mesh.face_offsets[f],
              mesh.face_points.begin() + mesh.face_offsets[f + 1]});
    b.insert({before.face_points.begin() + before.face_offsets[f],
              before.face_points.begin() + before.face_offsets[f + 1]});
  }
  EXPECT_EQ(a, b);
  EXPECT_LT(max_cell_area_imbalance(mesh), 1e-9);
  // Every face of the first half points against the direction, none of the second.
  const auto infos = wind_patch_infos(mesh);
  EXPECT_LT(dot(infos[sides].mean_normal, dir), -0.5);
  EXPECT_GT(dot(infos[sides + 1].mean_normal, dir), 0.5);
}

TEST(WindSplit, PrepareSplitsSidesIntoInletAndOutlet) {
  BoxSpec s = city_box();
  s.single_sides = true;
  PolyMesh mesh = make_box_mesh(s);
  const auto notes = prepare_wind_mesh(mesh, WindParams{});  // flow +x
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("split patch Sides"), std::string::npos) << notes[0];
  const auto r = roles_by_name(mesh, WindParams{});
  ASSERT_TRUE(r.count("Sides_inlet") && r.count("Sides_outlet"));
  EXPECT_EQ(r.at("Sides_inlet").role, WindRole::inlet);
  EXPECT_EQ(r.at("Sides_outlet").role, WindRole::outlet);
  for (const auto& p : mesh.patches)
    if (p.name == "Sides_inlet") {
      EXPECT_EQ(p.size, static_cast<std::size_t>(s.ny * s.nz));
    }
}

TEST(WindNonOrthogonality, ShearedBoxHasTheShearAngle) {
  BoxSpec s;
  s.nx = 4;
  s.ny = 3;
  s.nz = 3;
  s.size = {4, 3, 3};
  EXPECT_NEAR(max_non_orthogonality_deg(make_box_mesh(s)), 0.0, 1e-6);
  // x' = x + z tan 30°: faces between x-neighbours tilt by 30°, the line
  // between their cell centres stays along x.
  const double t = std::tan(30.0 * M_PI / 180.0);
  s.map = [t](const Vec3& p) { return Vec3{p.x + t * p.z, p.y, p.z}; };
  EXPECT_NEAR(max_non_orthogonality_deg(make_box_mesh(s)), 30.0, 1e-6);
}

TEST(WindNonOrthogonality, CorrectorsGrowWithTheAngle) {
  EXPECT_EQ(non_orthogonal_correctors(0), 0);
  EXPECT_EQ(non_orthogonal_correctors(40), 0);
  EXPECT_EQ(non_orthogonal_correctors(55), 1);
  EXPECT_EQ(non_orthogonal_correctors(65), 2);
  EXPECT_EQ(non_orthogonal_correctors(80), 3);
}

class WindFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("wind_case_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  windtest::FoamDict read(const char* rel) { return read_foam_dict((dir_ / rel).string()); }
  fs::path dir_;
};

TEST_F(WindFiles, FieldsCarryTheAtmosphericInletAndWallFunctions) {
  PolyMesh mesh = make_box_mesh(city_box());
  mesh.origin = {0, 0, 12.5};
  WindParams w;
  w.reference_speed = 7.5;
  w.reference_height = 15;
  w.roughness_length = 0.2;
  w.patches["Water*"].roughness_length = 0.001;
  w.patches["Terrain"].roughness_length = 0.3;
  w.processors = 6;
  write_wind_case(dir_, wind_case_inputs(mesh, w));
  // 200 m x 100 m: 3 x 2 subdomains of 67 m x 50 m.
  EXPECT_EQ(read("system/decomposeParDict").at("coeffs/n"), "(3 2 1)");

  const auto U = read("0/U");
  EXPECT_EQ(U.at("FoamFile/class"), "volVectorField");
  EXPECT_EQ(U.at("internalField"), "uniform (7.5 0 0)");
  EXPECT_EQ(U.at("boundaryField/Front/type"), "atmBoundaryLayerInletVelocity");
  EXPECT_EQ(U.at("boundaryField/Front/Uref"), "7.5");
  EXPECT_EQ(U.at("boundaryField/Front/Zref"), "15");
  EXPECT_EQ(U.at("boundaryField/Front/z0"), "uniform 0.2");
  EXPECT_EQ(U.at("boundaryField/Front/flowDir"), "(1 0 0)");
  EXPECT_EQ(U.at("boundaryField/Front/zDir"), "(0 0 1)");
  EXPECT_EQ(U.at("boundaryField/Front/zGround"), "uniform 12.5");  // lowest point, user coordinates
  EXPECT_EQ(U.at("boundaryField/Back/type"), "inletOutlet");
  EXPECT_EQ(U.at("boundaryField/Side_1/type"), "slip");
  EXPECT_EQ(U.at("boundaryField/Top/type"), "slip");
  EXPECT_EQ(U.at("boundaryField/Terrain/type"), "noSlip");
  EXPECT_EQ(U.at("boundaryField/Buildings/type"), "noSlip");

  const auto p = read("0/p");
  EXPECT_EQ(p.at("boundaryField/Back/type"), "fixedValue");
  EXPECT_EQ(p.at("boundaryField/Back/value"), "uniform 0");
  EXPECT_EQ(p.at("boundaryField/Front/type"), "zeroGradient");

  const auto k = read("0/k");
  const auto eps = read("0/epsilon");
  EXPECT_EQ(k.at("boundaryField/Front/type"), "atmBoundaryLayerInletK");
  EXPECT_EQ(eps.at("boundaryField/Front/type"), "atmBoundaryLayerInletEpsilon");
  EXPECT_EQ(k.at("boundaryField/Terrain/type"), "kqRWallFunction");
  EXPECT_EQ(eps.at("boundaryField/Buildings/type"), "epsilonWallFunction");
  // Initial k, epsilon: the inlet profile at the reference height.
  const double ustar = 0.41 * 7.5 / std::log((15 + 0.2) / 0.2);
  EXPECT_NEAR(std::stod(k.at("internalField").substr(8)), ustar * ustar / 0.3, 1e-8);
  EXPECT_NEAR(std::stod(eps.at("internalField").substr(8)), ustar * ustar * ustar / (0.41 * 15.2),
              1e-8);

  const auto nut = read("0/nut");
  EXPECT_EQ(nut.at("boundaryField/Terrain/type"), "nutkAtmRoughWallFunction");
  EXPECT_EQ(nut.at("boundaryField/Terrain/z0"), "uniform 0.3");
  EXPECT_EQ(nut.at("boundaryField/Buildings/type"), "nutkWallFunction");
  EXPECT_EQ(nut.at("boundaryField/Front/type"), "calculated");

  // Every mesh patch has a condition in every field, and nothing else is named.
  std::vector<std::string> names;
  for (const auto& patch : mesh.patches) names.push_back(patch.name);
  std::sort(names.begin(), names.end());
  for (const char* f : {"0/U", "0/p", "0/k", "0/epsilon", "0/nut"}) {
    auto children = windtest::foam_children(read(f), "boundaryField/");
    std::sort(children.begin(), children.end());
    EXPECT_EQ(children, names) << f;
  }
}

TEST_F(WindFiles, SystemFilesFollowTheSettingsAndTheMesh) {
  BoxSpec s = city_box();
  // x' = x + y tan 50°: 50° non-orthogonal, sides stay vertical.
  const double t = std::tan(50.0 * M_PI / 180.0);
  s.map = [t](const Vec3& p) { return Vec3{p.x + t * p.y, p.y, p.z}; };
  const PolyMesh mesh = make_box_mesh(s);
  WindParams w;
  w.iterations = 321;
  w.processors = 6;
  w.kinematic_viscosity = 1.6e-5;
  WindCaseInputs in = wind_case_inputs(mesh, w);
  EXPECT_NEAR(in.max_non_orthogonality_deg, 50.0, 1e-6);
  in.write_interval = 100;
  write_wind_case(dir_, in);

  const auto control = read("system/controlDict");
  EXPECT_EQ(control.at("application"), "simpleFoam");
  EXPECT_EQ(control.at("endTime"), "321");
  EXPECT_EQ(control.at("writeInterval"), "100");
  const auto solution = read("system/fvSolution");
  EXPECT_EQ(solution.at("SIMPLE/nNonOrthogonalCorrectors"), "1");
  EXPECT_EQ(solution.at("solvers/p/solver"), "GAMG");
  EXPECT_EQ(solution.at("solvers/(U|k|epsilon)/solver"), "smoothSolver");
  EXPECT_EQ(solution.at("SIMPLE/residualControl/p"), "1e-04");
  EXPECT_EQ(solution.at("relaxationFactors/fields/p"), "0.3");
  EXPECT_EQ(solution.at("relaxationFactors/equations/U"), "0.7");
  const auto schemes = read("system/fvSchemes");
  EXPECT_EQ(schemes.at("divSchemes/div(phi,U)"), "bounded Gauss linearUpwind grad(U)");
  EXPECT_EQ(schemes.at("laplacianSchemes/default"), "Gauss linear limited corrected 0.5");
  EXPECT_EQ(schemes.at("gradSchemes/grad(U)"), "cellLimited Gauss linear 1");
  const auto decompose = read("system/decomposeParDict");
  EXPECT_EQ(decompose.at("numberOfSubdomains"), "6");
  EXPECT_EQ(decompose.at("method"), "hierarchical");
  const auto transport = read("constant/transportProperties");
  EXPECT_EQ(transport.at("nu"), "1.6e-05");
  const auto turbulence = read("constant/turbulenceProperties");
  EXPECT_EQ(turbulence.at("simulationType"), "RAS");
  EXPECT_EQ(turbulence.at("RAS/RASModel"), "kEpsilon");
}

TEST_F(WindFiles, WritesExactlyTheListedFilesAndOverwritesThem) {
  const PolyMesh mesh = make_box_mesh(city_box());
  WindParams w;
  w.iterations = 10;
  write_wind_case(dir_, wind_case_inputs(mesh, w));
  w.iterations = 20;  // a second write replaces the first
  write_wind_case(dir_, wind_case_inputs(mesh, w));
  std::set<std::string> expected, found;
  for (const auto& f : wind_case_file_names()) expected.insert(f.generic_string());
  for (const auto& e : fs::recursive_directory_iterator(dir_))
    if (e.is_regular_file()) found.insert(fs::relative(e.path(), dir_).generic_string());
  EXPECT_EQ(found, expected);  // no temporaries left behind
  EXPECT_EQ(read("system/controlDict").at("endTime"), "20");
}

TEST_F(WindFiles, UnwritableFolderNamesTheFile) {
  const PolyMesh mesh = make_box_mesh(city_box());
  fs::create_directories(dir_);
  std::ofstream(dir_ / "0") << "a file where the 0 folder should be";
  try {
    write_wind_case(dir_, wind_case_inputs(mesh, WindParams{}));
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(dir_.string()), std::string::npos) << e.what();
  }
}

TEST_F(WindFiles, BadSettingsWriteNothing) {
  const PolyMesh mesh = make_box_mesh(city_box());
  WindParams w;
  w.reference_speed = -2;
  try {
    write_wind_case(dir_, wind_case_inputs(mesh, w));
    FAIL() << "expected CaseError";
  } catch (const CaseError& e) {
    EXPECT_EQ(e.json_path(), "/wind/reference_speed");
  }
  EXPECT_FALSE(fs::exists(dir_));
  WindParams up;
  up.flow_direction = {0, 0, 1};
  EXPECT_THROW(write_wind_case(dir_, wind_case_inputs(mesh, up)), CaseError);
  EXPECT_FALSE(fs::exists(dir_));
}

}  // namespace
}  // namespace urbanvoro
