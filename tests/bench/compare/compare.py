#!/usr/bin/python3
"""UrbanVoro against snappyHexMesh on the same domains (issue 7, issue 8).

For every case: mesh it with `urbanvoro mesh --wind-case`, mesh it with
blockMesh + surfaceFeatureExtract + snappyHexMesh at the same surface face
size (per patch, from UrbanVoro's refined surface of the same case file),
then on both meshes: checkMesh, `urbanvoro conformity` against the input
surface, and simpleFoam for N iterations of the same wind case. Writes
RESULTS/compare.md, compare.csv, compare.png and compare.json.

    tests/bench/compare/compare.py [--results DIR] [--iterations N]
        [--timeout S] [--cases NAME...] [--delft]

Every figure in the outputs comes from the runs this command makes; a step
that fails or runs past --timeout is recorded as such and the case marked.
"""

import argparse
import datetime
import fnmatch
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, HERE)
import foam_logs  # noqa: E402
import snappy_case  # noqa: E402

ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
DATA = os.path.join(ROOT, "..", "shared", "data")
FOAM_ENV = dict(os.environ, WM_PROJECT_DIR="/usr/share/openfoam")


class StepFailed(Exception):
    pass


def shown(path):
    """A path as the tables print it: relative to the checkout when inside."""
    rel = os.path.relpath(path, ROOT)
    return path if rel.startswith("..") else rel


def run(cmd, log, cwd=None, timeout=None, nice=True, timed=True):
    """Runs `cmd` under nice and /usr/bin/time -v, output to `log`; returns
    the time -v figures. Raises StepFailed naming the log on failure."""
    full = (["nice", "-n", "10"] if nice else []) + \
        (["/usr/bin/time", "-v"] if timed else []) + cmd
    with open(log, "w") as out:
        try:
            p = subprocess.run(full, cwd=cwd, stdout=out, stderr=subprocess.STDOUT,
                               env=FOAM_ENV, timeout=timeout)
        except subprocess.TimeoutExpired:
            raise StepFailed("timeout after %d s: %s (log %s)" % (timeout, os.path.basename(cmd[0]),
                                                                 shown(log)))
    text = open(log, errors="replace").read()
    if p.returncode != 0:
        raise StepFailed("%s exited %d (log %s)" % (os.path.basename(cmd[0]), p.returncode,
                                                    shown(log)))
    return foam_logs.parse_time_v(text) if timed else {}, text


def urbanvoro_bin(args):
    return os.path.join(args.build, "bin", "urbanvoro")


# The assembled Delft domain (250 x 215 x 100 m), sized like a City4CFD
# study: 5 m faces on the ground, 2 m on buildings, 8 m interior lattice. A
# triangle cap, because refinement does not converge there (sliver faces
# from the corefinement): with automatic sizing it grew past 0.8 million
# triangles in 6 iterations, 45 % of them uncovered.
DELFT_CASE = {
    "patch_defaults": {"max_triangle_area": 25.0},
    "patches": {"Buildings*": {"max_triangle_area": 4.0}, "Side*": {"max_triangle_area": 400.0},
                "Top": {"max_triangle_area": 400.0}},
    "interior": {"spacing": 8.0},
    "refinement": {"max_triangles": 300000},
}


def target_area(cfg, patch):
    """The case file's max_triangle_area of `patch` (exact name over the
    glob with the most literal characters, as the case file defines), or None."""
    best, best_len = None, -1
    for key, entry in cfg.get("patches", {}).items():
        if key.startswith("//") or not isinstance(entry, dict) or \
                "max_triangle_area" not in entry:
            continue
        if key == patch:
            return entry["max_triangle_area"]
        if fnmatch.fnmatchcase(patch, key):
            n = len(key.replace("*", "").replace("?", ""))
            if n > best_len:
                best, best_len = entry["max_triangle_area"], n
    if best is not None:
        return best
    return cfg.get("patch_defaults", {}).get("max_triangle_area") or None


def cases(args):
    out = [
        ("single_block", os.path.join(ROOT, "assets/samples/single_block/case.json")),
        ("two_buildings", os.path.join(ROOT, "assets/samples/two_buildings/case.json")),
    ]
    for f in sorted(os.listdir(os.path.join(DATA, "city4cfd"))):
        if f.endswith(".obj"):
            out.append((os.path.splitext(f)[0], os.path.join(DATA, "city4cfd", f)))
    if args.delft:
        out.append(("delft_lod12", "delft"))
    if args.cases:
        out = [c for c in out if c[0] in args.cases]
    return out


def surface_of(input_path):
    """The OBJ surface a case meshes (the case file's "input")."""
    if input_path.endswith(".json"):
        cfg = json.load(open(input_path))
        return os.path.join(os.path.dirname(input_path), cfg["input"]), cfg
    return input_path, {"input": os.path.basename(input_path)}


def set_iterations(case_dir, n):
    cd = os.path.join(case_dir, "system", "controlDict")
    text = open(cd).read()
    text = re.sub(r"^(\s*endTime\s+)[^;]+;", r"\g<1>%d;" % n, text, flags=re.M)
    text = re.sub(r"^(\s*writeInterval\s+)[^;]+;", r"\g<1>%d;" % (10 * n), text, flags=re.M)
    open(cd, "w").write(text)


def boundary_types(case_dir):
    text = open(os.path.join(case_dir, "constant", "polyMesh", "boundary")).read()
    return dict(re.findall(r"(\w+)\s*\{\s*type\s+(\w+);", text))


def rename_snappy_patches(case_dir, types):
    """snappy names region R of surface `domain` "domain_R"; the wind case's
    0/ files name R. Types as UrbanVoro wrote them (wall / patch)."""
    path = os.path.join(case_dir, "constant", "polyMesh", "boundary")
    text = open(path).read()

    def fix(m):
        name = m.group(1)
        new = name[len("domain_"):] if name.startswith("domain_") else name
        body = m.group(2)
        if new in types:
            body = re.sub(r"type\s+\w+;", "type %s;" % types[new], body, count=1)
            body = re.sub(r"\s*inGroups[^;]*;", "", body)
        return "%s\n    {%s}" % (new, body)

    text = re.sub(r"(\w+)\s*\n\s*\{([^{}]*)\}", fix, text)
    open(path, "w").write(text)


def wind_run(case_dir, name, args, log_dir):
    set_iterations(case_dir, args.iterations)
    log = os.path.join(log_dir, "simpleFoam_%s.log" % name)
    try:
        run(["simpleFoam", "-case", case_dir], log, timeout=args.timeout, timed=False)
    except StepFailed as e:
        r = foam_logs.parse_simplefoam(open(log, errors="replace").read())
        r["error"] = str(e)
        return r
    return foam_logs.parse_simplefoam(open(log).read())


def checkmesh(case_dir, log, args):
    try:
        _, text = run(["checkMesh", "-case", case_dir], log, timeout=args.timeout, timed=False)
    except StepFailed:
        text = open(log, errors="replace").read()  # checkMesh exits 1 on a failed check
    return foam_logs.parse_checkmesh(text)


def conformity(case_dir, surface, log, args, prefix=""):
    cmd = [urbanvoro_bin(args), "conformity", case_dir, surface]
    if prefix:
        cmd += ["--strip-prefix", prefix]
    p = subprocess.run(["nice", "-n", "10"] + cmd, capture_output=True, text=True,
                       timeout=args.timeout)
    open(log, "w").write(p.stdout + p.stderr)
    if p.returncode != 0:
        raise StepFailed("conformity exited %d (log %s)" % (p.returncode, shown(log)))
    return json.loads(p.stdout)


def fill_quality(row, cm, conf):
    row["cells"] = cm["cells"]
    row["boundary_faces"] = conf["boundary_faces"]
    row["checkmesh"] = ("OK" if cm["mesh_ok"] else "failed %s" % cm["failed_checks"])
    for k in ("max_non_orthogonality", "mean_non_orthogonality", "max_skewness"):
        row[k] = cm[k]
    for k in ("hausdorff_relative", "volume_relative_error", "max_patch_area_relative_error"):
        row[k] = conf[k]
    row["patch_area_relative_error"] = conf["patch_area_relative_error"]


def fill_wind(row, w):
    row["solver_iterations"] = w["iterations"]
    row["solver_s_per_iter"] = w["seconds_per_iteration"]
    row["solver_failed"] = w["failed"]
    row["solver_status"] = ("NaN" if w["nan"] else "failed" if w["failed"] or w.get("error")
                            else "ran")
    row["continuity_sum_local"] = w["continuity_sum_local"]
    row["final_residuals"] = w["final_residuals"]
    row["first_residuals"] = w["first_residuals"]
    for f in ("Ux", "p"):
        row["final_residual_" + f] = w["final_residuals"].get(f)
    if w.get("error"):
        row["solver_error"] = w["error"]


def seeds_run(input_path, work, args):
    """`urbanvoro mesh --stop-after seeds`: the final site set (for the
    limit) and the refined surface and lattice spacing (snappy's sizing),
    also when the full pipeline fails later."""
    seeds_dir = os.path.join(work, "uv_seeds")
    shutil.rmtree(seeds_dir, ignore_errors=True)
    run([urbanvoro_bin(args), "mesh", input_path, "-o", seeds_dir, "--stop-after", "seeds",
         "--quiet", "--threads", str(args.threads)], os.path.join(work, "uv_seeds.log"),
        timeout=args.timeout)
    return seeds_dir


def bare_delaunay(seeds_dir, args):
    """CGAL's bare Delaunay insertion of the same sites (bench_limit_bench)."""
    exe = os.path.join(args.build, "bench", "bench_limit_bench")
    if not os.path.exists(exe):
        raise StepFailed("%s not built (configure with -DURBANVORO_BUILD_BENCH=ON)" % exe)
    p = subprocess.run(["nice", "-n", "10", exe, os.path.join(seeds_dir, "sites.csv")],
                       capture_output=True, text=True, timeout=args.timeout)
    if p.returncode != 0:
        raise StepFailed("bench_limit_bench: " + p.stderr.strip())
    return json.loads(p.stdout)


# OpenFOAM patch types by City4CFD name, as UrbanVoro writes them when the
# case file sets none (README, "Outputs of mesh").
def city4cfd_type(name):
    return "wall" if name in ("Terrain", "Water", "Vegetation") or \
        name.startswith("Buildings") else "patch"


def run_case(name, input_path, args):
    work = os.path.join(args.work, name)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    uv_row = {"case": name, "mesher": "urbanvoro", "status": "ok"}
    sn_row = {"case": name, "mesher": "snappyHexMesh", "status": "ok"}
    if input_path == "delft":
        raw = os.path.join(DATA, "real", "delft_city4cfd", "Delft_lod12.obj")
        domain = os.path.join(work, "delft_domain.obj")
        t, _ = run([urbanvoro_bin(args), "assemble", raw, "-o", domain],
                   os.path.join(work, "assemble.log"), timeout=args.timeout)
        uv_row["assemble_wall_s"] = t["wall_s"]
        input_path = os.path.join(work, "delft_case.json")
        with open(input_path, "w") as f:
            json.dump(dict(DELFT_CASE, input="delft_domain.obj"), f, indent=1)
    surface, cfg = surface_of(input_path)
    uv_row["parameters"] = foam_logs.count_json_settings(
        {k: v for k, v in cfg.items() if k != "wind"})

    # --- UrbanVoro up to the sites: sizing for snappy, sites for the limit
    try:
        seeds = seeds_run(input_path, work, args)
    except StepFailed as e:
        uv_row["status"] = "failed: " + str(e)
        sn_row["status"] = "not run: needs UrbanVoro's refined surface for its sizing"
        return [uv_row, sn_row]
    seeds_report = json.load(open(os.path.join(seeds, "report.json")))
    uv_row["converged"] = seeds_report.get("refinement", {}).get("converged")
    uv_row["refined_triangles"] = seeds_report.get("refinement", {}).get("surface_triangles")
    uv_row["uncovered_triangles"] = seeds_report.get("refinement", {}).get("uncovered_triangles")
    try:
        bare = bare_delaunay(seeds, args)
        uv_row["bare_delaunay_s"] = bare["seconds"]
        uv_row["sites"] = bare["sites"]
    except StepFailed as e:
        bare = None
        uv_row["limit_error"] = str(e)

    # --- UrbanVoro, the whole pipeline
    uv = os.path.join(work, "urbanvoro")
    uv_ok = False
    try:
        t, _ = run([urbanvoro_bin(args), "mesh", input_path, "-o", uv, "--wind-case", "--quiet",
                    "--threads", str(args.threads)], os.path.join(work, "uv_mesh.log"),
                   timeout=args.timeout)
        uv_row.update(t)
        if bare:
            uv_row["limit_ratio"] = t["wall_s"] / bare["seconds"]
            uv_row["limit_ratio_cpu"] = t["cpu_s"] / bare["seconds"]
        fill_quality(uv_row, checkmesh(uv, os.path.join(work, "uv_checkMesh.log"), args),
                     conformity(uv, surface, os.path.join(work, "uv_conformity.json"), args))
        uv_ok = True
    except StepFailed as e:
        log = os.path.join(work, "uv_mesh.log")
        lines = open(log, errors="replace").read().splitlines() if os.path.exists(log) else []
        why = ""
        for i, l in enumerate(lines):
            if l.startswith(("error", "internal error")):
                # The message, and its first detail line ("  - face 12 has zero area").
                why = l.strip() + (" " + lines[i + 1].strip() if i + 1 < len(lines) and
                                   lines[i + 1].startswith("  ") else "")
                break
        uv_row["status"] = "failed: " + str(e) + (" — " + why[:300] if why else "")
        if uv_row.get("converged") is False:
            uv_row["status"] += " (refinement did not converge: %s uncovered of %s triangles)" % (
                uv_row.get("uncovered_triangles"), uv_row.get("refined_triangles"))

    # --- snappyHexMesh at UrbanVoro's sizing
    sn = os.path.join(work, "snappy")
    types = {}
    total = {"wall_s": 0.0, "peak_mb": 0.0, "cpu_s": 0.0}
    try:
        verts, groups = snappy_case.read_obj_groups(os.path.join(seeds, "refined_surface.obj"))
        refined_area = snappy_case.mean_area_per_group(verts, groups)
        in_verts, in_groups = snappy_case.read_obj_groups(surface)
        if uv_row.get("converged") is False:
            # A refinement stopped early has split its problem regions far
            # below the sizing; snappy gets the case file's target instead.
            for g in refined_area:
                a = target_area(cfg, g)
                if a:
                    refined_area[g] = a
            sn_row["sizing"] = "case file targets (UrbanVoro did not converge)"
        spacing = interior_spacing(seeds_report)
        types = boundary_types(uv) if uv_ok else {g: city4cfd_type(g) for g in in_groups}
        p = snappy_case.plan(in_verts, in_groups, refined_area, spacing, types)
        dicts = snappy_case.write_case(sn, surface, p)
        sn_row["parameters"] = sum(foam_logs.count_dict_entries(d) for d in dicts.values())
        sn_row["levels"] = p["levels"]
        sn_row["background_cell"] = spacing
        for step in (["blockMesh"], ["surfaceFeatureExtract"], ["snappyHexMesh", "-overwrite"]):
            t, _ = run(step + ["-case", sn], os.path.join(work, "sn_%s.log" % step[0]),
                       timeout=args.timeout)
            total["wall_s"] += t["wall_s"]
            total["cpu_s"] += t["cpu_s"] or 0
            total["peak_mb"] = max(total["peak_mb"], t["peak_mb"] or 0)
        sn_row.update(total)
        fill_quality(sn_row, checkmesh(sn, os.path.join(work, "sn_checkMesh.log"), args),
                     conformity(sn, surface, os.path.join(work, "sn_conformity.json"), args,
                                prefix="domain_"))
    except StepFailed as e:
        sn_row["status"] = "failed: " + str(e)

    # --- the same wind case on both meshes (issue 8)
    if args.iterations > 0 and uv_ok:
        fill_wind(uv_row, wind_run(uv, "urbanvoro", args, work))
        if sn_row["status"] == "ok":
            for sub in ("0", os.path.join("constant", "transportProperties"),
                        os.path.join("constant", "turbulenceProperties")):
                src, dst = os.path.join(uv, sub), os.path.join(sn, sub)
                if os.path.isdir(src):
                    shutil.copytree(src, dst, dirs_exist_ok=True)
                elif os.path.exists(src):
                    shutil.copy(src, dst)
            for f in ("controlDict", "fvSchemes", "fvSolution", "decomposeParDict"):
                if os.path.exists(os.path.join(uv, "system", f)):
                    shutil.copy(os.path.join(uv, "system", f), os.path.join(sn, "system", f))
            rename_snappy_patches(sn, types)
            fill_wind(sn_row, wind_run(sn, "snappy", args, work))
    elif args.iterations > 0 and sn_row["status"] == "ok":
        # No UrbanVoro case to copy: UrbanVoro's writer makes the same case
        # (same case file, same roles) on the snappy mesh itself.
        rename_snappy_patches(sn, types)
        cmd = [urbanvoro_bin(args), "windcase", sn]
        if input_path.endswith(".json"):
            cmd += ["--case", input_path]
        try:
            run(cmd, os.path.join(work, "sn_windcase.log"), timeout=args.timeout, timed=False)
            fill_wind(sn_row, wind_run(sn, "snappy", args, work))
            sn_row["wind_case_from"] = "urbanvoro windcase"
        except StepFailed as e:
            sn_row["solver_status"] = "failed: " + str(e)
    return [uv_row, sn_row]


def interior_spacing(report):
    """The lattice spacing UrbanVoro used (the case's, or its automatic one)."""
    for path in (("seeds", "interior_sampling", "far_spacing"),
                 ("config", "interior", "spacing")):
        v = report
        for k in path:
            v = v.get(k, {}) if isinstance(v, dict) else {}
        if isinstance(v, (int, float)) and v > 0:
            return float(v)
    raise StepFailed("report.json has no interior spacing")


def chart(rows, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    ok = [r for r in rows if r.get("cells")]
    names = sorted({r["case"] for r in ok}, key=[r["case"] for r in ok].index)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    width = 0.38
    for ax, key, label in ((axes[0], "cells", "cells"), (axes[1], "wall_s", "meshing wall time [s]")):
        for i, (mesher, colour) in enumerate((("urbanvoro", "#1f77b4"),
                                              ("snappyHexMesh", "#ff7f0e"))):
            vals = []
            for n in names:
                r = [x for x in ok if x["case"] == n and x["mesher"] == mesher]
                vals.append(r[0].get(key) or 0 if r else 0)
            ax.bar([j + (i - 0.5) * width for j in range(len(names))], vals, width,
                   label=mesher, color=colour)
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, rotation=25, ha="right", fontsize=8)
        ax.set_yscale("log")
        ax.set_ylabel(label)
        ax.legend(fontsize=8)
    fig.suptitle("UrbanVoro vs snappyHexMesh (same domains, same surface face size)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return True


LEGEND = """Both meshers get the same closed, patch-grouped surface. snappyHexMesh's
background cell is UrbanVoro's interior lattice spacing, and each patch's surface level L makes
its faces (background / 2^L)^2 as large as UrbanVoro's mean refined triangle on that patch (the
case file's target where refinement did not converge); feature edges at the finest level.
*mesh wall/CPU s, peak MiB*: `/usr/bin/time -v` of `urbanvoro mesh --wind-case`, and of
blockMesh + surfaceFeatureExtract + snappyHexMesh summed (peak: the largest). *params set*: leaf
values of the case file (1 = only the input; the wind section not counted) vs entries of the
three dictionaries the script writes for snappy (its minimal set). *× bare Delaunay*: UrbanVoro's
wall time over CGAL's bare `Delaunay_triangulation_3` insertion of the same final sites
(`bench_limit_bench`). *checkMesh* and non-orthogonality / skewness: OpenFOAM's `checkMesh`.
*Hausdorff / diag, volume err, worst patch area err*: `urbanvoro conformity`, the mesh boundary
against the input surface. *simpleFoam*: %(n)d iterations of the same case (UrbanVoro's
`--wind-case` files, copied to the snappy mesh with its patches renamed; the non-orthogonal
correctors are those chosen for UrbanVoro's mesh; where UrbanVoro made no mesh, `urbanvoro
windcase` writes the same case on the snappy mesh); s/iter excludes the first iteration; *Ux res,
p res*: initial residuals of the last iteration.

"""


def load_note():
    try:
        return "load average %s at the start" % " ".join(open("/proc/loadavg").read().split()[:3])
    except OSError:
        return "load unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", default=os.path.join(ROOT, "tests/bench/compare/results"))
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--work", help="meshes and logs (default BUILD/compare-work)")
    ap.add_argument("--iterations", type=int, default=50, help="simpleFoam iterations (0: none)")
    ap.add_argument("--timeout", type=int, default=1200, help="seconds per step")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--cases", nargs="*", help="only these case names")
    ap.add_argument("--delft", action="store_true", help="also the assembled Delft LoD1.2 domain")
    ap.add_argument("--readme", action="store_true",
                    help="replace README.md's \"How it compares\" section with the results")
    args = ap.parse_args()
    args.results = os.path.abspath(args.results)
    args.work = os.path.abspath(args.work or os.path.join(args.build, "compare-work"))
    os.makedirs(args.results, exist_ok=True)
    started = datetime.datetime.utcnow()
    load = load_note()
    rows = []
    for name, path in cases(args):
        t0 = time.time()
        print("== %s" % name, flush=True)
        try:
            rows += run_case(name, path, args)
        except (StepFailed, OSError, ValueError, KeyError) as e:
            rows += [{"case": name, "mesher": m, "status": "failed: %s" % e}
                     for m in ("urbanvoro", "snappyHexMesh")]
        print("   %.0f s: %s" % (time.time() - t0, "; ".join(
            "%s %s cells=%s" % (r["mesher"], r["status"], r.get("cells")) for r in rows[-2:])),
            flush=True)
        write_outputs(rows, args, started, load)
    md = write_outputs(rows, args, started, load)
    if args.readme:
        update_readme(md, args)
    return 0


def update_readme(md, args):
    """README.md's "## How it compares" section becomes `md` (only that
    section; it is inserted before "## Tests and benchmarks" when absent)."""
    path = os.path.join(ROOT, "README.md")
    text = open(path).read()
    png = os.path.relpath(os.path.join(args.results, "compare.png"), ROOT)
    section = "## How it compares\n\n" + md + "\n![cells and meshing time per mesher and case](%s)\n\n" % png
    m = re.search(r"^## How it compares\n.*?(?=^## |\Z)", text, flags=re.M | re.S)
    if m:
        text = text[:m.start()] + section + text[m.end():]
    else:
        i = text.find("## Tests and benchmarks")
        text = (text[:i] + section + text[i:]) if i >= 0 else text + "\n" + section
    open(path, "w").write(text)


def write_outputs(rows, args, started, load):
    command = "tests/bench/compare/compare.py " + " ".join(sys.argv[1:])
    with open(os.path.join(args.results, "compare.csv"), "w") as f:
        f.write(foam_logs.write_csv(rows))
    with open(os.path.join(args.results, "compare.json"), "w") as f:
        json.dump({"started_utc": started.isoformat() + "Z", "command": command.strip(),
                   "machine": "%s, %d cores (shared), %s" % (platform.node(), os.cpu_count(),
                                                              load),
                   "iterations": args.iterations, "rows": rows}, f, indent=1)
    md = "Measured %s UTC on %d cores (shared with other jobs; %s; heavy steps run with "\
         "`nice -n 10`), by `%s`. simpleFoam: %d iterations of UrbanVoro's `--wind-case` on "\
         "each mesh.\n\n" % (started.strftime("%Y-%m-%d %H:%M"), os.cpu_count(), load,
                             command.strip(), args.iterations)
    md += LEGEND % {"n": args.iterations}
    md += foam_logs.write_markdown(rows) + "\n" + foam_logs.verdicts(rows)
    if not chart(rows, os.path.join(args.results, "compare.png")):
        md += "\n(No chart: python3-matplotlib is not installed.)\n"
    with open(os.path.join(args.results, "compare.md"), "w") as f:
        f.write(md)
    return md


if __name__ == "__main__":
    sys.exit(main())
