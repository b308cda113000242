#!/usr/bin/python3
"""Fitted exponents of cost against size from Google Benchmark JSON (issue 7).

    build/bench/bench_kernels_bench --benchmark_format=json > kernels.json
    tests/bench/compare/fit_exponents.py kernels.json [--markdown]

Every benchmark must set the counter "n" (its size: triangles or cells). For
each family (the name before the first '/') the least-squares slope of
log(time) on log(n) is the exponent k in time ~ n^k: 1 is linear, 1.1 is
n log n over these sizes, 2 quadratic."""

import json
import math
import sys

_UNIT = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def points(doc, field="real_time"):
    """{family: [(n, seconds), ...]}: medians where repetitions ran, else runs.
    `field`: "real_time" (wall; the phase time for manual-time benchmarks) or
    "cpu_time" (this process's CPU: steadier on a loaded, shared machine)."""
    fams = {}
    medians = set()
    for b in doc.get("benchmarks", []):
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") == "median":
            medians.add(b["run_name"])
    for b in doc.get("benchmarks", []):
        agg = b.get("run_type") == "aggregate"
        if agg and b.get("aggregate_name") != "median":
            continue
        if not agg and b.get("run_name", b["name"]) in medians:
            continue
        if "n" not in b or field not in b:
            continue
        fam = b["name"].split("/")[0]
        t = b[field] * _UNIT[b.get("time_unit", "ns")]
        fams.setdefault(fam, []).append((float(b["n"]), t))
    return fams


def fit(pts):
    """Slope and intercept of log t = k log n + c; None with < 2 sizes."""
    pts = [(n, t) for n, t in pts if n > 0 and t > 0]
    if len({n for n, _ in pts}) < 2:
        return None
    xs = [math.log(n) for n, _ in pts]
    ys = [math.log(t) for _, t in pts]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    k = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    return k, my - k * mx


def table(doc, field="real_time"):
    rows = []
    for fam, pts in points(doc, field).items():
        f = fit(pts)
        pts.sort()
        rows.append((fam, f[0] if f else None, pts))
    return rows


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    doc = json.load(open(argv[1]))
    md = "--markdown" in argv
    cpu = {fam: (k, pts) for fam, k, pts in table(doc, "cpu_time")}
    if md:
        print("| kernel | sizes n | wall s | k wall | CPU s | k CPU |")
        print("|---|---|---|---|---|---|")
    for fam, k, pts in table(doc):
        kc, pc = cpu.get(fam, (None, []))
        sizes = ", ".join("%d" % n for n, _ in pts)
        secs = ", ".join("%.3g" % t for _, t in pts)
        csecs = ", ".join("%.3g" % t for _, t in pc)
        ks = "%.2f" % k if k is not None else "–"
        kcs = "%.2f" % kc if kc is not None else "–"
        if md:
            print("| %s | %s | %s | %s | %s | %s |" % (fam, sizes, secs, ks, csecs, kcs))
        else:
            print("%-24s k_wall = %5s  k_cpu = %5s   n = %s   wall s = %s   cpu s = %s" % (
                fam, ks, kcs, sizes, secs, csecs))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
