#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: installs dependencies,
# builds (with tests and fuzz targets) and runs ctest. Used by .ci/run.
#   URBANVORO_SANITIZE=1 scripts/test.sh   builds with ASan/UBSan into build-asan/
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
export WM_PROJECT_DIR=/usr/share/openfoam
if [ "${URBANVORO_SANITIZE:-0}" = 1 ]; then
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DURBANVORO_SANITIZE=ON \
    -DURBANVORO_BUILD_FUZZ=ON
  cmake --build build-asan -j"$(nproc)"
  ctest --test-dir build-asan --output-on-failure -j"$(nproc)" --timeout 1500
else
  scripts/build.sh -DURBANVORO_BUILD_TESTS=ON -DURBANVORO_BUILD_FUZZ=ON
  ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 1500
fi
