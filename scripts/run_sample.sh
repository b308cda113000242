#!/usr/bin/env bash
# The main job on the bundled sample, on a fresh Debian 12 machine: installs
# dependencies, builds, then opens the GUI on the sample (or, without a
# display, meshes it headless with the CLI into out/sample/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
sample=assets/samples/two_buildings/case.json
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ] && [ -x build/bin/urbanvoro-gui ]; then
  exec build/bin/urbanvoro-gui "$sample"
fi
echo "urbanvoro: no display; meshing $sample headless into out/sample/" >&2
build/bin/urbanvoro mesh "$sample" -o out/sample --vtk
