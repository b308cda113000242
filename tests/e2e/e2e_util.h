#pragma once
// Helpers for end-to-end tests: run the installed CLI as a user would, read
// what it wrote.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace urbanvoro::e2e {

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("urbanvoro_e2e_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

/// Runs a shell command line with stdout and stderr captured.
inline RunResult run(const std::string& command, const std::filesystem::path& scratch) {
  const auto out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string cmd = command + " > '" + out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

inline std::string urbanvoro() {
  return std::string(URBANVORO_BIN_DIR) + "/urbanvoro";
}

inline std::string quote(const std::filesystem::path& p) {
  return "'" + p.string() + "'";
}

/// `urbanvoro mesh INPUT -o OUT [FLAGS]`, run in `scratch`.
inline RunResult mesh(const std::filesystem::path& input, const std::filesystem::path& out,
                      const std::filesystem::path& scratch, const std::string& flags = "") {
  return run(urbanvoro() + " mesh " + quote(input) + " -o " + quote(out) +
                 (flags.empty() ? "" : " " + flags),
             scratch);
}

/// OpenFOAM's checkMesh on the case folder `out` (its tools need
/// WM_PROJECT_DIR).
inline RunResult check_mesh(const std::filesystem::path& out,
                            const std::filesystem::path& scratch) {
  return run("WM_PROJECT_DIR=/usr/share/openfoam checkMesh -case " + quote(out), scratch);
}

}  // namespace urbanvoro::e2e
