// `urbanvoro windcase CASE_DIR [--case CASE.json]`: UrbanVoro's simpleFoam
// wind case (issue 8) next to any OpenFOAM polyMesh — a snappyHexMesh mesh
// of the same domain included — so both meshers can be run on the same case
// (issue 7's comparison) and a user can try the case on a mesh they already have.
#include <iostream>
#include <string>

#include "app/cli/commands.h"
#include "core/config/case_file.h"
#include "core/export/polymesh_writer.h"
#include "core/windcase/wind_case.h"

namespace urbanvoro::cli {
namespace {

struct WindcaseArgs {
  std::string case_dir;
  std::string case_file;
};

bool same_patches(const PolyMesh& a, const PolyMesh& b) {
  if (a.patches.size() != b.patches.size()) return false;
  for (std::size_t i = 0; i < a.patches.size(); ++i) {
    const PolyMeshPatch &p = a.patches[i], &q = b.patches[i];
    if (p.name != q.name || p.type != q.type || p.start != q.start || p.size != q.size)
      return false;
  }
  return true;
}

int run_windcase(const WindcaseArgs& args) {
  WindParams wind;
  if (!args.case_file.empty()) {
    const CaseConfig cfg = load_case_file(args.case_file);
    validate(cfg);
    wind = cfg.wind;
  }
  PolyMesh mesh;
  try {
    mesh = read_polymesh(args.case_dir);
  } catch (const std::runtime_error& e) {
    std::cerr << "error: " << e.what()
              << "\nPass the folder that holds constant/polyMesh (an OpenFOAM case).\n";
    return kExitInvalidInput;
  }
  const PolyMesh before = mesh;
  // Splitting a round domain's `Sides` patch and the wall types change the
  // boundary; only then is the polyMesh rewritten (zones of other tools stay valid).
  for (const std::string& note : prepare_wind_mesh(mesh, wind))
    std::cout << "note: " << note << "\n";
  if (!same_patches(before, mesh)) {
    write_polymesh(mesh, args.case_dir);
    std::cout << "rewrote " << args.case_dir << "/constant/polyMesh (patches for the wind case)\n";
  }
  const WindCaseInputs in = wind_case_inputs(mesh, wind);
  write_wind_case(args.case_dir, in);
  for (const auto& role : assign_wind_roles(in.patches, wind))
    std::cout << role.name << ": " << wind_role_name(role.role) << " (" << role.reason << ")\n";
  std::cout << "wrote the wind case in " << args.case_dir << " (max non-orthogonality "
            << in.max_non_orthogonality_deg << " deg)\n";
  return kExitOk;
}

}  // namespace

void add_windcase_command(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<WindcaseArgs>();
  CLI::App* cmd = app.add_subcommand(
      "windcase",
      "Write UrbanVoro's simpleFoam wind case (0/, constant/, system/) next to an existing "
      "polyMesh, e.g. one from snappyHexMesh (patches named as City4CFD's)");
  cmd->add_option("case_dir", args->case_dir, "OpenFOAM case folder (holds constant/polyMesh)")
      ->required();
  cmd->add_option("--case", args->case_file, "Case file whose \"wind\" section to use");
  cmd->callback([args, &runner] { runner = [args] { return run_windcase(*args); }; });
}

}  // namespace urbanvoro::cli
