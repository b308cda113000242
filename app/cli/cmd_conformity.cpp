// `urbanvoro conformity CASE_DIR SURFACE`: how well any OpenFOAM polyMesh
// (UrbanVoro's or snappyHexMesh's) fits the input surface (issue 7, "boundary
// conformity"). The same measures as report.json (thesis §2.3.1: boundary
// faces must coincide with the domain boundary), but against the surface as
// read, so two meshers of one domain are judged by one ruler.
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli/commands.h"
#include "core/domain/domain.h"
#include "core/export/polymesh_writer.h"
#include "core/io/read.h"
#include "core/quality/quality.h"

namespace urbanvoro::cli {
namespace {

struct ConformityArgs {
  std::string case_dir;
  std::vector<std::string> surface;
  std::string strip_prefix;
};

// A mesh patch named like a surface patch, or `prefix` + that name
// (snappyHexMesh names a region R of surface S "S_R").
std::map<std::string, std::string> patch_mapping(const PolyMesh& mesh,
                                                 const std::vector<std::string>& surface_patches,
                                                 const std::string& prefix) {
  std::map<std::string, std::string> out;
  for (const std::string& s : surface_patches) {
    for (const PolyMeshPatch& p : mesh.patches) {
      if (p.name == s) break;
      if (!prefix.empty() && p.name == prefix + s) {
        out[s] = p.name;
        break;
      }
    }
  }
  return out;
}

int run_conformity(const ConformityArgs& args) {
  PolyMesh mesh;
  try {
    mesh = read_polymesh(args.case_dir);
  } catch (const std::runtime_error& e) {
    std::cerr << "error: " << e.what()
              << "\nPass the folder that holds constant/polyMesh (an OpenFOAM case).\n";
    return kExitInvalidInput;
  }
  std::vector<std::filesystem::path> inputs(args.surface.begin(), args.surface.end());
  ValidationOptions vo;
  vo.check_self_intersections = false;  // only orientation and closure matter for the measures
  ValidationResult vr = validate(read_surface(inputs), vo);
  if (!vr.valid()) {
    std::cerr << "error: the surface is not a closed, consistently orientable domain; run "
                 "`urbanvoro check` on it for the details\n";
    return kExitInvalidInput;
  }
  const TriangleSoup& soup = vr.domain.surface;
  RefinedSurface surface;
  surface.vertices = soup.points;
  surface.triangles = soup.triangles;
  surface.triangle_patch = soup.triangle_patch;
  surface.patch_names = soup.patch_names;
  surface.origin = soup.origin;
  // Both in the surface's local frame: national-grid coordinates keep their digits.
  for (Vec3& p : mesh.points) p = p - soup.origin;

  const ConformityReport c =
      measure_conformity(mesh, surface, patch_mapping(mesh, soup.patch_names, args.strip_prefix));
  const QualityReport q = measure_quality(mesh);
  nlohmann::json j;
  j["case_dir"] = args.case_dir;
  j["cells"] = mesh.cell_count;
  j["faces"] = mesh.face_count();
  j["boundary_faces"] = mesh.face_count() - mesh.internal_face_count();
  j["points"] = mesh.points.size();
  j["surface_triangles"] = soup.triangles.size();
  j["hausdorff_relative"] = c.hausdorff_relative;
  j["mesh_volume"] = c.mesh_volume;
  j["surface_volume"] = c.surface_volume;
  j["volume_relative_error"] = c.volume_relative_error;
  j["patch_area_relative_error"] = c.patch_area_relative_error;
  double worst = 0;
  for (const auto& [name, e] : c.patch_area_relative_error) worst = std::max(worst, e);
  j["max_patch_area_relative_error"] = worst;
  j["max_non_orthogonality_deg"] = q.max_non_orthogonality_deg;
  j["mean_non_orthogonality_deg"] = q.mean_non_orthogonality_deg;
  j["max_skewness"] = q.max_skewness;
  std::cout << j.dump(2) << "\n";
  return kExitOk;
}

}  // namespace

void add_conformity_command(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<ConformityArgs>();
  CLI::App* cmd = app.add_subcommand(
      "conformity",
      "Measure a polyMesh against a surface: Hausdorff distance / domain diagonal, enclosed "
      "volume error, per-patch area error, and non-orthogonality and skewness (JSON on stdout)");
  cmd->add_option("case_dir", args->case_dir, "OpenFOAM case folder (holds constant/polyMesh)")
      ->required();
  cmd->add_option("surface", args->surface, "The input surface (OBJ groups / STL solids = patches)")
      ->required();
  cmd->add_option("--strip-prefix", args->strip_prefix,
                  "Mesh patch PREFIX+NAME counts as surface patch NAME (snappyHexMesh: "
                  "\"domain_\")");
  cmd->callback([args, &runner] { runner = [args] { return run_conformity(*args); }; });
}

}  // namespace urbanvoro::cli
