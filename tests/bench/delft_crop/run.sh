#!/bin/bash
# Benchmark: one crop of the assembled Delft LoD1.2 domain through `mesh` and
# checkMesh, with the whole domain's default sizing (max_triangle_area 82.3,
# see tests/e2e/e2e_delft_crop_test.cpp), to size the full-Delft end-to-end
# run: refined triangles, cells, seconds per stage (report.json timings_s),
# peak memory, checkMesh time.
#
#   tests/bench/delft_crop/run.sh BUILD_DIR WORK_DIR [XMIN YMIN ZMIN XMAX YMAX ZMAX]
#
# Default box: 86 m x 75 m of the west blocks, the largest crop measured that
# converged (2026-12-14 01:09 UTC, on the domain assembly gave before main's
# deterministic heap; on today's domain it stalls at 7 uncovered triangles
# where its sides cut buildings, README "Status"). Its planes cross building
# walls at more than 35 degrees: a plane that grazes a wall leaves a sliver
# refinement does not cover (crops [-100,-20]x[-20,60] and
# [-102.3,-21.8]x[-20.9,60.7] stalled).
# Everything runs in WORK_DIR on relative paths: assembly's result depends on
# the length of its input path (CGAL breaks ties by memory address).
set -euo pipefail
build=$(realpath "$1")
work=$2
shift 2
box=("$@")
[ ${#box[@]} -eq 6 ] || box=(-108 -21.8 -5 -21.8 53.2 40)
data=$(realpath "$(dirname "$0")/../../../../shared/data")
mkdir -p "$work"
cd "$work"
ln -sf "$data/real/delft_city4cfd/Delft_lod12.obj" Delft_lod12.obj
[ -f domain.obj ] || "$build/bin/urbanvoro" assemble Delft_lod12.obj -o domain.obj > assemble.log
"$build/tests/urbanvoro-crop" domain.obj -o crop.obj --box "${box[@]}"
echo '{"input": "crop.obj", "threads": 2, "patch_defaults": {"max_triangle_area": 82.3}}' > crop.json
rm -rf crop_case
/usr/bin/time -f "mesh: %e s wall, peak %M KB" "$build/bin/urbanvoro" mesh crop.json -o crop_case --quiet
/usr/bin/time -f "checkMesh: %e s wall, peak %M KB" env WM_PROJECT_DIR=/usr/share/openfoam \
  checkMesh -case crop_case > checkmesh.log
grep -E "Mesh OK|Failed|Max skewness|non-orthogonality Max" checkmesh.log
python3 - <<'EOF'
import json
r = json.load(open("crop_case/report.json"))
ref = r["refinement"]
print("converged", ref["converged"], "iterations", ref["iterations"],
      "refined triangles", ref["surface_triangles"])
if r.get("mesh"):
    print("cells", r["mesh"]["cells"], "faces", r["mesh"]["faces"])
print("timings_s", {k: round(v, 2) for k, v in r["timings_s"].items()})
print("peak_memory_mb", round(r["peak_memory_mb"], 1))
EOF
