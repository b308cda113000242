#!/usr/bin/python3
"""The comparison harness must not rot silently (issue 7): its parsers on
output recorded from real runs (testdata/: OpenFOAM v1912 checkMesh of both
meshers, GNU time -v, simpleFoam), its dictionary writers, its table and
verdict writers, and the exponent fit. Run by ctest as bench_compare_harness;
with --e2e also the whole script on the smallest sample (ctest
bench_compare_e2e, needs OpenFOAM and build/bin/urbanvoro)."""

import csv
import io
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, HERE)
import fit_exponents  # noqa: E402
import foam_logs  # noqa: E402
import snappy_case  # noqa: E402

DATA = os.path.join(HERE, "testdata")


def recorded(name):
    with open(os.path.join(DATA, name)) as f:
        return f.read()


class Parsers(unittest.TestCase):
    def test_checkmesh_of_a_passing_snappy_mesh(self):
        r = foam_logs.parse_checkmesh(recorded("checkMesh_snappy.log"))
        self.assertEqual(r["cells"], 8226)
        self.assertTrue(r["mesh_ok"])
        self.assertEqual(r["failed_checks"], 0)
        self.assertAlmostEqual(r["max_non_orthogonality"], 47.3394486706)
        self.assertAlmostEqual(r["mean_non_orthogonality"], 10.0818768261)
        self.assertAlmostEqual(r["max_skewness"], 2.06339048442)

    def test_checkmesh_of_a_failing_mesh_reads_the_starred_line(self):
        r = foam_logs.parse_checkmesh(recorded("checkMesh_urbanvoro.log"))
        self.assertEqual(r["cells"], 1183)
        self.assertFalse(r["mesh_ok"])
        self.assertEqual(r["failed_checks"], 1)
        self.assertAlmostEqual(r["max_skewness"], 4.9214757)  # " ***Max skewness = ..."
        self.assertAlmostEqual(r["max_non_orthogonality"], 46.19387)

    def test_time_v(self):
        r = foam_logs.parse_time_v(recorded("time_v_snappyHexMesh.log"))
        self.assertAlmostEqual(r["wall_s"], 3.53)
        self.assertAlmostEqual(r["peak_mb"], 120840 / 1024.0)
        self.assertGreater(r["cpu_s"], 1.67)

    def test_time_v_hours(self):
        r = foam_logs.parse_time_v(
            "\tElapsed (wall clock) time (h:mm:ss or m:ss): 1:02:03.5\n")
        self.assertAlmostEqual(r["wall_s"], 3723.5)
        self.assertIsNone(r["peak_mb"])

    def test_simplefoam(self):
        r = foam_logs.parse_simplefoam(recorded("simpleFoam.log"))
        self.assertEqual(r["iterations"], 20)
        self.assertFalse(r["failed"])  # the banner's "floating point exception trapping" is no failure
        self.assertEqual(r["first_residuals"]["Ux"], 1.0)
        self.assertLess(r["final_residuals"]["Ux"], 0.1)
        self.assertIn("p", r["final_residuals"])
        self.assertGreater(r["seconds_per_iteration"], 0)
        self.assertIsNotNone(r["continuity_sum_local"])

    def test_simplefoam_nan_and_crash(self):
        log = recorded("simpleFoam.log")
        bad = log.replace("Solving for p, Initial residual = ",
                          "Solving for p, Initial residual = nan, x = ", 1)
        self.assertTrue(foam_logs.parse_simplefoam(bad)["nan"])
        crash = log + "\n#0  Foam::error::printStack(Foam::Ostream&)\n#1  Foam::sigFpe::sigHandler(int)\n"
        self.assertTrue(foam_logs.parse_simplefoam(crash)["failed"])

    def test_parameter_counts(self):
        d = 'FoamFile { version 2.0; format ascii; }\na 1;\nb { c (1 2 3); d "x"; } // e 2;\n'
        self.assertEqual(foam_logs.count_dict_entries(d), 3)
        self.assertEqual(foam_logs.count_json_settings(
            {"input": "x.obj", "//": "c", "patches": {"B*": {"max_triangle_area": 2, "//x": 1}}}), 2)


class Writers(unittest.TestCase):
    ROWS = [
        {"case": "c", "mesher": "urbanvoro", "status": "ok", "cells": 100, "boundary_faces": 50, "wall_s": 1.0,
         "checkmesh": "failed 1", "max_skewness": 5.0, "hausdorff_relative": 0.0,
         "parameters": 3},
        {"case": "c", "mesher": "snappyHexMesh", "status": "ok", "cells": 800, "boundary_faces": 200, "wall_s": 4.0,
         "checkmesh": "OK", "max_skewness": 2.0, "hausdorff_relative": 0.006,
         "parameters": 46},
        {"case": "d", "mesher": "urbanvoro", "status": "failed: timeout after 9 s"},
        {"case": "d", "mesher": "snappyHexMesh", "status": "not run"},
    ]

    def test_csv_round_trip(self):
        rows = list(csv.DictReader(io.StringIO(foam_logs.write_csv(self.ROWS))))
        self.assertEqual(len(rows), 4)
        self.assertEqual(rows[1]["cells"], "800")
        self.assertEqual(rows[2]["cells"], "")
        self.assertEqual(list(rows[0].keys()), [k for k, _ in foam_logs.COLUMNS])

    def test_markdown(self):
        md = foam_logs.write_markdown(self.ROWS, [("Cost", ["cells", "wall_s"])]).splitlines()
        self.assertEqual(md[0], "**Cost**")
        self.assertEqual(md[2], "| case | mesher | status | cells | mesh wall s |")
        self.assertEqual(len(md), 2 + 2 + 4)
        self.assertEqual(md[5], "| c | snappyHexMesh | ok | 800 | 4 |")
        self.assertIn("failed: timeout", md[6])
        self.assertEqual(foam_logs.write_markdown(self.ROWS).count("**"), 2 * len(foam_logs.TABLES))

    def test_verdict_says_where_urbanvoro_loses(self):
        v = foam_logs.verdicts(self.ROWS)
        self.assertIn("**c**: UrbanVoro **loses** on max skewness (5 vs 2)", v)
        self.assertIn("checkMesh verdict (failed 1 vs OK)", v)
        self.assertIn("wins on meshing wall time, Hausdorff distance, parameters set", v)
        self.assertIn("snappyHexMesh has 8.00× the cells and 4.00× the boundary faces", v)
        self.assertIn("**d**: no comparison", v)
        lost = foam_logs.verdicts([dict(self.ROWS[2]), dict(self.ROWS[1], case="d")])
        self.assertIn("**d**: UrbanVoro **loses**: it made no mesh (failed: timeout after 9 s); "
                      "snappyHexMesh made 800 cells (checkMesh OK).", lost)


class SnappyCase(unittest.TestCase):
    def test_levels_match_the_face_area(self):
        verts = [(0, 0, 0), (10, 0, 0), (0, 10, 0), (0, 0, 5)]
        groups = {"Terrain": [(0, 1, 2)], "Top": [(0, 1, 3)]}
        # 8 m background; 4 m² faces are 2 m squares: level 2; 64 m²: level 0.
        p = snappy_case.plan(verts, groups, {"Terrain": 4.0, "Top": 64.0}, 8.0, {})
        self.assertEqual(p["levels"], {"Terrain": 2, "Top": 0})
        lo, hi = p["box"]
        for i in range(3):
            self.assertLess(lo[i], min(v[i] for v in verts))
            self.assertGreater(hi[i], max(v[i] for v in verts))
            self.assertAlmostEqual((hi[i] - lo[i]) / p["divisions"][i], 8.0)

    def test_written_dicts(self):
        with tempfile.TemporaryDirectory() as d:
            obj = os.path.join(d, "in.obj")
            open(obj, "w").write("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\ng Terrain\nf 1 3 2\n"
                                 "g Top\nf 1 2 4\nf 2 3 4\nf 1 4 3\n")
            verts, groups = snappy_case.read_obj_groups(obj)
            self.assertEqual(sorted(groups), ["Terrain", "Top"])
            self.assertEqual(len(groups["Top"]), 3)
            areas = snappy_case.mean_area_per_group(verts, groups)
            self.assertAlmostEqual(areas["Terrain"], 0.5)
            # 0.5 m² triangles: 0.71 m squares, one halving of a 1.5 m background.
            p = snappy_case.plan(verts, groups, areas, 1.5, {"Terrain": "wall"})
            dicts = snappy_case.write_case(os.path.join(d, "case"), obj, p)
            s = dicts["snappyHexMeshDict"]
            self.assertIn("Terrain { level (1 1); patchInfo { type wall; } }", s)
            self.assertIn("locationInMesh", s)
            self.assertIn("hex (0 1 2 3 4 5 6 7)", dicts["blockMeshDict"])
            self.assertIn("includedAngle       150;", dicts["surfaceFeatureExtractDict"])
            self.assertTrue(os.path.exists(os.path.join(d, "case", "constant", "triSurface",
                                                        "domain.obj")))


class CaseFile(unittest.TestCase):
    def test_target_area_resolution(self):
        import compare
        cfg = {"patch_defaults": {"max_triangle_area": 25.0},
               "patches": {"Buildings*": {"max_triangle_area": 4.0}, "B*": {"max_triangle_area": 9},
                           "Top": {"max_triangle_area": 400.0}, "//": "comment"}}
        self.assertEqual(compare.target_area(cfg, "Buildings_2"), 4.0)  # longest pattern
        self.assertEqual(compare.target_area(cfg, "Top"), 400.0)
        self.assertEqual(compare.target_area(cfg, "Terrain"), 25.0)
        self.assertIsNone(compare.target_area({}, "Terrain"))


class Fit(unittest.TestCase):
    def test_exponents_from_google_benchmark_json(self):
        doc = {"benchmarks": []}
        for n in (1000, 4000, 16000):
            for fam, k in (("BM_Lin", 1.0), ("BM_Quad", 2.0)):
                doc["benchmarks"] += [
                    {"name": "%s/%d_median" % (fam, n), "run_name": "%s/%d" % (fam, n),
                     "run_type": "aggregate", "aggregate_name": "median",
                     "real_time": 3e-3 * n ** k, "time_unit": "ms", "n": n},
                    {"name": "%s/%d_mean" % (fam, n), "run_name": "%s/%d" % (fam, n),
                     "run_type": "aggregate", "aggregate_name": "mean",
                     "real_time": 1e9, "time_unit": "ms", "n": n}]
        doc["benchmarks"].append({"name": "BM_Lin_BigO", "run_name": "BM_Lin",
                                  "run_type": "aggregate", "aggregate_name": "BigO"})
        ks = {fam: k for fam, k, _ in fit_exponents.table(doc)}
        self.assertAlmostEqual(ks["BM_Lin"], 1.0)
        self.assertAlmostEqual(ks["BM_Quad"], 2.0)
        self.assertIsNone(fit_exponents.fit([(10, 1.0)]))


class WholeScript(unittest.TestCase):
    """The whole comparison on the smallest bundled sample (about 10 s)."""

    def test_single_block(self):
        root = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
        build = os.environ.get("URBANVORO_BUILD_DIR", os.path.join(root, "build"))
        with tempfile.TemporaryDirectory() as d:
            p = subprocess.run([sys.executable, os.path.join(HERE, "compare.py"), "--results", d,
                                "--build", build, "--work", os.path.join(d, "work"), "--cases", "single_block", "--iterations",
                                "5", "--timeout", "120"], capture_output=True, text=True,
                               timeout=300)
            self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
            rows = list(csv.DictReader(open(os.path.join(d, "compare.csv"))))
            self.assertEqual([r["mesher"] for r in rows], ["urbanvoro", "snappyHexMesh"])
            for r in rows:
                self.assertEqual(r["status"], "ok", r)
                self.assertGreater(int(r["cells"]), 100)
                self.assertEqual(r["solver_iterations"], "5")
                self.assertEqual(r["solver_status"], "ran")
                # Both meshes hug the input: volume within 0.1 %, Hausdorff within 1 %.
                self.assertLess(float(r["volume_relative_error"]), 1e-3)
                self.assertLess(float(r["hausdorff_relative"]), 1e-2)
            self.assertTrue(os.path.getsize(os.path.join(d, "compare.png")) > 1000
                            or not _have_matplotlib())
            self.assertIn("UrbanVoro **loses** on", open(os.path.join(d, "compare.md")).read())


    def test_conformity_names_what_is_missing(self):
        root = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
        exe = os.path.join(os.environ.get("URBANVORO_BUILD_DIR", os.path.join(root, "build")),
                           "bin", "urbanvoro")
        obj = os.path.join(root, "assets", "samples", "single_block", "single_block.obj")
        with tempfile.TemporaryDirectory() as d:
            p = subprocess.run([exe, "conformity", d, obj], capture_output=True, text=True)
            self.assertEqual(p.returncode, 3)
            self.assertIn("constant/polyMesh", p.stderr)


def _have_matplotlib():
    try:
        import matplotlib  # noqa: F401
        return True
    except ImportError:
        return False


if __name__ == "__main__":
    if "--e2e" in sys.argv:
        sys.argv.remove("--e2e")
        suite = unittest.defaultTestLoader.loadTestsFromTestCase(WholeScript)
    else:
        suite = unittest.TestSuite(
            unittest.defaultTestLoader.loadTestsFromTestCase(c)
            for c in (Parsers, Writers, SnappyCase, CaseFile, Fit))
    sys.exit(0 if unittest.TextTestRunner(verbosity=2).run(suite).wasSuccessful() else 1)
