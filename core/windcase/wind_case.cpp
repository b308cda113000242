#include "core/windcase/wind_case.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "core/util/errors.h"

namespace urbanvoro {

namespace {

constexpr double kPi = 3.14159265358979323846;
// k-epsilon and log-law constants of the atmospheric boundary layer, the
// defaults of OpenFOAM v1912's atmBoundaryLayer (Richards & Hoxey 1993).
constexpr double kKappa = 0.41;
constexpr double kCmu = 0.09;
// A side patch more than 60° into (out of) the flow is an inlet (outlet) too.
constexpr double kSideInletCos = 0.5;
// A patch is a side when its mean normal is within 45° of horizontal.
constexpr double kSideMaxNz = 0.70710678118654752;
// Below this |sum of area vectors| / area a patch faces all ways (a round
// domain's Sides): it has no single inflow direction and must be split.
constexpr double kMinAlignment = 0.1;

bool starts_with(const std::string& s, const char* prefix) {
  return s.rfind(prefix, 0) == 0;
}

bool is_constraint_type(const std::string& t) {
  return t == "symmetry" || t == "symmetryPlane" || t == "empty" || t == "wedge" || t == "cyclic" ||
         t == "cyclicAMI" || t == "processor";
}

bool is_wall_role(WindRole r) {
  return r == WindRole::rough_wall || r == WindRole::smooth_wall;
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string fmt(const Vec3& v) {
  return "(" + fmt(v.x) + " " + fmt(v.y) + " " + fmt(v.z) + ")";
}

// OpenFOAM's face centre and area vector (primitiveMeshFaceCentresAndAreas):
// a triangle fan around the point average, each triangle weighted by its area.
void face_centre_and_area(const PolyMesh& mesh, std::size_t f, Vec3& centre, Vec3& area) {
  const std::uint32_t b = mesh.face_offsets[f], e = mesh.face_offsets[f + 1];
  const std::size_t n = e - b;
  const auto P = [&](std::size_t i) { return mesh.points[mesh.face_points[b + i]]; };
  if (n == 3) {
    centre = (P(0) + P(1) + P(2)) / 3.0;
    area = 0.5 * cross(P(1) - P(0), P(2) - P(0));
    return;
  }
  Vec3 avg{};
  for (std::size_t i = 0; i < n; ++i) avg += P(i);
  avg = avg / static_cast<double>(n);
  Vec3 sum_n{}, sum_ac{};
  double sum_a = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p = P(i), q = P((i + 1) % n);
    const Vec3 c = p + q + avg;
    const Vec3 tn = cross(q - p, avg - p);
    const double a = length(tn);
    sum_n += tn;
    sum_a += a;
    sum_ac += a * c;
  }
  centre = sum_a > 1e-300 ? sum_ac / (3.0 * sum_a) : avg;
  area = 0.5 * sum_n;
}

// Writes through a temporary and a rename, so a reader never sees half a file.
void write_file(const std::filesystem::path& path, const std::string& text) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  if (ec)
    throw std::runtime_error(path.parent_path().string() + ": cannot create folder (" +
                             ec.message() + ")");
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(tmp.string() + ": cannot open for writing");
    out << text;
    out.flush();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error(tmp.string() + ": write failed (disk full?)");
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": cannot replace (" + ec.message() + ")");
  }
}

std::string header(const char* cls, const char* location, const char* object) {
  std::ostringstream s;
  s << "/*--------------------------------*- C++ -*----------------------------------*\\\n"
       "  Written by UrbanVoro for OpenFOAM v1912 (simpleFoam wind case).\n"
       "\\*---------------------------------------------------------------------------*/\n"
       "FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       "
    << cls << ";\n    location    \"" << location << "\";\n    object      " << object
    << ";\n}\n// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n\n";
  return s.str();
}

const char* kFooter =
    "\n// ************************************************************************* //\n";

struct AblState {
  Vec3 flow;        // unit, horizontal
  double ustar;     // friction velocity of the inlet profile
  double k;         // k at the reference height (uniform initial value)
  double epsilon;   // epsilon at the reference height
  double z0_inlet;  // roughness of the profile
};

AblState abl_state(const WindParams& w, double z0) {
  AblState s;
  s.flow = w.flow_unit();
  s.z0_inlet = z0;
  // Richards & Hoxey: u* = kappa Uref / ln((Zref + z0) / z0), k = u*^2 / sqrt(Cmu),
  // epsilon = u*^3 / (kappa (z + z0)), as atmBoundaryLayer evaluates them.
  s.ustar = kKappa * w.reference_speed / std::log((w.reference_height + z0) / z0);
  s.k = s.ustar * s.ustar / std::sqrt(kCmu);
  s.epsilon = s.ustar * s.ustar * s.ustar / (kKappa * (w.reference_height + z0));
  return s;
}

std::string abl_entries(const WindCaseInputs& in, double z0) {
  const WindParams& w = in.wind;
  std::ostringstream s;
  s << "        flowDir         " << fmt(w.flow_unit()) << ";\n"
    << "        zDir            (0 0 1);\n"
    << "        Uref            " << fmt(w.reference_speed) << ";\n"
    << "        Zref            " << fmt(w.reference_height) << ";\n"
    << "        z0              uniform " << fmt(z0) << ";\n"
    << "        zGround         uniform " << fmt(in.ground_height) << ";\n"
    << "        kappa           " << fmt(kKappa) << ";\n"
    << "        Cmu             " << fmt(kCmu) << ";\n";
  return s.str();
}

enum class Field { U, p, k, epsilon, nut };

// Every non-basic condition also carries a `value`: utilities that do not
// load the turbulence libraries (foamToVTK, polyDualMesh, mapFields) read it
// as a generic patch field, which needs one; the solver recomputes it.
std::string patch_entry(Field field, const WindPatchRole& r, const WindCaseInputs& in,
                        const AblState& abl) {
  std::ostringstream s;
  s << "    " << r.name << "\n    {\n";
  const auto type = [&](const char* t) { s << "        type            " << t << ";\n"; };
  const auto value = [&](const std::string& v) {
    s << "        value           uniform " << v << ";\n";
  };
  switch (r.role) {
    case WindRole::slip:
      type("slip");
      break;
    case WindRole::symmetry:
      type(r.type == "symmetryPlane" ? "symmetryPlane" : "symmetry");
      break;
    case WindRole::inlet:
      switch (field) {
        case Field::U:
          type("atmBoundaryLayerInletVelocity");
          s << abl_entries(in, in.wind.roughness_for(r.name));
          value(fmt(abl.flow * in.wind.reference_speed));
          break;
        case Field::k:
          type("atmBoundaryLayerInletK");
          s << abl_entries(in, in.wind.roughness_for(r.name));
          value(fmt(abl.k));
          break;
        case Field::epsilon:
          type("atmBoundaryLayerInletEpsilon");
          s << abl_entries(in, in.wind.roughness_for(r.name));
          value(fmt(abl.epsilon));
          break;
        case Field::p:
          type("zeroGradient");
          break;
        case Field::nut:
          type("calculated");
          value("0");
          break;
      }
      break;
    case WindRole::outlet:
      switch (field) {
        case Field::U:
          type("inletOutlet");
          s << "        inletValue      uniform (0 0 0);\n";
          value(fmt(abl.flow * in.wind.reference_speed));
          break;
        case Field::k:
          type("inletOutlet");
          s << "        inletValue      uniform " << fmt(abl.k) << ";\n";
          value(fmt(abl.k));
          break;
        case Field::epsilon:
          type("inletOutlet");
          s << "        inletValue      uniform " << fmt(abl.epsilon) << ";\n";
          value(fmt(abl.epsilon));
          break;
        case Field::p:
          type("fixedValue");
          value("0");
          break;
        case Field::nut:
          type("calculated");
          value("0");
          break;
      }
      break;
    case WindRole::rough_wall:
    case WindRole::smooth_wall:
      switch (field) {
        case Field::U:
          type("noSlip");
          break;
        case Field::k:
          type("kqRWallFunction");
          value(fmt(abl.k));
          break;
        case Field::epsilon:
          type("epsilonWallFunction");
          value(fmt(abl.epsilon));
          break;
        case Field::p:
          type("zeroGradient");
          break;
        case Field::nut:
          if (r.role == WindRole::rough_wall) {
            // Log law over a rough surface of aerodynamic roughness z0, the
            // same law as the inlet profile (Hargreaves & Wright 2007).
            type("nutkAtmRoughWallFunction");
            s << "        z0              uniform " << fmt(r.roughness_length) << ";\n";
          } else {
            type("nutkWallFunction");
          }
          value("0");
          break;
      }
      break;
    case WindRole::automatic:
      throw std::logic_error("write_wind_case: unresolved role for patch " + r.name);
  }
  s << "    }\n\n";
  return s.str();
}

std::string field_file(Field field, const std::vector<WindPatchRole>& roles,
                       const WindCaseInputs& in, const AblState& abl) {
  const char* name = "";
  const char* cls = "volScalarField";
  const char* dims = "";
  std::string internal;
  switch (field) {
    case Field::U:
      name = "U";
      cls = "volVectorField";
      dims = "[0 1 -1 0 0 0 0]";
      // Start from the reference wind everywhere: fewer iterations than from rest.
      internal = fmt(abl.flow * in.wind.reference_speed);
      break;
    case Field::p:
      name = "p";
      dims = "[0 2 -2 0 0 0 0]";
      internal = "0";
      break;
    case Field::k:
      name = "k";
      dims = "[0 2 -2 0 0 0 0]";
      internal = fmt(abl.k);
      break;
    case Field::epsilon:
      name = "epsilon";
      dims = "[0 2 -3 0 0 0 0]";
      internal = fmt(abl.epsilon);
      break;
    case Field::nut:
      name = "nut";
      dims = "[0 2 -1 0 0 0 0]";
      internal = "0";
      break;
  }
  std::ostringstream s;
  s << header(cls, "0", name) << "dimensions      " << dims << ";\n\n"
    << "internalField   uniform " << internal << ";\n\n"
    << "boundaryField\n{\n"
    << "    // processor, cyclic, empty, ... patches by their type\n"
    << "    #includeEtc \"caseDicts/setConstraintTypes\"\n\n";
  for (const auto& r : roles) s << patch_entry(field, r, in, abl);
  s << "}\n" << kFooter;
  return s.str();
}

std::string transport_properties(const WindCaseInputs& in) {
  return header("dictionary", "constant", "transportProperties") +
         "transportModel  Newtonian;\n\nnu              " + fmt(in.wind.kinematic_viscosity) +
         ";\n" + kFooter;
}

std::string turbulence_properties() {
  std::ostringstream s;
  s << header("dictionary", "constant", "turbulenceProperties")
    << "simulationType  RAS;\n\nRAS\n{\n    RASModel        kEpsilon;\n    turbulence      on;\n"
       "    printCoeffs     on;\n\n"
       "    // sigmaEps = kappa^2 / ((C2 - C1) sqrt(Cmu)) keeps the inlet profile in\n"
       "    // equilibrium with the model (Hargreaves & Wright 2007).\n"
       "    kEpsilonCoeffs\n    {\n        Cmu             "
    << fmt(kCmu) << ";\n        C1              1.44;\n        C2              1.92;\n"
    << "        C3              0;\n        sigmak          1.0;\n        sigmaEps        "
    << fmt(kKappa * kKappa / ((1.92 - 1.44) * std::sqrt(kCmu))) << ";\n    }\n}\n"
    << kFooter;
  return s.str();
}

std::string control_dict(const WindCaseInputs& in) {
  const int iterations = in.wind.iterations;
  const int interval = in.write_interval > 0 ? in.write_interval : iterations;
  std::ostringstream s;
  s << header("dictionary", "system", "controlDict") << "application     simpleFoam;\n\n"
    << "startFrom       latestTime;\nstartTime       0;\nstopAt          endTime;\n"
    << "endTime         " << iterations << ";\ndeltaT          1;\n\n"
    << "writeControl    timeStep;\nwriteInterval   " << interval << ";\npurgeWrite      0;\n"
    << "writeFormat     ascii;\nwritePrecision  8;\nwriteCompression off;\n"
    << "timeFormat      general;\ntimePrecision   6;\nrunTimeModifiable true;\n"
    << kFooter;
  return s.str();
}

std::string fv_schemes(const WindCaseInputs& in) {
  // Explicit non-orthogonal correction limited to a fraction of the
  // orthogonal part: a strongly non-orthogonal polyhedral face cannot swamp
  // the matrix diagonal (stability over accuracy beyond 70°).
  const char* limit = in.max_non_orthogonality_deg > 70.0 ? "0.33" : "0.5";
  std::ostringstream s;
  s << header("dictionary", "system", "fvSchemes")
    << "ddtSchemes\n{\n    default         steadyState;\n}\n\n"
    << "gradSchemes\n{\n    default         Gauss linear;\n"
    << "    // Cell-limited gradients: no new extrema from a polyhedron's many neighbours.\n"
    << "    grad(U)         cellLimited Gauss linear 1;\n"
    << "    grad(k)         cellLimited Gauss linear 1;\n"
    << "    grad(epsilon)   cellLimited Gauss linear 1;\n}\n\n"
    << "divSchemes\n{\n    default         none;\n"
    << "    div(phi,U)      bounded Gauss linearUpwind grad(U);\n"
    << "    div(phi,k)      bounded Gauss upwind;\n"
    << "    div(phi,epsilon) bounded Gauss upwind;\n"
    << "    div((nuEff*dev2(T(grad(U))))) Gauss linear;\n}\n\n"
    << "laplacianSchemes\n{\n    default         Gauss linear limited corrected " << limit
    << ";\n}\n\n"
    << "interpolationSchemes\n{\n    default         linear;\n}\n\n"
    << "snGradSchemes\n{\n    default         limited corrected " << limit << ";\n}\n\n"
    << "wallDist\n{\n    method          meshWave;\n}\n"
    << kFooter;
  return s.str();
}

std::string fv_solution(const WindCaseInputs& in) {
  std::ostringstream s;
  s << header("dictionary", "system", "fvSolution") << "solvers\n{\n"
    << "    p\n    {\n        solver          GAMG;\n        smoother        GaussSeidel;\n"
    << "        tolerance       1e-07;\n        relTol          0.1;\n    }\n\n"
    << "    \"(U|k|epsilon)\"\n    {\n        solver          smoothSolver;\n"
    << "        smoother        symGaussSeidel;\n        tolerance       1e-08;\n"
    << "        relTol          0.1;\n        nSweeps         1;\n    }\n}\n\n"
    << "SIMPLE\n{\n    // measured max non-orthogonality " << fmt(in.max_non_orthogonality_deg)
    << " degrees\n    nNonOrthogonalCorrectors "
    << non_orthogonal_correctors(in.max_non_orthogonality_deg) << ";\n    consistent      no;\n\n"
    << "    residualControl\n    {\n        p               1e-04;\n        U               "
       "1e-05;\n"
    << "        \"(k|epsilon)\"   1e-05;\n    }\n}\n\n"
    << "relaxationFactors\n{\n    fields\n    {\n        p               0.3;\n    }\n"
    << "    equations\n    {\n        U               0.7;\n        \"(k|epsilon)\"   0.7;\n"
    << "    }\n}\n\ncache\n{\n    grad(U);\n}\n"
    << kFooter;
  return s.str();
}

// Horizontal subdomain counts a x b = N whose cells are closest to square
// for the domain's horizontal extent (urban domains are flat: no split in z).
std::pair<int, int> horizontal_split(int n, const Vec3& extent) {
  const double ex = extent.x > 0 ? extent.x : 1.0, ey = extent.y > 0 ? extent.y : 1.0;
  std::pair<int, int> best{n, 1};
  double best_cost = std::numeric_limits<double>::infinity();
  for (int b = 1; b <= n; ++b) {
    if (n % b) continue;
    const int a = n / b;
    const double cost = std::abs(std::log((ex / a) / (ey / b)));
    if (cost < best_cost - 1e-12) {
      best_cost = cost;
      best = {a, b};
    }
  }
  return best;
}

std::string decompose_par_dict(const WindCaseInputs& in) {
  const auto [a, b] = horizontal_split(in.wind.processors, in.domain_extent);
  std::ostringstream s;
  s << header("dictionary", "system", "decomposeParDict") << "// decomposePar, then mpirun -np "
    << in.wind.processors << " simpleFoam -parallel\n"
    << "numberOfSubdomains " << in.wind.processors << ";\n\n"
    << "// hierarchical, not scotch: Debian 12's openfoam (v1912) ships only a\n"
    << "// dummy libscotchDecomp, so decomposePar fails with scotch there. Where\n"
    << "// OpenFOAM is built with scotch, `method scotch;` balances better.\n"
    << "method          hierarchical;\n\ncoeffs\n{\n    n               (" << a << " " << b
    << " 1);\n    order           xyz;\n}\n"
    << kFooter;
  return s.str();
}

void check_inputs(const WindCaseInputs& in) {
  const WindParams& w = in.wind;
  const Vec3& d = w.flow_direction;
  if (!is_finite(d) || (d.x == 0 && d.y == 0) || d.z != 0)
    throw CaseError(
        "/wind/flow_direction",
        "flow_direction must be a horizontal, non-zero vector [x, y, 0], got " + fmt(d));
  const auto positive = [](double v, const char* key, const char* what) {
    if (!(std::isfinite(v) && v > 0))
      throw CaseError(
          std::string("/wind/") + key,
          std::string(key) + " must be a positive number (" + what + "), got " + fmt(v));
  };
  positive(w.reference_speed, "reference_speed", "m/s");
  positive(w.reference_height, "reference_height", "m above the terrain");
  positive(w.roughness_length, "roughness_length", "z0 in m");
  positive(w.kinematic_viscosity, "kinematic_viscosity", "m^2/s");
  if (w.iterations < 1)
    throw CaseError("/wind/iterations",
                    "iterations must be at least 1, got " + std::to_string(w.iterations));
  if (w.processors < 1)
    throw CaseError("/wind/processors",
                    "processors must be at least 1, got " + std::to_string(w.processors));
  if (in.write_interval < 0)
    throw std::invalid_argument("write_wind_case: write_interval must be >= 0");
  if (!std::isfinite(in.ground_height) || !std::isfinite(in.max_non_orthogonality_deg))
    throw std::invalid_argument(
        "write_wind_case: ground height and non-orthogonality must be finite");
  if (in.patches.empty())
    throw CaseError("/wind",
                    "the mesh has no boundary patches; there is nothing to set conditions on");
}

// The role by the patch's City4CFD name alone, or automatic.
WindRole role_by_name(const std::string& name, std::string& reason) {
  for (const char* rough : {"Terrain", "Water", "Vegetation"})
    if (starts_with(name, rough)) {
      reason = std::string("name ") + rough + "*";
      return WindRole::rough_wall;
    }
  if (starts_with(name, "Building")) {
    reason = "name Buildings*";
    return WindRole::smooth_wall;
  }
  if (name == "Top") {
    reason = "name Top";
    return WindRole::slip;
  }
  return WindRole::automatic;
}

std::string patch_path(const std::string& name) {
  return "/wind/patches/" + name;
}

}  // namespace

const char* wind_role_name(WindRole role) {
  switch (role) {
    case WindRole::automatic:
      return "auto";
    case WindRole::inlet:
      return "inlet";
    case WindRole::outlet:
      return "outlet";
    case WindRole::slip:
      return "slip";
    case WindRole::symmetry:
      return "symmetry";
    case WindRole::rough_wall:
      return "rough_wall";
    case WindRole::smooth_wall:
      return "smooth_wall";
  }
  return "?";
}

std::vector<WindPatchInfo> wind_patch_infos(const PolyMesh& mesh) {
  std::vector<WindPatchInfo> infos;
  infos.reserve(mesh.patches.size());
  for (const auto& p : mesh.patches) {
    WindPatchInfo info;
    info.name = p.name;
    info.type = p.type;
    info.face_count = p.size;
    Vec3 sum{};
    for (std::size_t f = p.start; f < p.start + p.size; ++f) {
      Vec3 c, a;
      face_centre_and_area(mesh, f, c, a);
      sum += a;
      info.area += length(a);
    }
    info.mean_normal = normalized(sum);
    info.alignment = info.area > 0 ? length(sum) / info.area : 0.0;
    infos.push_back(std::move(info));
  }
  return infos;
}

namespace {

// Roles without checking them against the patch types (prepare_wind_mesh
// sets the types from these).
std::vector<WindPatchRole> assign_roles_unchecked(const std::vector<WindPatchInfo>& patches,
                                                  const WindParams& wind) {
  const Vec3 flow = wind.flow_unit();
  std::vector<WindPatchRole> roles(patches.size());
  std::vector<std::size_t> sides;
  for (std::size_t i = 0; i < patches.size(); ++i) {
    const WindPatchInfo& p = patches[i];
    WindPatchRole& r = roles[i];
    r.name = p.name;
    r.type = p.type;
    r.role = wind.params_for(p.name).role;
    if (r.role != WindRole::automatic) {
      r.reason = "case file";
    } else if ((r.role = role_by_name(p.name, r.reason)) != WindRole::automatic) {
    } else if (p.type == "wall") {
      r.role = WindRole::smooth_wall;
      r.reason = "wall patch";
    } else if (p.type == "symmetry" || p.type == "symmetryPlane") {
      r.role = WindRole::symmetry;
      r.reason = "symmetry patch";
    } else if (p.face_count == 0) {
      r.role = WindRole::slip;
      r.reason = "no faces";
    } else if (std::abs(p.mean_normal.z) <= kSideMaxNz) {
      if (p.alignment < kMinAlignment)
        throw CaseError(patch_path(p.name),
                        "side patch '" + p.name +
                            "' faces all directions (a round domain's sides?), so it is neither "
                            "inlet nor outlet: split it by the flow direction first "
                            "(prepare_wind_mesh / split_patch_by_normal), or give it a role");
      sides.push_back(i);
    } else if (p.mean_normal.z > 0) {
      r.role = WindRole::slip;
      r.reason = "faces up (top)";
    } else {
      r.role = WindRole::rough_wall;
      r.reason = "faces down (ground)";
    }
  }

  // Side patches by the flow: d = n · flow, -1 facing straight into the wind.
  if (!sides.empty()) {
    const auto d = [&](std::size_t i) { return dot(patches[i].mean_normal, flow); };
    const std::size_t most_against =
        *std::min_element(sides.begin(), sides.end(), [&](auto a, auto b) { return d(a) < d(b); });
    const std::size_t most_along =
        *std::max_element(sides.begin(), sides.end(), [&](auto a, auto b) { return d(a) < d(b); });
    for (std::size_t i : sides) {
      WindPatchRole& r = roles[i];
      const double di = d(i);
      if ((i == most_against && di < 0) || di < -kSideInletCos) {
        r.role = WindRole::inlet;
        r.reason = "normal opposes the flow";
      } else if ((i == most_along && di > 0) || di > kSideInletCos) {
        r.role = WindRole::outlet;
        r.reason = "normal along the flow";
      } else {
        r.role = WindRole::slip;
        r.reason = "side parallel to the flow";
      }
    }
  }

  bool inlet = false, outlet = false;
  for (auto& r : roles) {
    inlet |= r.role == WindRole::inlet;
    outlet |= r.role == WindRole::outlet;
    if (r.role == WindRole::rough_wall) r.roughness_length = wind.roughness_for(r.name);
  }
  const std::string dir = fmt(flow);
  if (!inlet)
    throw CaseError("/wind/patches",
                    "no inlet: no side patch faces the flow direction " + dir +
                        "; give one the role \"inlet\" in \"wind\": {\"patches\": {...}}");
  if (!outlet)
    throw CaseError("/wind/patches",
                    "no outlet: no side patch faces along the flow direction " + dir +
                        "; give one the role \"outlet\" in \"wind\": {\"patches\": {...}}");
  return roles;
}

// The patch type a role needs, given the current one.
std::string type_for_role(WindRole role, const std::string& type) {
  if (is_wall_role(role)) return "wall";
  if (role == WindRole::symmetry) return type == "symmetryPlane" ? type : "symmetry";
  if (is_constraint_type(type)) return "patch";
  return type;
}

}  // namespace

std::vector<WindPatchRole> assign_wind_roles(const std::vector<WindPatchInfo>& patches,
                                             const WindParams& wind) {
  auto roles = assign_roles_unchecked(patches, wind);
  for (const auto& r : roles) {
    if (type_for_role(r.role, r.type) == r.type) continue;
    if (is_wall_role(r.role))
      throw CaseError(patch_path(r.name),
                      "patch '" + r.name + "' is a " + wind_role_name(r.role) +
                          " in the wind case but of type '" + r.type +
                          "' in the mesh; wall functions need type wall: set its boundary_type "
                          "to \"wall\" (prepare_wind_mesh does)");
    if (r.role == WindRole::symmetry)
      throw CaseError(patch_path(r.name),
                      "patch '" + r.name + "' has role symmetry but type '" + r.type +
                          "'; a symmetry condition needs a patch of type symmetry: set its "
                          "boundary_type to \"symmetry\", or use role slip");
    throw CaseError(patch_path(r.name), "patch '" + r.name + "' has role " +
                                            wind_role_name(r.role) + " but constraint type '" +
                                            r.type + "'; set its boundary_type to \"patch\"");
  }
  return roles;
}

std::vector<WindPatchRole> preview_wind_roles(const Domain& domain, const WindParams& wind) {
  const TriangleSoup& s = domain.surface;
  const Vec3 flow = wind.flow_unit();
  // Per patch, and for Sides per half: summed area vectors and areas.
  const std::size_t np = s.patch_names.size();
  std::vector<Vec3> sum(2 * np);
  std::vector<double> area(2 * np, 0.0);
  std::vector<std::size_t> count(2 * np, 0);
  std::vector<bool> split(np, false);
  for (std::size_t i = 0; i < np; ++i)
    split[i] = s.patch_names[i] == "Sides" &&
               wind.params_for(s.patch_names[i]).role == WindRole::automatic;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& tri = s.triangles[t];
    const Vec3 a =
        0.5 * cross(s.points[tri[1]] - s.points[tri[0]], s.points[tri[2]] - s.points[tri[0]]);
    const std::size_t p = s.triangle_patch[t];
    const std::size_t slot = 2 * p + (split[p] && dot(a, flow) >= 0 ? 1 : 0);
    sum[slot] += a;
    area[slot] += length(a);
    ++count[slot];
  }
  std::vector<WindPatchInfo> infos;
  for (std::size_t p = 0; p < np; ++p)
    for (int half = 0; half < (split[p] ? 2 : 1); ++half) {
      const std::size_t slot = 2 * p + half;
      WindPatchInfo info;
      info.name = split[p] ? s.patch_names[p] + (half ? "_outlet" : "_inlet") : s.patch_names[p];
      info.face_count = count[slot];
      info.area = area[slot];
      info.mean_normal = normalized(sum[slot]);
      info.alignment = area[slot] > 0 ? length(sum[slot]) / area[slot] : 0.0;
      infos.push_back(std::move(info));
    }
  return assign_roles_unchecked(infos, wind);
}

void split_patch_by_normal(PolyMesh& mesh, std::size_t patch_index, const Vec3& direction,
                           const std::string& against_name, const std::string& along_name) {
  if (patch_index >= mesh.patches.size())
    throw std::out_of_range("split_patch_by_normal: no patch " + std::to_string(patch_index));
  const PolyMeshPatch patch = mesh.patches[patch_index];
  std::vector<std::size_t> against, along;
  for (std::size_t f = patch.start; f < patch.start + patch.size; ++f) {
    Vec3 c, a;
    face_centre_and_area(mesh, f, c, a);
    (dot(a, direction) < 0 ? against : along).push_back(f);
  }
  // Rebuild the patch's slice of the face arrays in the new order; faces
  // before and after the patch keep their offsets (same total point count).
  std::vector<std::uint32_t> points;
  std::vector<std::int32_t> owners;
  std::vector<std::uint32_t> sizes;
  points.reserve(mesh.face_offsets[patch.start + patch.size] - mesh.face_offsets[patch.start]);
  owners.reserve(patch.size);
  sizes.reserve(patch.size);
  for (const auto* group : {&against, &along})
    for (std::size_t f : *group) {
      points.insert(points.end(), mesh.face_points.begin() + mesh.face_offsets[f],
                    mesh.face_points.begin() + mesh.face_offsets[f + 1]);
      owners.push_back(mesh.owner[f]);
      sizes.push_back(mesh.face_offsets[f + 1] - mesh.face_offsets[f]);
    }
  std::copy(points.begin(), points.end(),
            mesh.face_points.begin() + mesh.face_offsets[patch.start]);
  for (std::size_t i = 0; i < patch.size; ++i) {
    const std::size_t f = patch.start + i;
    mesh.owner[f] = owners[i];
    mesh.face_offsets[f + 1] = mesh.face_offsets[f] + sizes[i];
  }
  PolyMeshPatch first{against_name, patch.type, patch.start, against.size()};
  PolyMeshPatch second{along_name, patch.type, patch.start + against.size(), along.size()};
  mesh.patches[patch_index] = first;
  mesh.patches.insert(mesh.patches.begin() + static_cast<std::ptrdiff_t>(patch_index) + 1, second);
}

std::vector<std::string> prepare_wind_mesh(PolyMesh& mesh, const WindParams& wind) {
  std::vector<std::string> notes;
  const Vec3 flow = wind.flow_unit();
  // Split first: roles of the halves follow from their normals. Splitting
  // patch i only inserts a patch after it, so the infos stay valid with a shift.
  const auto infos = wind_patch_infos(mesh);
  std::size_t shift = 0;
  for (const WindPatchInfo& info : infos) {
    const std::size_t i = &info - infos.data() + shift;
    const std::string& name = info.name;
    if (wind.params_for(name).role != WindRole::automatic) continue;
    std::string reason;
    const bool side = role_by_name(name, reason) == WindRole::automatic && info.type != "wall" &&
                      !is_constraint_type(info.type) && info.face_count > 0 &&
                      std::abs(info.mean_normal.z) <= kSideMaxNz;
    if (name != "Sides" && !(side && info.alignment < kMinAlignment)) continue;
    split_patch_by_normal(mesh, i, flow, name + "_inlet", name + "_outlet");
    notes.push_back("split patch " + name + " by the flow direction into " + name + "_inlet (" +
                    std::to_string(mesh.patches[i].size) + " faces) and " + name + "_outlet (" +
                    std::to_string(mesh.patches[i + 1].size) + " faces)");
    ++shift;
  }
  const auto roles = assign_roles_unchecked(wind_patch_infos(mesh), wind);
  for (std::size_t i = 0; i < roles.size(); ++i) {
    PolyMeshPatch& p = mesh.patches[i];
    const std::string needed = type_for_role(roles[i].role, p.type);
    if (needed == p.type) continue;
    notes.push_back("patch " + p.name + ": type " + p.type + " -> " + needed + " (" +
                    wind_role_name(roles[i].role) + ", " + roles[i].reason + ")");
    p.type = needed;
  }
  return notes;
}

double max_non_orthogonality_deg(const PolyMesh& mesh) {
  const std::size_t nf = mesh.face_count();
  std::vector<Vec3> fc(nf), fa(nf);
  for (std::size_t f = 0; f < nf; ++f) face_centre_and_area(mesh, f, fc[f], fa[f]);
  // OpenFOAM's cell centres (primitiveMeshCellCentresAndVols): pyramids from
  // an estimated centre (mean of face centres) to each face, volume-weighted.
  std::vector<Vec3> est(mesh.cell_count), ctr(mesh.cell_count);
  std::vector<double> count(mesh.cell_count, 0.0), vol(mesh.cell_count, 0.0);
  const std::size_t ni = mesh.internal_face_count();
  for (std::size_t f = 0; f < nf; ++f) {
    est[mesh.owner[f]] += fc[f];
    count[mesh.owner[f]] += 1;
    if (f < ni) {
      est[mesh.neighbour[f]] += fc[f];
      count[mesh.neighbour[f]] += 1;
    }
  }
  for (std::size_t c = 0; c < mesh.cell_count; ++c)
    if (count[c] > 0) est[c] = est[c] / count[c];
  const auto add = [&](std::size_t c, std::size_t f, double sign) {
    const double v = sign * dot(fa[f], fc[f] - est[c]);
    ctr[c] += v * (0.75 * fc[f] + 0.25 * est[c]);
    vol[c] += v;
  };
  for (std::size_t f = 0; f < nf; ++f) {
    add(mesh.owner[f], f, 1.0);
    if (f < ni) add(mesh.neighbour[f], f, -1.0);
  }
  for (std::size_t c = 0; c < mesh.cell_count; ++c)
    ctr[c] = std::abs(vol[c]) > 1e-300 ? ctr[c] / vol[c] : est[c];
  double min_cos = 1.0;
  for (std::size_t f = 0; f < ni; ++f) {
    const Vec3 d = ctr[mesh.neighbour[f]] - ctr[mesh.owner[f]];
    const double denom = length(d) * length(fa[f]);
    if (denom <= 0) continue;
    min_cos = std::min(min_cos, dot(d, fa[f]) / denom);
  }
  return std::acos(std::clamp(min_cos, -1.0, 1.0)) * 180.0 / kPi;
}

int non_orthogonal_correctors(double deg) {
  if (deg <= 40.0) return 0;
  if (deg <= 60.0) return 1;
  if (deg <= 70.0) return 2;
  return 3;
}

WindCaseInputs wind_case_inputs(const PolyMesh& mesh, const WindParams& wind) {
  WindCaseInputs in;
  in.patches = wind_patch_infos(mesh);
  in.max_non_orthogonality_deg = max_non_orthogonality_deg(mesh);
  double zmin = std::numeric_limits<double>::infinity();
  for (const Vec3& p : mesh.points) zmin = std::min(zmin, p.z);
  in.ground_height = mesh.points.empty() ? 0.0 : zmin + mesh.origin.z;
  BoundingBox box;
  for (const Vec3& p : mesh.points) box.add(p);
  in.domain_extent = box.extent();
  in.wind = wind;
  return in;
}

std::vector<std::filesystem::path> wind_case_file_names() {
  return {"0/U",
          "0/p",
          "0/k",
          "0/epsilon",
          "0/nut",
          "constant/transportProperties",
          "constant/turbulenceProperties",
          "system/controlDict",
          "system/fvSchemes",
          "system/fvSolution",
          "system/decomposeParDict"};
}

void write_wind_case(const std::filesystem::path& case_dir, const WindCaseInputs& inputs) {
  check_inputs(inputs);
  const auto roles = assign_wind_roles(inputs.patches, inputs.wind);
  // The profile's roughness: the first inlet's (the upstream terrain).
  double z0 = inputs.wind.roughness_length;
  for (const auto& r : roles)
    if (r.role == WindRole::inlet) {
      z0 = inputs.wind.roughness_for(r.name);
      break;
    }
  const AblState abl = abl_state(inputs.wind, z0);

  // Everything is composed before the first byte is written, in the order
  // of wind_case_file_names().
  const std::vector<std::string> texts = {
      field_file(Field::U, roles, inputs, abl),
      field_file(Field::p, roles, inputs, abl),
      field_file(Field::k, roles, inputs, abl),
      field_file(Field::epsilon, roles, inputs, abl),
      field_file(Field::nut, roles, inputs, abl),
      transport_properties(inputs),
      turbulence_properties(),
      control_dict(inputs),
      fv_schemes(inputs),
      fv_solution(inputs),
      decompose_par_dict(inputs),
  };
  const auto names = wind_case_file_names();
  // Folders first: a folder that cannot be made stops the write before any
  // file exists, so the case is never half there.
  for (const char* sub : {"0", "constant", "system"}) {
    std::error_code ec;
    std::filesystem::create_directories(case_dir / sub, ec);
    if (ec || !std::filesystem::is_directory(case_dir / sub))
      throw std::runtime_error((case_dir / sub).string() + ": cannot create folder" +
                               (ec ? " (" + ec.message() + ")" : " (a file of that name exists)"));
  }
  for (std::size_t i = 0; i < names.size(); ++i) write_file(case_dir / names[i], texts[i]);
}

}  // namespace urbanvoro
