"""Parsers and writers of the snappyHexMesh comparison (issue 7), kept apart
from the runner so that CI can test them on recorded output
(tests/bench/compare/test_compare.py): GNU time -v, checkMesh, simpleFoam
logs, OpenFOAM dictionaries, and the Markdown / CSV tables."""

import csv
import io
import math
import re


def parse_time_v(text):
    """Wall seconds and peak resident memory (MiB) from `/usr/bin/time -v`."""
    out = {"wall_s": None, "peak_mb": None, "cpu_s": None}
    m = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)", text)
    if m:
        parts = [float(p) for p in m.group(1).split(":")]
        s = 0.0
        for p in parts:
            s = s * 60 + p
        out["wall_s"] = s
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", text)
    if m:
        out["peak_mb"] = int(m.group(1)) / 1024.0
    u = re.search(r"User time \(seconds\): ([\d.]+)", text)
    s = re.search(r"System time \(seconds\): ([\d.]+)", text)
    if u and s:
        out["cpu_s"] = float(u.group(1)) + float(s.group(1))
    return out


def parse_checkmesh(text):
    """Cells, verdict and the quality figures of a checkMesh log."""
    r = {"cells": None, "mesh_ok": False, "failed_checks": None,
         "max_non_orthogonality": None, "mean_non_orthogonality": None,
         "max_skewness": None}
    m = re.search(r"^\s*cells:\s+(\d+)", text, re.M)
    if m:
        r["cells"] = int(m.group(1))
    m = re.search(r"Mesh non-orthogonality Max: ([-\d.eE+]+) average: ([-\d.eE+]+)", text)
    if m:
        r["max_non_orthogonality"] = float(m.group(1))
        r["mean_non_orthogonality"] = float(m.group(2))
    m = re.search(r"Max skewness = ([-\d.eE+]+)", text)
    if m:
        r["max_skewness"] = float(m.group(1))
    if re.search(r"^\s*Mesh OK\.", text, re.M):
        r["mesh_ok"] = True
        r["failed_checks"] = 0
    m = re.search(r"Failed (\d+) mesh checks", text)
    if m:
        r["failed_checks"] = int(m.group(1))
        r["mesh_ok"] = False
    return r


def parse_simplefoam(text):
    """Iterations run, seconds per iteration (ExecutionTime, first iteration
    excluded: it includes reading the mesh), the initial residual of every
    field at the last iteration and at the first, and whether it failed."""
    times = [float(t) for t in re.findall(r"^Time = ([-\d.eE+]+)\s*$", text, re.M)]
    exec_t = [float(t) for t in re.findall(r"ExecutionTime = ([\d.eE+-]+) s", text)]
    blocks = re.split(r"^Time = [-\d.eE+]+\s*$", text, flags=re.M)[1:]

    def residuals(block):
        res = {}
        for f, v in re.findall(r"Solving for (\w+), Initial residual = ([-\d.eE+naNinf]+)",
                               block):
            res.setdefault(f, float(v))  # first solve of the iteration (p: first corrector)
        return res

    first = residuals(blocks[0]) if blocks else {}
    last = residuals(blocks[-1]) if blocks else {}
    sec = None
    if len(exec_t) >= 2:
        sec = (exec_t[-1] - exec_t[0]) / (len(exec_t) - 1)
    elif exec_t:
        sec = exec_t[0]
    nan = any(math.isnan(v) or math.isinf(v) for v in last.values()) or \
        bool(re.search(r"residual = -?(nan|inf)", text, re.I))
    # The banner says "Floating point exception trapping enabled"; a trap
    # prints sigFpe's handler in the stack trace.
    fatal = "FOAM FATAL" in text or "sigFpe::sigHandler" in text or \
        "Floating point exception (core dumped)" in text
    cont = re.findall(r"time step continuity errors : sum local = ([-\d.eE+naif]+)", text)
    return {"iterations": len(exec_t), "last_time": times[-1] if times else None,
            "seconds_per_iteration": sec, "first_residuals": first,
            "final_residuals": last, "failed": fatal or nan, "nan": nan,
            "continuity_sum_local": float(cont[-1]) if cont else None}


def count_dict_entries(text):
    """Leaf entries `key value;` of an OpenFOAM dictionary, FoamFile header
    excluded: the settings a user of that dictionary has written down. A
    statement is the text between a brace or semicolon and the next
    semicolon; one with a key and a value is an entry."""
    body = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    body = re.sub(r"//[^\n]*", "", body)
    body = re.sub(r"FoamFile\s*\{[^}]*\}", "", body)
    n = 0
    for m in re.finditer(r"([^{};]*);", body):
        if re.match(r"\s*[A-Za-z][\w.]*\s+\S", m.group(1)):
            n += 1
    return n


def count_json_settings(obj):
    """Leaf values of a case file, comment keys ("//...") excluded."""
    if isinstance(obj, dict):
        return sum(count_json_settings(v) for k, v in obj.items() if not k.startswith("//"))
    return 1


COLUMNS = [
    ("case", "case"), ("mesher", "mesher"), ("status", "status"),
    ("cells", "cells"), ("boundary_faces", "boundary faces"), ("wall_s", "mesh wall s"),
    ("cpu_s", "mesh CPU s"), ("peak_mb", "peak MiB"),
    ("checkmesh", "checkMesh"), ("max_non_orthogonality", "max non-orth °"),
    ("mean_non_orthogonality", "mean non-orth °"), ("max_skewness", "max skew"),
    ("hausdorff_relative", "Hausdorff / diag"), ("volume_relative_error", "volume err"),
    ("max_patch_area_relative_error", "worst patch area err"),
    ("parameters", "params set"), ("limit_ratio", "× bare Delaunay"),
    ("solver_status", "simpleFoam"), ("solver_s_per_iter", "simpleFoam s/iter"), ("solver_iterations", "iters"),
    ("final_residual_Ux", "Ux res"), ("final_residual_p", "p res"),
]


def _fmt(key, v):
    if v is None or v == "":
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if key in ("hausdorff_relative", "volume_relative_error",
                   "max_patch_area_relative_error") or key.startswith("final_residual"):
            return "%.2e" % v
        if key in ("wall_s", "cpu_s", "solver_s_per_iter"):
            return "%.3g" % v if v < 10 else "%.1f" % v
        return "%.3g" % v if abs(v) < 100 else "%.0f" % v
    return str(v)


def write_csv(rows):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([k for k, _ in COLUMNS])
    for r in rows:
        w.writerow(["" if r.get(k) is None else r.get(k) for k, _ in COLUMNS])
    return buf.getvalue()


# The Markdown tables: one per question (cost, cell quality and
# conformity, the wind case); the CSV has every column.
TABLES = [
    ("Meshing cost", ["cells", "boundary_faces", "wall_s", "cpu_s", "peak_mb", "parameters",
                      "limit_ratio"]),
    ("Cell quality and boundary conformity", [
        "checkmesh", "max_non_orthogonality", "mean_non_orthogonality", "max_skewness",
        "hausdorff_relative", "volume_relative_error", "max_patch_area_relative_error"]),
    ("The same simpleFoam wind case", ["cells", "solver_status", "solver_iterations",
                                       "solver_s_per_iter", "final_residual_Ux",
                                       "final_residual_p"]),
]


def write_markdown(rows, tables=None):
    heads = dict(COLUMNS)
    out = []
    for i, (title, keys) in enumerate(tables or TABLES):
        keys = ["case", "mesher"] + keys
        if any(r.get("status", "ok") != "ok" for r in rows):
            keys.insert(2, "status")
        out.append("**%s**\n" % title)
        out.append("| " + " | ".join(heads[k] for k in keys) + " |")
        out.append("|" + "|".join("---" for _ in keys) + "|")
        for r in rows:
            cells = []
            for k in keys:
                v = r.get(k)
                # The reason of a failure once, in the first table.
                if k == "status" and i > 0 and v != "ok":
                    v = v.split(":")[0]
                cells.append(_fmt(k, v).replace("|", "/"))
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)


# Figures where smaller is better, and their names in the verdict sentences.
_SMALLER_BETTER = [
    ("wall_s", "meshing wall time"), ("cpu_s", "meshing CPU time"), ("peak_mb", "peak memory"),
    ("max_non_orthogonality", "max non-orthogonality"),
    ("mean_non_orthogonality", "mean non-orthogonality"), ("max_skewness", "max skewness"),
    ("hausdorff_relative", "Hausdorff distance"), ("volume_relative_error", "volume error"),
    ("max_patch_area_relative_error", "patch area error"), ("parameters", "parameters set"),
    ("solver_s_per_iter", "simpleFoam seconds per iteration"),
]


def verdicts(rows):
    """Per case, the figures on which UrbanVoro loses to snappyHexMesh (and
    those it wins), as plain sentences computed from the rows."""
    by_case = {}
    for r in rows:
        by_case.setdefault(r["case"], {})[r["mesher"]] = r
    out = []
    for case, m in by_case.items():
        uv, sn = m.get("urbanvoro"), m.get("snappyHexMesh")
        if uv and sn and uv.get("status") != "ok" and sn.get("status") == "ok":
            out.append("- **%s**: UrbanVoro **loses**: it made no mesh (%s); snappyHexMesh made "
                       "%s cells (checkMesh %s)." % (case, uv.get("status"), sn.get("cells"),
                                                     sn.get("checkmesh")))
            continue
        if not uv or not sn or uv.get("status") != "ok" or sn.get("status") != "ok":
            out.append("- **%s**: no comparison (%s)." % (
                case, "; ".join("%s: %s" % (k, v.get("status")) for k, v in m.items())))
            continue
        loses, wins = [], []
        for key, name in _SMALLER_BETTER:
            a, b = uv.get(key), sn.get(key)
            if a is None or b is None:
                continue
            if a > b:
                loses.append("%s (%s vs %s)" % (name, _fmt(key, a), _fmt(key, b)))
            elif a < b:
                wins.append(name)
        if uv.get("checkmesh") != sn.get("checkmesh"):
            if sn.get("checkmesh") == "OK":
                loses.append("checkMesh verdict (%s vs OK)" % uv.get("checkmesh"))
            elif uv.get("checkmesh") == "OK":
                wins.append("checkMesh verdict")
        line = "- **%s**: UrbanVoro **loses** on %s" % (case, ", ".join(loses) if loses else
                                                         "nothing measured")
        line += "; wins on %s." % (", ".join(wins) if wins else "nothing")
        # Cell counts follow the sizing, so they are context, not a score.
        if uv.get("cells") and sn.get("cells") and uv.get("boundary_faces") and \
                sn.get("boundary_faces"):
            line += " Sizes: snappyHexMesh has %.2f× the cells and %.2f× the boundary faces." % (
                sn["cells"] / uv["cells"], sn["boundary_faces"] / uv["boundary_faces"])
        if uv.get("solver_s_per_iter") and sn.get("solver_s_per_iter") and uv.get("cells") \
                and sn.get("cells"):
            a = 1e6 * uv["solver_s_per_iter"] / uv["cells"]
            b = 1e6 * sn["solver_s_per_iter"] / sn["cells"]
            line += " simpleFoam per cell and iteration: %.1f µs (UrbanVoro) vs %.1f µs%s." % (
                a, b, " — UrbanVoro's polyhedra cost more per cell" if a > b else "")
        out.append(line)
    return "\n".join(out) + "\n"
