#pragma once
// Each subcommand lives in its own file (cmd_*.cpp) and registers itself
// here; main.cpp only parses, dispatches and maps exceptions to exit codes.
#include <CLI/CLI.hpp>
#include <functional>

namespace urbanvoro::cli {

/// Exit status shared by every subcommand (issue 2, `urbanvoro check`).
enum ExitCode : int {
  kExitOk = 0,            // valid input / mesh written (warnings allowed)
  kExitInternal = 1,      // a bug: internal error
  kExitUsage = 2,         // usage or case-file error
  kExitInvalidInput = 3,  // the input surface is invalid
};

/// Set by the chosen subcommand's callback; main() runs it after parsing.
using Runner = std::function<int()>;

// One add_*_command per subcommand file (cmd_check.cpp, cmd_mesh.cpp, ...).
void add_check_command(CLI::App& app, Runner& runner);       // cmd_check.cpp
void add_mesh_command(CLI::App& app, Runner& runner);        // cmd_mesh.cpp
void add_assemble_command(CLI::App& app, Runner& runner);    // cmd_assemble.cpp
void add_conformity_command(CLI::App& app, Runner& runner);  // cmd_conformity.cpp
void add_windcase_command(CLI::App& app, Runner& runner);    // cmd_windcase.cpp

}  // namespace urbanvoro::cli
