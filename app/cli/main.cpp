// urbanvoro — command-line front door (DESIGN.md): check an input, mesh a case.
#include <cstdio>
#include <exception>
#include <iostream>

#include "app/cli/commands.h"
#include "core/util/errors.h"

int main(int argc, char** argv) {
  using namespace urbanvoro;
  CLI::App app{
      "UrbanVoro: boundary-conforming Voronoi polyhedral meshes of urban domains for OpenFOAM"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "urbanvoro 0.1.0");
  cli::Runner runner;
  // Subcommands register here (one cmd_*.cpp each).
  cli::add_check_command(app, runner);
  cli::add_mesh_command(app, runner);
  cli::add_assemble_command(app, runner);
  cli::add_conformity_command(app, runner);
  cli::add_windcase_command(app, runner);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help/version or the usage error
    return code == 0 ? cli::kExitOk : cli::kExitUsage;
  }
  try {
    return runner ? runner() : cli::kExitUsage;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return cli::kExitInvalidInput;
  } catch (const CaseError& e) {
    // "case file:" only where the error is in one (a key or a syntax error);
    // sizing that does not suit the surface is not a mistake in the file.
    const bool in_file = !e.json_path().empty() || !e.file().empty();
    std::cerr << (in_file ? "error: case file: " : "error: ") << e.what() << "\n";
    return cli::kExitUsage;
  } catch (const std::bad_alloc&) {
    std::cerr
        << "error: out of memory; try a coarser sizing (max_triangle_area) or fewer threads\n";
    return cli::kExitInternal;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what()
              << "\nThis is a bug in UrbanVoro; please report it with the input and case file.\n";
    return cli::kExitInternal;
  }
}
