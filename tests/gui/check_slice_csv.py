#!/usr/bin/env python3
"""Checks a `slice_dump` CSV of urbanvoro-gui against a computation of its own:
every corner lies on the plane, every polygon is planar and non-degenerate, no
cell is cut twice, and the polygons' total area (recomputed here from the
corners, Newell's formula) is the domain's cross-section given on the command line.

  check_slice_csv.py FILE --plane z=6 --area 2200 [--rel 1e-6] [--min-polygons N]
  check_slice_csv.py FILE --plane z --min-value 12.5 --area 2400   (wherever the plane is)
"""
import argparse
import sys
from collections import defaultdict


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("csv")
    ap.add_argument("--plane", required=True, help="AXIS=VALUE, e.g. z=6, or AXIS alone")
    ap.add_argument("--min-value", type=float, default=None,
                    help="with --plane AXIS: the plane lies beyond this coordinate")
    ap.add_argument("--area", type=float, required=True)
    ap.add_argument("--rel", type=float, default=1e-6)
    ap.add_argument("--min-polygons", type=int, default=1)
    a = ap.parse_args()
    axis, _, value = a.plane.partition("=")
    k = "xyz".index(axis)
    value = float(value) if value else None
    polys = defaultdict(list)
    cell_of = {}
    for line in open(a.csv):
        if line.startswith("#") or not line.strip():
            continue
        i, cell, _area, x, y, z = line.split(",")
        polys[int(i)].append((float(x), float(y), float(z)))
        cell_of[int(i)] = int(cell)
    failures = []
    if value is None and polys:
        value = next(iter(polys.values()))[0][k]
        if a.min_value is not None and not value > a.min_value:
            failures.append(f"the plane {axis}={value} is not beyond {a.min_value}")
    total = 0.0
    for i, pts in polys.items():
        if len(pts) < 3:
            failures.append(f"polygon {i}: {len(pts)} corners")
        for p in pts:
            if abs(p[k] - value) > 1e-9 * max(1.0, abs(value)):
                failures.append(f"polygon {i}: corner {p} is off the plane {a.plane}")
                break
        n = [0.0, 0.0, 0.0]
        for j, p in enumerate(pts):
            q = pts[(j + 1) % len(pts)]
            n[0] += p[1] * q[2] - p[2] * q[1]
            n[1] += p[2] * q[0] - p[0] * q[2]
            n[2] += p[0] * q[1] - p[1] * q[0]
        area = 0.5 * sum(c * c for c in n) ** 0.5
        if area <= 0:
            failures.append(f"polygon {i}: zero area")
        total += area
    if len(set(cell_of.values())) != len(polys):
        failures.append("a cell has more than one polygon (Voronoi cells are convex)")
    if len(polys) < a.min_polygons:
        failures.append(f"{len(polys)} polygons, expected >= {a.min_polygons}")
    if abs(total - a.area) > a.rel * a.area:
        failures.append(f"total area {total:.9g}, expected {a.area} (relative {a.rel})")
    print(f"{a.csv}: {len(polys)} polygons at {axis}={value}, total area {total:.9g} "
          f"(expected {a.area})")
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures[:20]))
        sys.exit(1)


if __name__ == "__main__":
    main()
